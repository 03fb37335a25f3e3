#pragma once
// `pdm stimuli design`: draws the highlighted agent's parameters for every question video and
// writes the stimulus manifest (set/manifest.json + manifest.csv, docs/stimuli.md). Scenario names
// resolve to the study scenarios embedded in the binary or to files, so the job works from any
// folder.
#include <filesystem>
#include <string>
#include <vector>

#include "pdm/study/design.h"
#include "pdm/study/manifest.h"

namespace pdm::pipeline {

struct StimulusDesignJob {
  study::DesignOptions design;  ///< per-scenario count, seed, sampler (scenarios: filled below)
  /// Scenario names or files. A name holding a '/' or ending in .toml/.json is a path; another
  /// name is <scenario_dir>/<name>.toml (or .json), or without scenario_dir the embedded study
  /// scenario of that name (the same bytes as scenarios/<name>.toml, hence the same SHA-256).
  std::vector<std::string> scenarios{"pass_through", "corridor", "standing_group", "narrow_exit"};
  std::filesystem::path scenario_dir;  ///< empty: the embedded study scenarios
  std::filesystem::path out;           ///< set folder
};

/// The source (name, SHA-256, crowd seed) a scenario name or file of `job` stands for.
study::ScenarioSource resolve_scenario(const StimulusDesignJob& job, const std::string& name);

/// Designs the set and writes out/manifest.json and manifest.csv; returns the manifest.
study::Manifest design_stimulus_set(const StimulusDesignJob& job);

}  // namespace pdm::pipeline
