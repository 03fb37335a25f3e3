#pragma once
// The four study scenarios, embedded in the binary at build time (so `pdm reproduce` works from
// any folder), and running all of them.
#include <filesystem>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "pdm/scenarios/run.h"
#include "pdm/scenarios/scenario.h"

namespace pdm::scenarios {

struct EmbeddedScenario {
  std::string_view name;  ///< file stem, e.g. "pass_through"
  std::string_view text;  ///< the file's bytes as in scenarios/<name>.toml
};

/// PT, C, SG, NE in the paper's order.
std::span<const EmbeddedScenario> study_scenario_files();

/// Parses an embedded study scenario by name; throws InputError for an unknown name.
Scenario load_study_scenario(std::string_view name);

struct StudyRunOptions {
  int threads = 1;
  std::optional<PhysicsMode> physics;               ///< unset: as each file says
  std::optional<std::filesystem::path> output_dir;  ///< write <name>.csv trajectories there
};

struct StudyRunResult {
  Scenario scenario;
  RunSummary summary;
  std::optional<std::filesystem::path> trajectory_file;
};

/// Simulates every study scenario (stopping as the stimuli do: highlighted arrival + grace).
std::vector<StudyRunResult> run_study_scenarios(const StudyRunOptions& options);

}  // namespace pdm::scenarios
