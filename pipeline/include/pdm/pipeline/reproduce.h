#pragma once
// `pdm reproduce`: the paper's perception study end to end as a pipeline of named stages over a
// run folder (docs/reproduce.md): design -> build -> plan -> site -> ratings -> import -> fit ->
// analyses -> identify -> navigation -> vehicle -> report. Each stage writes its outputs
// atomically, then run/stages/<name>.json with the SHA-256 of its inputs and outputs and the
// options that matter; a rerun skips every stage whose marker still matches, so an interrupted
// run resumes where it stopped. Same options and seed => byte-identical report (apart from
// report/timing.*, the one place for wall-clock times).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pdm::pipeline {

struct ReproduceOptions {
  std::filesystem::path run_dir = "run";
  bool quick = false;      ///< same stages at small size (smoke tests)
  std::uint64_t seed = 1;  ///< drives every seeded stage (design, plan, panel, bootstrap, ...)
  int jobs = 0;            ///< videos rendered at once / worker threads; 0 = number of cores
  /// Real rating exports (MTurk batch results CSVs, site exports) instead of the synthetic panel.
  std::vector<std::filesystem::path> ratings;
  /// ETH obsmat.txt for the identification stage; none: ../shared/data/trajectories/eth/
  /// obsmat.txt relative to the current folder, then beside the source checkout.
  std::optional<std::filesystem::path> eth;
  bool progress = true;  ///< stage progress on stderr
};

/// The stage names in pipeline order.
const std::vector<std::string>& reproduce_stage_names();

struct StageReport {
  std::string name;
  bool reused = false;   ///< marker matched: not run again
  bool skipped = false;  ///< nothing to do (e.g. no ETH data); `note` says why
  std::string note;
  double wall_s = 0;  ///< time spent in this invocation (0 when reused)
};

struct ReproduceSummary {
  std::vector<StageReport> stages;
  std::filesystem::path report_index;  ///< run/report/index.html
};

/// Runs (or resumes) the pipeline. A failing stage throws RuntimeError/InputError whose message
/// starts with "stage '<name>' failed: "; finished stages keep their outputs and markers.
ReproduceSummary run_reproduce(const ReproduceOptions& options);

}  // namespace pdm::pipeline
