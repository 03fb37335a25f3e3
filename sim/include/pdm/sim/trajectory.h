#pragma once
// Recorded trajectories: every agent's position and velocity at each recorded frame. The layout
// is dense (frame-major) because the study scenarios never remove agents.
#include <cstddef>
#include <vector>

#include "pdm/sim/vector2.h"

namespace pdm::sim {

class World;

struct Trajectory {
  std::size_t agent_count = 0;
  std::vector<double> times_s;   ///< one per frame
  std::vector<Vec2> positions;   ///< [frame * agent_count + agent]
  std::vector<Vec2> velocities;  ///< same layout

  std::size_t frame_count() const { return times_s.size(); }
  Vec2 position(std::size_t frame, std::size_t agent) const {
    return positions[frame * agent_count + agent];
  }
  Vec2 velocity(std::size_t frame, std::size_t agent) const {
    return velocities[frame * agent_count + agent];
  }
  /// Appends the world's current state as a frame (sets agent_count on the first call).
  void record(const World& world);
};

}  // namespace pdm::sim
