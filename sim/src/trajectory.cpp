#include "pdm/sim/trajectory.h"

#include "pdm/sim/world.h"

namespace pdm::sim {

void Trajectory::record(const World& world) {
  if (times_s.empty()) agent_count = world.agent_count();
  times_s.push_back(world.time_s());
  for (std::uint32_t i = 0; i < agent_count; ++i) {
    positions.push_back(world.position(AgentId{i}));
    velocities.push_back(world.velocity(AgentId{i}));
  }
}

}  // namespace pdm::sim
