// `pdm simulate SCENARIO`: runs one scenario file and prints its summary.
#include <cstdio>
#include <string>
#include <vector>

#include "pdm/scenarios/run.h"
#include "pdm/scenarios/scenario.h"
#include "pdm/scenarios/trajectory_io.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct SimulateOptions {
  std::string scenario;
  std::vector<std::string> overrides;
  long long seed = -1;
  int threads = 1;
  std::string output;
  int every = 1;
};

void simulate(const SimulateOptions& o) {
  scenarios::Scenario s = scenarios::load_scenario(o.scenario);
  for (const std::string& assignment : o.overrides)
    scenarios::apply_override(s, assignment);
  if (o.seed >= 0) scenarios::apply_override(s, "seed=" + std::to_string(o.seed));
  scenarios::RunOptions run;
  run.threads = o.threads;
  run.record_every_n_steps = o.output.empty() ? 0 : o.every;
  const scenarios::RunResult result = scenarios::run_scenario(s, run);
  std::fputs(scenarios::format_summary(s, result.summary).c_str(), stdout);
  if (!o.output.empty()) {
    scenarios::write_trajectory_csv(o.output, s, result);
    std::printf("  trajectories:%*s%s (%zu frames)\n", 10, "", o.output.c_str(),
                result.trajectory.frame_count());
  }
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto [cmd, options] = add_verb<SimulateOptions>(app, "simulate", simulate);
  cmd->add_option("scenario", options.scenario, "scenario file (TOML, docs/scenarios.md)")
      ->required();
  cmd->add_option("--set", options.overrides,
                  "override key=value, e.g. highlighted.pref_speed=2.0, physics=box2d, "
                  "duration=20 (repeatable)");
  cmd->add_option("--seed", options.seed, "crowd seed (default: the file's crowd_seed)");
  cmd->add_option("--threads", options.threads, "simulator threads (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("-o,--output", options.output, "write trajectories to this CSV file");
  cmd->add_option("--every", options.every, "record every n-th step in the CSV")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
}

}  // namespace pdm::cli
