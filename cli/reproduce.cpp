// `pdm reproduce`: for now, simulates the four embedded study scenarios and prints their
// summaries (later: the whole study pipeline).
#include <cstdio>
#include <string>

#include "pdm/common/error.h"
#include "pdm/scenarios/study.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct ReproduceOptions {
  std::string output;
  int threads = 1;
  std::string physics;
};

void reproduce(const ReproduceOptions& o) {
  scenarios::StudyRunOptions run;
  run.threads = o.threads;
  if (!o.output.empty()) run.output_dir = o.output;
  if (o.physics == "none")
    run.physics = scenarios::PhysicsMode::none;
  else if (o.physics == "box2d")
    run.physics = scenarios::PhysicsMode::box2d;
  else if (!o.physics.empty())
    throw InputError("", 0, "--physics", "expected none or box2d, got \"" + o.physics + "\"");
  for (const auto& r : scenarios::run_study_scenarios(run)) {
    std::printf("%s (%s)\n", r.scenario.name.c_str(), r.scenario.code.c_str());
    std::fputs(scenarios::format_summary(r.scenario, r.summary).c_str(), stdout);
    if (r.trajectory_file) std::printf("  trajectories: %s\n", r.trajectory_file->c_str());
  }
}

}  // namespace

void register_reproduce(CLI::App& app) {
  auto options = std::make_shared<ReproduceOptions>();
  auto* cmd = app.add_subcommand(
      "reproduce", "simulate the four study scenarios (built into pdm) and print their summaries");
  cmd->add_option("-o,--output", options->output,
                  "write <scenario>.csv trajectories to this folder");
  cmd->add_option("--threads", options->threads, "simulator threads (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--physics", options->physics, "none or box2d (default: as each file says)");
  cmd->callback([options] { reproduce(*options); });
}

}  // namespace pdm::cli
