#pragma once
// `pdm study power`: how many participants a study needs, by simulation with the synthetic rater
// panel (regression/power.h). Writes power.csv and a report (power.md, power.html, figures/);
// for each target interval width, the smallest participant count that reaches it.
#include <filesystem>
#include <string>
#include <vector>

#include "pdm/regression/power.h"

namespace pdm::pipeline {

/// A target: the 95 % interval of coefficient `key` at most `width` wide.
struct PowerTarget {
  std::string key;
  double width = 0;
};

struct StudyPowerJob {
  regression::PowerOptions options;  ///< grid, panel, truth, model, seed, threads
  std::string truth_name = "paper";  ///< how the truth model was named (for the report)
  std::vector<PowerTarget> targets;
  std::filesystem::path out = "power";
  bool progress = true;  ///< progress over the simulated studies on stderr
};

struct StudyPowerSummary {
  regression::PowerResult result;
  std::vector<std::string> target_lines;  ///< one sentence per target and videos value
  std::vector<std::filesystem::path> report_files;
};

/// Runs the simulated studies and writes power.csv and the report under `job.out`.
StudyPowerSummary run_study_power(const StudyPowerJob& job);

}  // namespace pdm::pipeline
