#pragma once
// Analyses of a built stimulus set (paper, "Analysis"): the narrow exit's exit time per variant
// against its PDM dominance, and top-down trajectory figures of the standing group and narrow
// exit with each variant's highlighted path coloured by dominance (blue submissive, red dominant).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pdm::pipeline {

struct ExitTimeRow {
  std::string id;
  bool reference = false;
  double dominance = 0;               ///< paper PDM, raw D · x
  std::optional<double> exit_time_s;  ///< none: never crossed the exit line
};

struct StimulusAnalysis {
  std::vector<ExitTimeRow> exit_times;  ///< narrow exit entries, manifest order
  /// exit time of the most dominant question variant / that of the most submissive.
  std::optional<double> exit_ratio;
  std::string most_dominant_id, most_submissive_id;
  std::vector<std::filesystem::path> files;  ///< everything written, in order
};

struct AnalysisOptions {
  std::optional<std::filesystem::path> scenario_dir;  ///< none: the embedded study scenarios
};

/// Re-simulates the narrow-exit and standing-group entries of `set_dir`'s manifest (with the
/// overrides recorded in their render settings; the runs are deterministic, so they equal the
/// rendered ones) and writes set/analysis/: exit_times.csv, exit_times.png/.svg,
/// trajectories_SG.png/.svg, trajectories_NE.png/.svg (those whose scenario is in the set).
StimulusAnalysis analyse_stimuli(const std::filesystem::path& set_dir,
                                 const AnalysisOptions& options = {});

}  // namespace pdm::pipeline
