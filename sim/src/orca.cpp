#include "pdm/sim/orca.h"

#include <vector>

#include "agent_tree.h"
#include "orca_core.h"

namespace pdm::sim {
namespace {

// Reused by every call on this thread: the estimator calls this ~1e6 times per second.
struct OrcaScratch {
  std::vector<detail::AgentNeighbor> neighbors;
  std::vector<detail::Line> lines;
  std::vector<detail::Line> proj_lines;
};

}  // namespace

Vec2 compute_orca_velocity(const OrcaAgent& self, std::span<const OrcaNeighbor> candidates,
                           float time_step_s) {
  thread_local OrcaScratch scratch;
  const AgentSettings& a = self.settings;
  detail::SelfParams params;
  params.position = self.position;
  params.velocity = self.velocity;
  params.pref_velocity = self.pref_velocity;
  params.radius_m = a.radius_m;
  params.obstacle_radius_m = a.obstacle_radius_m.value_or(a.radius_m);
  params.max_speed_mps = a.max_speed_mps;
  params.inv_time_horizon = 1.0F / a.time_horizon_s;
  params.inv_time_horizon_obst = 1.0F / a.time_horizon_obst_s;
  params.inv_time_step = 1.0F / time_step_s;

  const auto capacity = static_cast<std::uint32_t>(a.max_neighbors > 0 ? a.max_neighbors : 0);
  if (scratch.neighbors.size() < capacity) scratch.neighbors.resize(capacity);
  detail::NeighborList list{scratch.neighbors.data(), 0, capacity};
  if (capacity > 0) {
    float range_sq = detail::sqr(a.neighbor_dist_m);
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      list.insert(static_cast<std::uint32_t>(k), abs_sq(self.position - candidates[k].position),
                  range_sq);
    }
  }

  scratch.lines.clear();
  for (std::uint32_t k = 0; k < list.size; ++k) {
    const OrcaNeighbor& other = candidates[list.data[k].index];
    scratch.lines.push_back(
        detail::agent_line(params, other.position, other.velocity, other.radius_m));
  }
  return detail::solve_velocity(scratch.lines, 0, a.max_speed_mps, self.pref_velocity,
                                scratch.proj_lines);
}

}  // namespace pdm::sim
