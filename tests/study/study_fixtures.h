#pragma once
// Shared helpers for the study tests: the fixture scenario files and a designed stimulus set.
#include <filesystem>
#include <string>
#include <vector>

#include "pdm/study/design.h"
#include "testing.h"

namespace pdm::study::test {

inline std::filesystem::path data_dir() {
  return pdm::testing::source_dir() / "tests/study/data";
}

inline std::vector<ScenarioSource> fixture_scenarios() {
  std::vector<ScenarioSource> out;
  for (const char* name : {"pass_through", "corridor", "standing_group", "narrow_exit"})
    out.push_back(load_scenario_source(data_dir() / "scenarios" / (std::string(name) + ".toml")));
  return out;
}

inline Manifest fixture_manifest(std::uint64_t seed = 7, Sampler sampler = Sampler::uniform) {
  DesignOptions o;
  o.seed = seed;
  o.sampler = sampler;
  o.scenarios = fixture_scenarios();
  return design_stimuli(o);
}

}  // namespace pdm::study::test
