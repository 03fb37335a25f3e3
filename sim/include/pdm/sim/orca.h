#pragma once
// Single-agent ORCA: one pedestrian's next velocity under given settings, from the positions and
// velocities of the agents around it. Uses the same neighbour selection (k nearest strictly within
// neighbor_dist_m, ties in candidate order), agent half-planes and linear programs as World, so
// for the same inputs it returns the velocity World would (without obstacles).
#include <span>

#include "pdm/sim/vector2.h"
#include "pdm/sim/world.h"

namespace pdm::sim {

/// The agent whose velocity is wanted.
struct OrcaAgent {
  Vec2 position;           ///< [m]
  Vec2 velocity;           ///< current velocity [m/s]
  Vec2 pref_velocity;      ///< preferred velocity [m/s]
  AgentSettings settings;  ///< time_horizon_obst_s, pref_speed_mps and obstacle_radius_m unused
};

/// One other agent it may react to.
struct OrcaNeighbor {
  Vec2 position;          ///< [m]
  Vec2 velocity;          ///< [m/s]
  float radius_m = 0.0F;  ///< ORCA radius, > 0
};

/// The ORCA new velocity [m/s] for `self` among `candidates` (any order; self excluded by the
/// caller). `time_step_s` (> 0) is the dt used when agents already overlap. Settings are not
/// validated (use validate_agent_settings once); no heap allocation after the first call on a
/// thread unless max_neighbors grows.
Vec2 compute_orca_velocity(const OrcaAgent& self, std::span<const OrcaNeighbor> candidates,
                           float time_step_s);

}  // namespace pdm::sim
