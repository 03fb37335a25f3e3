// Expansion of agent groups into the agent list, and validation of the expanded scenario.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "geometry.h"
#include "pdm/common/enum_names.h"
#include "pdm/common/error.h"
#include "pdm/common/random.h"
#include "pdm/common/text.h"
#include "pdm/scenarios/scenario.h"

namespace pdm::scenarios {
namespace {

using pdm::keyed_uniform01;

class Draws {
 public:
  Draws(std::uint64_t seed, std::size_t group) : seed_(seed), group_(group) {}
  /// Uniform in [lo, hi].
  double uniform(std::size_t agent, std::uint64_t draw, double lo, double hi) const {
    return lo + (hi - lo) * keyed_uniform01(seed_, group_, agent, draw);
  }
  sim::Vec2 jitter(std::size_t agent, float jitter_m) const {
    if (jitter_m <= 0.0F) return {};
    return {static_cast<float>(uniform(agent, 0, -jitter_m, jitter_m)),
            static_cast<float>(uniform(agent, 1, -jitter_m, jitter_m))};
  }

 private:
  std::uint64_t seed_;
  std::uint64_t group_;
};

std::string group_label(const Scenario& s, std::size_t k) {
  return "groups[" + std::to_string(k) + "] (" + s.groups[k].name + ")";
}

[[noreturn]] void fail_group(const Scenario& s, std::size_t k, const std::string& message) {
  throw InputError(s.source, s.groups[k].line, group_label(s, k), message);
}

/// RVO2's Circle example places agent i at radius * (cos a, sin a) with
/// a = i * 2.0f * M_PI / N evaluated as float(i * 2.0f), then double; we repeat that order.
sim::Vec2 ring_position(const GroupSpec& g, int i) {
  const double angle = static_cast<double>(static_cast<float>(i) * 2.0F) * std::numbers::pi /
                           static_cast<double>(static_cast<float>(g.count)) +
                       g.phase_deg * std::numbers::pi / 180.0;
  const sim::Vec2 unit{static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle))};
  const sim::Vec2 p = g.ring_radius_m * unit;
  return g.center == sim::Vec2{} ? p : g.center + p;
}

/// Rejection sampling with a bucket grid (cells no smaller than the separation, at most 256 per
/// axis) and a bounded number of tries, so that hostile inputs cannot make loading slow.
std::vector<sim::Vec2> random_positions(const Scenario& s, std::size_t k) {
  const GroupSpec& g = s.groups[k];
  const Draws draws(s.crowd_seed, k);
  const double width = static_cast<double>(g.rect_max.x) - g.rect_min.x;
  const double height = static_cast<double>(g.rect_max.y) - g.rect_min.y;
  const double sep = g.min_separation_m;
  const int nx = std::clamp(sep > 0.0 ? static_cast<int>(width / sep) : 1, 1, 256);
  const int ny = std::clamp(sep > 0.0 ? static_cast<int>(height / sep) : 1, 1, 256);
  std::vector<std::vector<std::size_t>> cells(static_cast<std::size_t>(nx) * ny);
  auto cell_of = [&](sim::Vec2 p) {
    const int cx = std::clamp(static_cast<int>((p.x - g.rect_min.x) / width * nx), 0, nx - 1);
    const int cy = std::clamp(static_cast<int>((p.y - g.rect_min.y) / height * ny), 0, ny - 1);
    return std::pair{cx, cy};
  };
  std::vector<sim::Vec2> out;
  const std::uint64_t budget = 100ULL * static_cast<std::uint64_t>(g.count) + 1000ULL;
  std::uint64_t draw = 0;
  while (out.size() < static_cast<std::size_t>(g.count) && draw < budget) {
    const std::size_t i = out.size();
    const sim::Vec2 p{
        static_cast<float>(draws.uniform(i, 2 * draw, g.rect_min.x, g.rect_max.x)),
        static_cast<float>(draws.uniform(i, 2 * draw + 1, g.rect_min.y, g.rect_max.y))};
    ++draw;
    const auto [cx, cy] = cell_of(p);
    bool free = true;
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, ny - 1) && free; ++y)
      for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, nx - 1) && free; ++x)
        for (std::size_t j : cells[static_cast<std::size_t>(y) * nx + x]) {
          const double dx = static_cast<double>(p.x) - out[j].x;
          const double dy = static_cast<double>(p.y) - out[j].y;
          if (dx * dx + dy * dy < sep * sep) free = false;
        }
    if (!free) continue;
    cells[static_cast<std::size_t>(cy) * nx + cx].push_back(i);
    out.push_back(p);
  }
  if (out.size() < static_cast<std::size_t>(g.count))
    fail_group(s, k,
               "cannot place " + std::to_string(g.count) + " agents " +
                   format_float(g.min_separation_m) + " m apart in the rectangle (placed " +
                   std::to_string(out.size()) + " in " + std::to_string(budget) +
                   " draws); enlarge it or lower min_separation_m");
  return out;
}

std::vector<sim::Vec2> group_starts(const Scenario& s, std::size_t k) {
  const GroupSpec& g = s.groups[k];
  std::vector<sim::Vec2> starts;
  const Draws draws(s.crowd_seed, k);
  switch (g.kind) {
    case GroupKind::list:
      for (const auto& a : g.agents)
        starts.push_back(a.start);
      break;
    case GroupKind::ring:
      for (int i = 0; i < g.count; ++i)
        starts.push_back(ring_position(g, i) + draws.jitter(i, g.jitter_m));
      break;
    case GroupKind::grid:
      for (int row = 0; row < g.rows; ++row)
        for (int col = 0; col < g.columns; ++col) {
          const int i = row * g.columns + col;
          const float shift = row % 2 == 1 ? g.odd_row_shift_m : 0.0F;
          const sim::Vec2 p{g.origin.x + shift + static_cast<float>(col) * g.spacing_m.x,
                            g.origin.y + static_cast<float>(row) * g.spacing_m.y};
          starts.push_back(p + draws.jitter(i, g.jitter_m));
        }
      break;
    case GroupKind::random_in_rect:
      starts = random_positions(s, k);
      break;
  }
  return starts;
}

std::optional<sim::Vec2> group_goal(const GroupSpec& g, std::size_t i, sim::Vec2 start,
                                    sim::Vec2 unjittered) {
  switch (g.goal_rule) {
    case GoalRule::none:
      return std::nullopt;
    case GoalRule::point:
      return g.goal;
    case GoalRule::offset:
      return start + g.goal_offset;
    case GoalRule::grid: {
      const auto columns = static_cast<std::size_t>(std::max(g.columns, 1));
      const std::size_t column = i % columns, row = i / columns;
      return sim::Vec2{g.goal_origin.x + static_cast<float>(column) * g.goal_spacing_m.x,
                       g.goal_origin.y + static_cast<float>(row) * g.goal_spacing_m.y};
    }
    case GoalRule::antipode:
      // RVO2's Circle: goal = -position (exactly), so jitter does not move the goal.
      if (g.center == sim::Vec2{}) return -unjittered;
      return g.center + (g.center - unjittered);
  }
  return std::nullopt;
}

void check_settings(const Scenario& s, std::size_t k, std::size_t member, const ScenarioAgent& a) {
  if (a.settings.pref_speed_mps > a.settings.max_speed_mps)
    fail_group(s, k,
               "agent " + std::to_string(member) + ": pref_speed_mps " +
                   format_float(a.settings.pref_speed_mps) + " exceeds max_speed_mps " +
                   format_float(a.settings.max_speed_mps));
}

void check_positions(const Scenario& s, const std::vector<std::size_t>& group_of,
                     const std::vector<std::size_t>& member_of) {
  auto where = [&](std::size_t i) {
    return group_label(s, group_of[i]) + " agent " + std::to_string(member_of[i]);
  };
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const ScenarioAgent& a = s.agents[i];
    for (const Obstacle& o : s.obstacles) {
      if (detail::point_in_polygon(detail::to_point(a.start), o.vertices))
        fail_group(
            s, group_of[i],
            "agent " + std::to_string(member_of[i]) + " starts inside obstacle \"" + o.name + "\"");
      if (a.goal && detail::point_in_polygon(detail::to_point(*a.goal), o.vertices))
        fail_group(s, group_of[i],
                   "agent " + std::to_string(member_of[i]) + " has its goal inside obstacle \"" +
                       o.name + "\"");
      // A segment (a doorway) may end on the walls it spans; its midpoint must be free.
      for (const Waypoint& w : a.waypoints)
        if (detail::point_in_polygon({0.5 * (static_cast<double>(w.from.x) + w.to.x),
                                      0.5 * (static_cast<double>(w.from.y) + w.to.y)},
                                     o.vertices))
          fail_group(s, group_of[i],
                     "agent " + std::to_string(member_of[i]) +
                         " has a waypoint inside obstacle \"" + o.name + "\"");
    }
  }
  // Bodies may not start overlapping: sweep agents sorted by x.
  std::vector<std::size_t> order(s.agents.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return s.agents[a].start.x < s.agents[b].start.x ||
           (s.agents[a].start.x == s.agents[b].start.x && a < b);
  });
  const double min_dist = 2.0 * static_cast<double>(s.body_radius_m);
  for (std::size_t a = 0; a < order.size(); ++a) {
    const sim::Vec2 p = s.agents[order[a]].start;
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const sim::Vec2 q = s.agents[order[b]].start;
      if (static_cast<double>(q.x) - p.x >= min_dist) break;
      if (std::hypot(static_cast<double>(q.x) - p.x, static_cast<double>(q.y) - p.y) < min_dist) {
        const std::size_t i = std::min(order[a], order[b]);
        const std::size_t j = std::max(order[a], order[b]);
        throw InputError(
            s.source, s.groups[group_of[j]].line, where(j),
            "starts within two body radii (" + format_double(min_dist) + " m) of " + where(i));
      }
    }
  }
}

}  // namespace

std::string_view to_string(Role role) {
  static constexpr EnumNames<Role, 3> kNames{
      {{{Role::crowd, "crowd"}, {Role::standing, "standing"}, {Role::highlighted, "highlighted"}}}};
  return kNames.name(role);
}

std::string_view to_string(PhysicsMode mode) {
  return mode == PhysicsMode::box2d ? "box2d" : "none";
}

void SettingsPatch::apply_to(sim::AgentSettings& s) const {
  if (neighbor_dist_m) s.neighbor_dist_m = *neighbor_dist_m;
  if (max_neighbors) s.max_neighbors = *max_neighbors;
  if (time_horizon_s) s.time_horizon_s = *time_horizon_s;
  if (time_horizon_obst_s) s.time_horizon_obst_s = *time_horizon_obst_s;
  if (radius_m) s.radius_m = *radius_m;
  if (max_speed_mps) s.max_speed_mps = *max_speed_mps;
  if (pref_speed_mps) s.pref_speed_mps = *pref_speed_mps;
  if (obstacle_radius_m) s.obstacle_radius_m = *obstacle_radius_m;
}

void SettingsPatch::merge(const SettingsPatch& o) {
  auto take = [](auto& mine, const auto& theirs) {
    if (theirs) mine = theirs;
  };
  take(neighbor_dist_m, o.neighbor_dist_m);
  take(max_neighbors, o.max_neighbors);
  take(time_horizon_s, o.time_horizon_s);
  take(time_horizon_obst_s, o.time_horizon_obst_s);
  take(radius_m, o.radius_m);
  take(max_speed_mps, o.max_speed_mps);
  take(pref_speed_mps, o.pref_speed_mps);
  take(obstacle_radius_m, o.obstacle_radius_m);
}

void expand_agents(Scenario& s) {
  std::vector<ScenarioAgent> agents;
  std::vector<std::size_t> group_of;
  std::vector<std::size_t> member_of;
  std::size_t highlighted_count = 0;
  for (std::size_t k = 0; k < s.groups.size(); ++k) {
    const GroupSpec& g = s.groups[k];
    constexpr std::size_t kMaxAgents = 20000;
    if (agents.size() + static_cast<std::size_t>(std::max(g.count, 0)) + g.agents.size() >
        kMaxAgents)
      fail_group(s, k, "a scenario holds at most " + std::to_string(kMaxAgents) + " agents");
    const std::vector<sim::Vec2> starts = group_starts(s, k);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      ScenarioAgent a;
      a.start = starts[i];
      a.role = g.highlighted_index && static_cast<std::size_t>(*g.highlighted_index) == i
                   ? Role::highlighted
                   : g.role;
      a.group = g.name;
      a.settings = s.agent_defaults;
      g.settings.apply_to(a.settings);
      if (g.kind == GroupKind::list) {
        a.goal = g.agents[i].goal;
        a.waypoints = g.agents[i].waypoints;
        g.agents[i].settings.apply_to(a.settings);
      } else {
        const sim::Vec2 base =
            g.kind == GroupKind::ring ? ring_position(g, static_cast<int>(i)) : starts[i];
        a.goal = group_goal(g, i, starts[i], base);
        if (a.goal) a.waypoints = g.waypoints;
        for (const auto& [index, patch] : g.overrides)
          if (static_cast<std::size_t>(index) == i) patch.apply_to(a.settings);
      }
      if (a.role == Role::highlighted) {
        s.highlighted_overrides.apply_to(a.settings);
        s.highlighted = agents.size();
        ++highlighted_count;
      }
      check_settings(s, k, i, a);
      agents.push_back(std::move(a));
      group_of.push_back(k);
      member_of.push_back(i);
    }
  }
  if (highlighted_count != 1)
    throw InputError(s.source, 0, "groups",
                     "expected exactly one agent with role \"highlighted\", found " +
                         std::to_string(highlighted_count));
  s.agents = std::move(agents);
  check_positions(s, group_of, member_of);
}

}  // namespace pdm::scenarios
