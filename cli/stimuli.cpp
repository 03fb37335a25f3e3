// `pdm stimuli design`: draws the highlighted agent's parameters for every question video and
// writes the stimulus manifest (set/manifest.json + manifest.csv); pipeline/stimulus_design.h
// does the work.
#include <cstdio>
#include <memory>
#include <string>

#include "options.h"
#include "pdm/common/text.h"
#include "pdm/pipeline/stimulus_design.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct DesignArgs {
  pipeline::StimulusDesignJob job;
  std::string sampler = "uniform";
  std::string scenarios = comma_list(pipeline::StimulusDesignJob{}.scenarios);
};

void run_design(DesignArgs& a) {
  auto& job = a.job;
  job.design.sampler =
      a.sampler == "lhs" ? study::Sampler::latin_hypercube : study::Sampler::uniform;
  job.scenarios.clear();
  for (auto name : split(a.scenarios, ','))
    if (!trim(name).empty()) job.scenarios.emplace_back(trim(name));
  const study::Manifest m = pipeline::design_stimulus_set(job);
  std::printf(
      "stimulus design: %zu scenarios x %d question videos + 1 reference each (%s, seed %llu)\n",
      job.scenarios.size(), job.design.per_scenario, m.sampler.c_str(),
      static_cast<unsigned long long>(job.design.seed));
  std::printf("wrote %s/manifest.json and manifest.csv (%zu entries)\n", job.out.c_str(),
              m.entries.size());
}

}  // namespace

void register_stimuli(CLI::App& stimuli) {
  auto [cmd, args] = add_verb<DesignArgs>(stimuli, "design", run_design);
  auto& job = args.job;
  cmd->add_option("--per-scenario", job.design.per_scenario, "question videos per scenario")
      ->capture_default_str()
      ->check(CLI::Range(1, 99));
  cmd->add_option("--seed", job.design.seed, "design seed")->capture_default_str();
  cmd->add_option("--sampler", args.sampler, "uniform (as in the paper) or lhs (Latin hypercube)")
      ->capture_default_str()
      ->check(CLI::IsMember({"uniform", "lhs"}));
  cmd->add_option("--scenarios", args.scenarios, "comma-separated scenario names or files")
      ->capture_default_str();
  cmd->add_option("--scenario-dir", job.scenario_dir,
                  "folder holding <name>.toml scenario files (default: the study scenarios "
                  "embedded in pdm)");
  cmd->add_option("-o,--out", job.out, "output set folder (manifest.json, manifest.csv)")
      ->required();
}

}  // namespace pdm::cli
