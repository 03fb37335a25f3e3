#pragma once
// Trajectory CSV (docs/formats.md): header comments with format version, tool version, scenario
// name and SHA-256, seed, dt, physics, highlighted index and its settings; then
// frame,time,agent,x,y,vx,vy with shortest round-trip numbers. No wall-clock data.
#include <filesystem>
#include <string>

#include "pdm/scenarios/run.h"
#include "pdm/scenarios/scenario.h"

namespace pdm::scenarios {

/// The whole CSV text of a run's trajectory.
std::string trajectory_csv(const Scenario& scenario, const RunResult& result);

/// Writes trajectory_csv() to `path` atomically (temp file + rename).
void write_trajectory_csv(const std::filesystem::path& path, const Scenario& scenario,
                          const RunResult& result);

}  // namespace pdm::scenarios
