#pragma once
// The crowd simulator: ORCA agents and polygon obstacles with the semantics of the reference
// library RVO2 (van den Berg et al.), deterministic and independent of the thread count.
//
// Step contract: step() reads only the frozen state of step n (positions, velocities) to compute
// every agent's new velocity, then moves all agents (p += v * dt). That two-phase update is why the
// parallel loop over agents gives bit-identical results for any number of threads.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "pdm/sim/vector2.h"

namespace pdm::sim {

/// Per-agent ORCA settings. Units in the names; ranges are what validate() accepts.
struct AgentSettings {
  float neighbor_dist_m = 15.0F;  ///< neighborDist: max centre distance of considered agents, > 0
  int max_neighbors = 10;         ///< maxNeighbors: at most this many nearest agents, >= 0
  float time_horizon_s = 10.0F;   ///< timeHorizon ("planning horizon") w.r.t. agents, > 0
  float time_horizon_obst_s = 10.0F;  ///< timeHorizonObst w.r.t. obstacles, > 0
  float radius_m = 1.5F;              ///< ORCA radius (personal space), > 0
  float max_speed_mps = 2.0F;         ///< hard speed cap, >= 0
  float pref_speed_mps = 1.0F;        ///< preferred speed toward the goal, >= 0
  /// Radius used against obstacles; unset = radius_m (RVO2 semantics). Lets a large personal
  /// space (up to 2 m) still pass a doorway narrower than 2 * radius_m.
  std::optional<float> obstacle_radius_m;
};

/// Throws std::invalid_argument naming the first field outside its range (NaN is never valid).
void validate_agent_settings(const AgentSettings& settings);

struct WorldSettings {
  float time_step_s = 0.25F;  ///< dt, > 0
  int threads = 1;  ///< worker threads for the per-agent loop (>= 1); results do not depend on it
};

/// Handles issued by one World in creation order.
struct AgentId {
  std::uint32_t index = 0;
  constexpr bool operator==(const AgentId&) const = default;
};
struct ObstacleId {
  std::uint32_t index = 0;
  constexpr bool operator==(const ObstacleId&) const = default;
};

/// One agent's state as read back from the world.
struct AgentState {
  Vec2 position;
  Vec2 velocity;
  Vec2 pref_velocity;
};

class World {
 public:
  explicit World(WorldSettings settings = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Adds an agent; throws std::invalid_argument naming the field when settings are invalid.
  AgentId add_agent(Vec2 position, const AgentSettings& settings, Vec2 velocity = {});
  /// Adds a polygon obstacle, vertices counter-clockwise (blocked side on the left of each edge).
  /// Two vertices make a double-sided segment. Takes effect at the next step (the obstacle tree
  /// is rebuilt lazily), unlike RVO2, where processObstacles() must be called by hand.
  ObstacleId add_obstacle(std::span<const Vec2> vertices);

  /// With a goal set, step() sets the preferred velocity to goal - p, shortened to the agent's
  /// preferred speed when longer. Without a goal the preferred velocity stays as last set.
  void set_goal(AgentId agent, Vec2 goal);
  void clear_goal(AgentId agent);
  void set_pref_velocity(AgentId agent, Vec2 pref_velocity);
  void set_agent_settings(AgentId agent, const AgentSettings& settings);
  /// Overwrites state (for a physics layer or for replaying observed tracks).
  void set_position(AgentId agent, Vec2 position);
  void set_velocity(AgentId agent, Vec2 velocity);
  void set_threads(int threads);

  /// One full step: preferred velocities from goals, new velocities, then move everyone.
  void step();
  /// The two halves of step(), for a physics layer that moves the bodies itself:
  /// compute_new_velocities() fills new_velocity() for every agent from the frozen state;
  /// apply_new_velocities() then sets v = new velocity and p += v * dt and advances the clock.
  void compute_new_velocities();
  void apply_new_velocities();
  /// Advances the clock by one step without moving anyone (the physics layer moved them).
  void advance_clock();

  std::size_t agent_count() const;
  std::size_t obstacle_vertex_count() const;  ///< grows when the obstacle tree splits edges
  Vec2 position(AgentId agent) const;
  Vec2 velocity(AgentId agent) const;
  Vec2 pref_velocity(AgentId agent) const;
  Vec2 new_velocity(AgentId agent) const;
  std::optional<Vec2> goal(AgentId agent) const;
  const AgentSettings& settings(AgentId agent) const;
  /// The agent neighbours found in the last compute step, nearest first (for tests and tools).
  std::vector<AgentId> neighbors(AgentId agent) const;

  float time_step_s() const;        ///< dt of one step (WorldSettings::time_step_s)
  double time_s() const;            ///< simulated time (steps * dt, accumulated in double)
  std::int64_t step_count() const;  ///< step() calls so far
  int threads() const;              ///< worker threads of the per-agent loop

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pdm::sim
