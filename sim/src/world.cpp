#include "pdm/sim/world.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "agent_tree.h"
#include "obstacle_tree.h"
#include "orca_core.h"
#include "pdm/common/text.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdm::sim {
namespace {

using detail::AgentNeighbor;
using detail::Line;
using detail::ObstacleNeighbor;

[[noreturn]] void invalid(const std::string& field, float value, const char* expected) {
  throw std::invalid_argument("AgentSettings." + field + " = " + format_float(value) +
                              ": expected " + expected);
}

void require_positive(const char* field, float value) {
  if (!(value > 0.0F) || !std::isfinite(value)) invalid(field, value, "a finite number > 0");
}
void require_non_negative(const char* field, float value) {
  if (!(value >= 0.0F) || !std::isfinite(value)) invalid(field, value, "a finite number >= 0");
}
bool finite(Vec2 v) {
  return std::isfinite(v.x) && std::isfinite(v.y);
}

// Per-thread buffers reused across steps, so a step allocates nothing once warmed up.
struct Scratch {
  std::vector<ObstacleNeighbor> obstacle_neighbors;
  std::vector<Line> lines;
  std::vector<Line> proj_lines;
};

}  // namespace

void validate_agent_settings(const AgentSettings& s) {
  require_positive("neighbor_dist_m", s.neighbor_dist_m);
  if (s.max_neighbors < 0) {
    throw std::invalid_argument("AgentSettings.max_neighbors = " + std::to_string(s.max_neighbors) +
                                ": expected an integer >= 0");
  }
  require_positive("time_horizon_s", s.time_horizon_s);
  require_positive("time_horizon_obst_s", s.time_horizon_obst_s);
  require_positive("radius_m", s.radius_m);
  require_non_negative("max_speed_mps", s.max_speed_mps);
  require_non_negative("pref_speed_mps", s.pref_speed_mps);
  if (s.obstacle_radius_m) require_positive("obstacle_radius_m", *s.obstacle_radius_m);
}

struct World::Impl {
  WorldSettings settings;
  // Agent state, one entry per agent in creation order (structure of arrays).
  std::vector<Vec2> positions;
  std::vector<Vec2> velocities;
  std::vector<Vec2> pref_velocities;
  std::vector<Vec2> new_velocities;
  std::vector<float> radii;  // agent ORCA radius, read for every neighbour
  std::vector<AgentSettings> agent_settings;
  std::vector<std::optional<Vec2>> goals;
  // Neighbour lists of the last compute: agent i owns slots [offset[i], offset[i] + max_nb).
  std::vector<std::uint32_t> neighbor_offsets;
  std::vector<std::uint32_t> neighbor_counts;
  std::vector<AgentNeighbor> neighbor_slots;
  bool offsets_dirty = true;

  detail::AgentTree agent_tree;
  detail::ObstacleTree obstacles;
  std::vector<Scratch> scratch;
  std::uint32_t obstacle_count = 0;

  double time_s = 0.0;
  std::int64_t steps = 0;

  std::uint32_t check(AgentId id) const {
    if (id.index >= positions.size()) {
      throw std::out_of_range("AgentId " + std::to_string(id.index) + " is not in this world (" +
                              std::to_string(positions.size()) + " agents)");
    }
    return id.index;
  }

  void prepare() {
    if (obstacles.needs_build()) obstacles.build();
    if (offsets_dirty) {
      const std::size_t n = positions.size();
      neighbor_offsets.resize(n);
      neighbor_counts.assign(n, 0);
      std::uint32_t total = 0;
      for (std::size_t i = 0; i < n; ++i) {
        neighbor_offsets[i] = total;
        total += static_cast<std::uint32_t>(agent_settings[i].max_neighbors);
      }
      neighbor_slots.resize(total);
      offsets_dirty = false;
    }
    if (scratch.size() < static_cast<std::size_t>(settings.threads)) {
      scratch.resize(static_cast<std::size_t>(settings.threads));
    }
  }

  // Preferred velocity from the goal. Reads only agent i's own state, so it runs inside the
  // parallel loop. As RVO2's Circle example: normalise (multiply by 1/|v|), then scale.
  void apply_goal(std::uint32_t i) {
    if (!goals[i]) return;
    Vec2 goal_vector = *goals[i] - positions[i];
    const float speed = agent_settings[i].pref_speed_mps;
    if (abs_sq(goal_vector) > detail::sqr(speed)) goal_vector = normalize(goal_vector) * speed;
    pref_velocities[i] = goal_vector;
  }

  // The query's starting range. The k nearest (ties in the tree's visiting order) within the
  // full range are the same for any starting range above the k-th nearest distance, so when the
  // last list is full, the farthest of those k agents at their current positions bounds it
  // (accepting distances equal to the bound). The tighter start prunes most of the tree walk
  // and the insertions of agents that would be pushed out again. NaN falls back to the full range.
  float neighbor_range_sq(std::uint32_t i, float full_range_sq) const {
    const std::uint32_t k = neighbor_counts[i];
    if (k == 0 || k != static_cast<std::uint32_t>(agent_settings[i].max_neighbors)) {
      return full_range_sq;
    }
    const AgentNeighbor* last = neighbor_slots.data() + neighbor_offsets[i];
    const Vec2 p = positions[i];
    float bound = 0.0F;
    for (std::uint32_t m = 0; m < k; ++m) {
      const Vec2 q = positions[last[m].index];
      const float dx = p.x - q.x;
      const float dy = p.y - q.y;
      const float dist_sq = dx * dx + dy * dy;  // as the leaf scan computes it
      if (!(dist_sq <= bound)) bound = dist_sq;
    }
    if (!(bound < full_range_sq)) return full_range_sq;
    // The next float above the (finite, non-negative) bound.
    const float above = std::bit_cast<float>(std::bit_cast<std::uint32_t>(bound) + 1U);
    return std::min(full_range_sq, above);
  }

  void compute_agent(std::uint32_t i, Scratch& s) {
    apply_goal(i);
    const AgentSettings& a = agent_settings[i];
    detail::SelfParams self;
    self.position = positions[i];
    self.velocity = velocities[i];
    self.pref_velocity = pref_velocities[i];
    self.radius_m = a.radius_m;
    self.obstacle_radius_m = a.obstacle_radius_m.value_or(a.radius_m);
    self.max_speed_mps = a.max_speed_mps;
    self.inv_time_horizon = 1.0F / a.time_horizon_s;
    self.inv_time_horizon_obst = 1.0F / a.time_horizon_obst_s;
    self.inv_time_step = 1.0F / settings.time_step_s;

    s.obstacle_neighbors.clear();
    if (!obstacles.empty()) {
      const float range = a.time_horizon_obst_s * a.max_speed_mps + self.obstacle_radius_m;
      obstacles.query(self.position, detail::sqr(range), s.obstacle_neighbors);
    }
    detail::NeighborList list{neighbor_slots.data() + neighbor_offsets[i], 0,
                              static_cast<std::uint32_t>(a.max_neighbors)};
    if (a.max_neighbors > 0) {
      agent_tree.query(i, self.position, neighbor_range_sq(i, detail::sqr(a.neighbor_dist_m)),
                       list);
    }
    neighbor_counts[i] = list.size;

    s.lines.clear();
    detail::add_obstacle_lines(self, s.obstacle_neighbors, obstacles.vertices(), s.lines);
    const std::size_t num_obstacle_lines = s.lines.size();
    s.lines.resize(num_obstacle_lines + list.size);
    detail::agent_lines(self, i, {list.data, list.size}, positions.data(), velocities.data(),
                        radii.data(), s.lines.data() + num_obstacle_lines);
    new_velocities[i] = detail::solve_velocity(s.lines, num_obstacle_lines, a.max_speed_mps,
                                               self.pref_velocity, s.proj_lines);
  }

  Scratch& thread_scratch() {
#ifdef _OPENMP
    return scratch[static_cast<std::size_t>(omp_get_thread_num())];
#else
    return scratch[0];
#endif
  }

  void move_agent(std::size_t i, float dt) {
    velocities[i] = new_velocities[i];
    positions[i] += velocities[i] * dt;
  }

  // One parallel region: the agent tree (one thread plus tasks), a barrier, all new velocities
  // from the frozen state, a barrier (end of that loop), then, when `move` is set, everyone
  // moves. Each iteration writes only its own agent.
  void run(bool move) {
    prepare();
    agent_tree.prepare(positions.size());
    const auto n = static_cast<std::int64_t>(positions.size());
    const int threads = settings.threads;
    const float dt = settings.time_step_s;
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
      Scratch& s = thread_scratch();
      // The tree's in-place partition order is part of the result; its subtrees are
      // independent, so the team shares them (tasks) without changing it.
#pragma omp single
      {
        for (std::size_t slot = 0; slot < agent_tree.size(); ++slot)
          agent_tree.refresh_position(slot, positions);
        agent_tree.partition();
      }
      // Dynamic chunks: a thread the machine delays does not hold up the rest (each agent's
      // result depends only on the frozen state, not on which thread computes it).
#pragma omp for schedule(dynamic, 64)
      for (std::int64_t i = 0; i < n; ++i)
        compute_agent(static_cast<std::uint32_t>(i), s);
      if (move) {
#pragma omp for schedule(static) nowait
        for (std::int64_t i = 0; i < n; ++i)
          move_agent(static_cast<std::size_t>(i), dt);
      }
    }
    if (move) advance_clock();
  }

  void apply_new_velocities() {
    const float dt = settings.time_step_s;
    for (std::size_t i = 0; i < positions.size(); ++i)
      move_agent(i, dt);
    advance_clock();
  }

  void advance_clock() {
    time_s += static_cast<double>(settings.time_step_s);
    ++steps;
  }
};

namespace {

void validate_world(const WorldSettings& s) {
  if (!(s.time_step_s > 0.0F) || !std::isfinite(s.time_step_s)) {
    throw std::invalid_argument("WorldSettings.time_step_s = " + format_float(s.time_step_s) +
                                ": expected a finite number > 0");
  }
  if (s.threads < 1) {
    throw std::invalid_argument("WorldSettings.threads = " + std::to_string(s.threads) +
                                ": expected an integer >= 1");
  }
}

}  // namespace

World::World(WorldSettings settings) : impl_(std::make_unique<Impl>()) {
  validate_world(settings);
  impl_->settings = settings;
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

AgentId World::add_agent(Vec2 position, const AgentSettings& settings, Vec2 velocity) {
  validate_agent_settings(settings);
  if (!finite(position)) throw std::invalid_argument("add_agent: position must be finite");
  if (!finite(velocity)) throw std::invalid_argument("add_agent: velocity must be finite");
  Impl& w = *impl_;
  const auto id = static_cast<std::uint32_t>(w.positions.size());
  w.positions.push_back(position);
  w.velocities.push_back(velocity);
  w.pref_velocities.emplace_back();
  w.new_velocities.push_back(velocity);
  w.radii.push_back(settings.radius_m);
  w.agent_settings.push_back(settings);
  w.goals.emplace_back();
  w.offsets_dirty = true;
  return AgentId{id};
}

ObstacleId World::add_obstacle(std::span<const Vec2> vertices) {
  if (vertices.size() < 2) {
    throw std::invalid_argument("add_obstacle: expected at least 2 vertices, got " +
                                std::to_string(vertices.size()));
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!finite(vertices[i])) {
      throw std::invalid_argument("add_obstacle: vertex " + std::to_string(i) + " is not finite");
    }
    if (vertices[i] == vertices[(i + 1) % vertices.size()]) {
      throw std::invalid_argument("add_obstacle: vertex " + std::to_string(i) +
                                  " equals the next vertex (zero-length edge)");
    }
  }
  impl_->obstacles.add_polygon(vertices);
  return ObstacleId{impl_->obstacle_count++};
}

void World::set_goal(AgentId agent, Vec2 goal) {
  if (!finite(goal)) throw std::invalid_argument("set_goal: goal must be finite");
  impl_->goals[impl_->check(agent)] = goal;
}
void World::clear_goal(AgentId agent) {
  impl_->goals[impl_->check(agent)].reset();
}
void World::set_pref_velocity(AgentId agent, Vec2 pref_velocity) {
  impl_->pref_velocities[impl_->check(agent)] = pref_velocity;
}
void World::set_agent_settings(AgentId agent, const AgentSettings& settings) {
  validate_agent_settings(settings);
  const std::uint32_t i = impl_->check(agent);
  if (impl_->agent_settings[i].max_neighbors != settings.max_neighbors) {
    impl_->offsets_dirty = true;
  }
  impl_->agent_settings[i] = settings;
  impl_->radii[i] = settings.radius_m;
}
void World::set_position(AgentId agent, Vec2 position) {
  impl_->positions[impl_->check(agent)] = position;
}
void World::set_velocity(AgentId agent, Vec2 velocity) {
  impl_->velocities[impl_->check(agent)] = velocity;
}
void World::set_threads(int threads) {
  WorldSettings s = impl_->settings;
  s.threads = threads;
  validate_world(s);
  impl_->settings.threads = threads;
}

void World::step() {
  impl_->run(true);
}
void World::compute_new_velocities() {
  impl_->run(false);
}
void World::apply_new_velocities() {
  impl_->apply_new_velocities();
}
void World::advance_clock() {
  impl_->advance_clock();
}

std::size_t World::agent_count() const {
  return impl_->positions.size();
}
std::size_t World::obstacle_vertex_count() const {
  // Edge splits happen when the tree is built; build it now so the count is final.
  if (impl_->obstacles.needs_build()) impl_->obstacles.build();
  return impl_->obstacles.vertices().size();
}
Vec2 World::position(AgentId agent) const {
  return impl_->positions[impl_->check(agent)];
}
Vec2 World::velocity(AgentId agent) const {
  return impl_->velocities[impl_->check(agent)];
}
Vec2 World::pref_velocity(AgentId agent) const {
  return impl_->pref_velocities[impl_->check(agent)];
}
Vec2 World::new_velocity(AgentId agent) const {
  return impl_->new_velocities[impl_->check(agent)];
}
std::optional<Vec2> World::goal(AgentId agent) const {
  return impl_->goals[impl_->check(agent)];
}
const AgentSettings& World::settings(AgentId agent) const {
  return impl_->agent_settings[impl_->check(agent)];
}
std::vector<AgentId> World::neighbors(AgentId agent) const {
  const std::uint32_t i = impl_->check(agent);
  std::vector<AgentId> out;
  if (impl_->offsets_dirty || i >= impl_->neighbor_counts.size()) return out;
  const AgentNeighbor* slots = impl_->neighbor_slots.data() + impl_->neighbor_offsets[i];
  for (std::uint32_t k = 0; k < impl_->neighbor_counts[i]; ++k)
    out.push_back({slots[k].index});
  return out;
}

float World::time_step_s() const {
  return impl_->settings.time_step_s;
}
double World::time_s() const {
  return impl_->time_s;
}
std::int64_t World::step_count() const {
  return impl_->steps;
}
int World::threads() const {
  return impl_->settings.threads;
}

}  // namespace pdm::sim
