#pragma once
// Stimulus design (`pdm stimuli design`): draws the highlighted agent's five parameters inside
// the paper's ranges for each question video and adds one reference entry (defaults) per
// scenario. Deterministic in the seed: same inputs => byte-identical manifest.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pdm/study/manifest.h"

namespace pdm::study {

/// What the design needs to know about one scenario file.
struct ScenarioSource {
  std::string id;            ///< scenario id (file stem), e.g. "pass_through"
  std::string sha256;        ///< SHA-256 of the file's bytes
  std::uint64_t crowd_seed;  ///< the scenario's own seed
};

/// Reads a scenario file (TOML or JSON): id = file stem, SHA-256 of its bytes, and its seed
/// (`crowd_seed` or `seed`, top level or inside a top-level table such as [simulation]).
/// Throws InputError naming the file when it cannot be read or has no seed.
ScenarioSource load_scenario_source(const std::filesystem::path& file);

enum class Sampler { uniform, latin_hypercube };

struct DesignOptions {
  int per_scenario = 12;  ///< question videos per scenario
  std::uint64_t seed = 1;
  Sampler sampler = Sampler::uniform;
  std::vector<ScenarioSource> scenarios;
};

/// Builds the manifest. Draws: uniform in [min, max] per parameter (paper), or a Latin
/// hypercube over the per_scenario videos of each scenario (one stratum per video and
/// parameter). Continuous values are rounded to 3 decimals (mm, ms, mm/s); Max Neighbors to an
/// integer. Each scenario uses its own random stream (seed, scenario id).
Manifest design_stimuli(const DesignOptions& options);

}  // namespace pdm::study
