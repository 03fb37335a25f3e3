#pragma once
// Internals of `pdm reproduce` shared by the pipeline (reproduce.cpp) and the report
// (reproduce_report.cpp).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pdm/pipeline/reproduce.h"
#include "pdm/report/model_comparison.h"

namespace pdm::pipeline::reproduce_detail {

using Json = nlohmann::json;  // sorted keys: byte-stable dumps

/// Sizes and counts that depend on --quick (docs/reproduce.md).
struct RunSizes {
  int width = 960, height = 540, msaa = 4;  ///< per half of a stimulus video
  std::vector<std::string> overrides;       ///< scenario overrides for every stimulus entry
  int participants = 390;
  int bootstrap = 1000;
  int navigation_seeds = 10;  ///< seeded runs per navigation scenario
  int eth_frames = 0;         ///< annotated ETH frames analysed; 0 = all
};
RunSizes run_sizes(bool quick);

/// Navigation demonstration scenarios (files under the source tree's scenarios/navigation/).
const std::vector<std::string>& navigation_scenarios();

Json read_json_file(const std::filesystem::path& path);

/// Wall-clock facts of this invocation, for report/timing.* only.
struct TimingInfo {
  std::vector<StageReport> stages;
};

/// The rater-aware model comparison as the fit stage stores it in fit/summary.json
/// ("rater_models") and the report reads it back.
Json comparison_to_json(const report::ModelComparison& comparison);
report::ModelComparison comparison_from_json(const Json& json);

/// The report stage: reads the stages' summaries under `run`, writes run/report/ (everything
/// but timing.*). Returns the files written, relative to `run`.
std::vector<std::string> write_reproduce_report(const std::filesystem::path& run,
                                                const ReproduceOptions& options);

/// report/timing.md + timing.html: this invocation's stage times and the identification
/// timing table in the paper's layout (wall-clock; excluded from byte comparisons).
void write_timing_report(const std::filesystem::path& run, const TimingInfo& timing);

}  // namespace pdm::pipeline::reproduce_detail
