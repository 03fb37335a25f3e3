#include "pdm/pipeline/stimulus_design.h"

#include "pdm/common/error.h"
#include "pdm/scenarios/study.h"

namespace pdm::pipeline {

namespace fs = std::filesystem;

namespace {

bool names_a_file(const std::string& name) {
  return name.find('/') != std::string::npos || fs::path(name).has_extension();
}

fs::path scenario_file(const fs::path& dir, const std::string& name) {
  if (names_a_file(name)) return name;
  for (const char* ext : {".toml", ".json"}) {
    auto path = dir / (name + ext);
    if (fs::exists(path)) return path;
  }
  throw InputError("", 0, "--scenarios",
                   "no scenario file " + name + ".toml in " + dir.string() +
                       " (use --scenario-dir or give a path)");
}

}  // namespace

study::ScenarioSource resolve_scenario(const StimulusDesignJob& job, const std::string& name) {
  if (job.scenario_dir.empty() && !names_a_file(name)) {
    const scenarios::Scenario s = scenarios::load_study_scenario(name);
    return {name, s.sha256, s.crowd_seed};
  }
  return study::load_scenario_source(
      scenario_file(job.scenario_dir.empty() ? fs::path(".") : job.scenario_dir, name));
}

study::Manifest design_stimulus_set(const StimulusDesignJob& job) {
  study::DesignOptions options = job.design;
  for (const auto& name : job.scenarios)
    options.scenarios.push_back(resolve_scenario(job, name));
  const study::Manifest manifest = study::design_stimuli(options);
  study::write_manifest(job.out, manifest);
  return manifest;
}

}  // namespace pdm::pipeline
