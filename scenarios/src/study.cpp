#include "pdm/scenarios/study.h"

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/scenarios/trajectory_io.h"

namespace pdm::scenarios {

Scenario load_study_scenario(std::string_view name) {
  std::string known;
  for (const EmbeddedScenario& e : study_scenario_files()) {
    if (e.name == name) return parse_scenario(e.text, "scenarios/" + std::string(e.name) + ".toml");
    known += (known.empty() ? "" : ", ") + std::string(e.name);
  }
  throw InputError(
      "", 0, "scenario",
      "unknown study scenario \"" + std::string(name) + "\" (expected one of: " + known + ")");
}

std::vector<StudyRunResult> run_study_scenarios(const StudyRunOptions& options) {
  if (options.output_dir) ensure_writable_directory(*options.output_dir);
  std::vector<StudyRunResult> results;
  Progress progress("scenarios", static_cast<long>(study_scenario_files().size()));
  for (const EmbeddedScenario& e : study_scenario_files()) {
    StudyRunResult r{load_study_scenario(e.name), {}, std::nullopt};
    if (options.physics) r.scenario.physics = *options.physics;
    RunOptions run;
    run.threads = options.threads;
    run.record_every_n_steps = options.output_dir ? 1 : 0;
    const RunResult result = run_scenario(r.scenario, run);
    r.summary = result.summary;
    if (options.output_dir) {
      r.trajectory_file = *options.output_dir / (std::string(e.name) + ".csv");
      write_trajectory_csv(*r.trajectory_file, r.scenario, result);
    }
    results.push_back(std::move(r));
    progress.advance();
  }
  progress.finish();
  return results;
}

}  // namespace pdm::scenarios
