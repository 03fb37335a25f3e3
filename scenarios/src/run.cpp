// Runs a scenario: builds the World (and the Box2D layer), steps until the stop rule, and
// measures the run. Measures are computed in double from the float state, in a fixed order, so
// they are as deterministic as the trajectory.
#include "pdm/scenarios/run.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "geometry.h"
#include "pdm/common/error.h"
#include "pdm/common/random.h"
#include "pdm/common/text.h"
#include "pdm/sim/physics.h"
#include "pdm/sim/world.h"

namespace pdm::scenarios {
namespace {

using detail::Point;
using detail::to_point;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Fraction along p0->p1 where it crosses segment ab, if it does.
std::optional<double> crossing_fraction(Point p0, Point p1, Point a, Point b) {
  const double rx = p1.x - p0.x;
  const double ry = p1.y - p0.y;
  const double sx = b.x - a.x;
  const double sy = b.y - a.y;
  const double denom = rx * sy - ry * sx;
  if (denom == 0.0) return std::nullopt;
  const double t = ((a.x - p0.x) * sy - (a.y - p0.y) * sx) / denom;
  const double u = ((a.x - p0.x) * ry - (a.y - p0.y) * rx) / denom;
  if (t < 0.0 || t > 1.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return t;
}

class Meter {
 public:
  Meter(const Scenario& s, std::vector<Point> start) : s_(s), previous_(std::move(start)) {
    arrivals_.resize(s.agents.size());
    summary_.highlighted_min_clearance_m = kInf;
    summary_.highlighted_min_center_distance_m = kInf;
    summary_.min_pair_clearance_m = kInf;
    summary_.min_pair_center_distance_m = kInf;
    summary_.min_wall_clearance_m = kInf;
    measure_pairs(previous_);
    measure_walls(previous_, previous_, 0.0);
    measure_arrivals(previous_, 0.0);
  }

  /// Takes the state after a step that ended at time_s.
  void add_step(const std::vector<Point>& now, double time_s, double dt_s) {
    const std::size_t h = s_.highlighted;
    summary_.highlighted_path_length_m +=
        std::hypot(now[h].x - previous_[h].x, now[h].y - previous_[h].y);
    if (s_.exit_line && !summary_.highlighted_exit_time_s) {
      if (auto f = crossing_fraction(previous_[h], now[h], to_point(s_.exit_line->from),
                                     to_point(s_.exit_line->to)))
        summary_.highlighted_exit_time_s = time_s - dt_s + *f * dt_s;
    }
    measure_pairs(now);
    measure_walls(previous_, now, time_s);
    measure_arrivals(now, time_s);
    previous_ = now;
  }

  bool highlighted_arrived() const { return arrivals_[s_.highlighted].has_value(); }
  std::optional<double> highlighted_arrival() const { return arrivals_[s_.highlighted]; }
  bool all_arrived() const { return pending_ == 0; }

  RunSummary finish(std::int64_t steps, double time_s) {
    summary_.steps = steps;
    summary_.simulated_time_s = time_s;
    summary_.highlighted_arrival_time_s = arrivals_[s_.highlighted];
    double last = 0.0;
    for (std::size_t i = 0; i < s_.agents.size(); ++i) {
      if (!s_.agents[i].goal) continue;
      if (!arrivals_[i])
        summary_.not_arrived.push_back(i);
      else
        last = std::max(last, *arrivals_[i]);
    }
    if (summary_.not_arrived.empty()) summary_.all_arrived_time_s = last;
    return summary_;
  }

  const std::vector<std::optional<double>>& arrivals() const { return arrivals_; }

 private:
  void measure_pairs(const std::vector<Point>& p) {
    const std::size_t n = p.size();
    const double body2 = 2.0 * static_cast<double>(s_.body_radius_m);
    for (std::size_t i = 0; i < n; ++i) {
      const double ri = s_.agents[i].settings.radius_m;
      for (std::size_t j = i + 1; j < n; ++j) {
        const double d = std::hypot(p[i].x - p[j].x, p[i].y - p[j].y);
        const double clearance = d - ri - s_.agents[j].settings.radius_m;
        summary_.min_pair_center_distance_m = std::min(summary_.min_pair_center_distance_m, d);
        summary_.min_pair_clearance_m = std::min(summary_.min_pair_clearance_m, clearance);
        summary_.max_body_overlap_m = std::max(summary_.max_body_overlap_m, body2 - d);
        if (i == s_.highlighted || j == s_.highlighted) {
          summary_.highlighted_min_center_distance_m =
              std::min(summary_.highlighted_min_center_distance_m, d);
          summary_.highlighted_min_clearance_m =
              std::min(summary_.highlighted_min_clearance_m, clearance);
        }
      }
    }
  }

  void measure_walls(const std::vector<Point>& before, const std::vector<Point>& now, double) {
    for (std::size_t i = 0; i < now.size(); ++i) {
      bool crossed = false;
      for (const Obstacle& o : s_.obstacles) {
        const auto& v = o.vertices;
        summary_.min_wall_clearance_m =
            std::min(summary_.min_wall_clearance_m,
                     detail::distance_to_obstacle(now[i], v) - s_.body_radius_m);
        crossed = crossed || detail::point_in_polygon(now[i], v);
        const std::size_t edges = v.size() == 2 ? 1 : v.size();
        for (std::size_t e = 0; e < edges && !crossed; ++e)
          crossed =
              crossing_fraction(before[i], now[i], to_point(v[e]), to_point(v[(e + 1) % v.size()]))
                  .has_value();
      }
      if (crossed) ++summary_.wall_crossings;
    }
  }

  void measure_arrivals(const std::vector<Point>& p, double time_s) {
    pending_ = 0;
    const double tolerance = s_.goal_tolerance_m;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto& goal = s_.agents[i].goal;
      if (!goal || arrivals_[i]) continue;
      if (std::hypot(p[i].x - goal->x, p[i].y - goal->y) <= tolerance)
        arrivals_[i] = time_s;
      else
        ++pending_;
    }
  }

  const Scenario& s_;
  std::vector<Point> previous_;
  std::vector<std::optional<double>> arrivals_;
  std::size_t pending_ = 0;
  RunSummary summary_;
};

std::vector<Point> positions(const sim::World& world) {
  std::vector<Point> out(world.agent_count());
  for (std::uint32_t i = 0; i < out.size(); ++i)
    out[i] = to_point(world.position(sim::AgentId{i}));
  return out;
}

sim::World build_world(const Scenario& s, int threads) {
  sim::World world(sim::WorldSettings{s.time_step_s, std::max(threads, 1)});
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const ScenarioAgent& a = s.agents[i];
    try {
      const sim::AgentId id = world.add_agent(a.start, a.settings);
      if (a.goal)
        world.set_goal(id, a.waypoints.empty() ? *a.goal : a.waypoints.front().from);
      else
        world.set_pref_velocity(id, {});  // standing: zero preferred velocity, still yields
    } catch (const std::invalid_argument& e) {
      throw InputError(s.source, 0, "agents[" + std::to_string(i) + "] (" + a.group + ")",
                       std::string("rejected by the simulator: ") + e.what());
    }
  }
  for (const Obstacle& o : s.obstacles)
    world.add_obstacle(o.vertices);
  return world;
}

/// Nearest point to p of the segment shrunk at both ends by `shrink_m` (its midpoint when the
/// segment is shorter than 2 * shrink_m), in double.
Point nearest_on_shrunk_segment(Point p, Point a, Point b, double shrink_m) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double length = std::hypot(dx, dy);
  if (length <= 2.0 * shrink_m) return {0.5 * (a.x + b.x), 0.5 * (a.y + b.y)};
  const double f = shrink_m / length;
  const Point a2{a.x + f * dx, a.y + f * dy};
  const double ux = (1.0 - 2.0 * f) * dx;
  const double uy = (1.0 - 2.0 * f) * dy;
  const double t =
      std::clamp(((p.x - a2.x) * ux + (p.y - a2.y) * uy) / (ux * ux + uy * uy), 0.0, 1.0);
  return {a2.x + t * ux, a2.y + t * uy};
}

/// Sets preferred velocities between steps and moves agents on from waypoint to waypoint (then
/// to the goal), in agent order. Point waypoints and goals are left to the World (RVO2's rule,
/// goal - p shortened to the preferred speed) unless the scenario adds noise; segment waypoints
/// and noise set the preferred velocity directly.
class Router {
 public:
  Router(const Scenario& s, const sim::World& world)
      : s_(s), next_(s.agents.size(), 0), previous_(positions(world)) {}

  void update(sim::World& world) {
    const std::int64_t step = world.step_count();
    for (std::uint32_t i = 0; i < next_.size(); ++i) {
      const ScenarioAgent& a = s_.agents[i];
      if (!a.goal) continue;  // standing agents keep their zero preferred velocity
      const sim::AgentId id{i};
      const sim::Vec2 p = world.position(id);
      const bool moved_on = advance(i, to_point(p));
      previous_[i] = to_point(p);
      const bool on_segment = next_[i] < a.waypoints.size() && a.waypoints[next_[i]].is_segment();
      if (!on_segment && s_.pref_velocity_noise_mps <= 0.0F) {
        if (moved_on)
          world.set_goal(id, next_[i] < a.waypoints.size() ? a.waypoints[next_[i]].from : *a.goal);
        continue;
      }
      world.clear_goal(id);
      world.set_pref_velocity(id, preferred_velocity(a, p, next_[i]) + noise(i, step));
    }
  }

 private:
  /// Passes at most one waypoint per step; true when it did.
  bool advance(std::uint32_t i, Point p) {
    const ScenarioAgent& a = s_.agents[i];
    if (next_[i] >= a.waypoints.size()) return false;
    const Waypoint& w = a.waypoints[next_[i]];
    bool passed = false;
    if (w.is_segment()) {
      passed = crossing_fraction(previous_[i], p, to_point(w.from), to_point(w.to)).has_value();
    } else {
      passed = std::hypot(p.x - w.from.x, p.y - w.from.y) <= s_.waypoint_tolerance_m;
    }
    if (passed) ++next_[i];
    return passed;
  }

  sim::Vec2 preferred_velocity(const ScenarioAgent& a, sim::Vec2 p, std::size_t next) const {
    const float speed = a.settings.pref_speed_mps;
    if (next < a.waypoints.size() && a.waypoints[next].is_segment()) {
      const Waypoint& w = a.waypoints[next];
      const double wall_radius = a.settings.obstacle_radius_m.value_or(a.settings.radius_m);
      const Point q =
          nearest_on_shrunk_segment(to_point(p), to_point(w.from), to_point(w.to), wall_radius);
      const double dx = q.x - p.x;
      const double dy = q.y - p.y;
      const double d = std::hypot(dx, dy);
      // Exactly on the segment (crossed during the next step): head for what comes after it.
      if (d < 1e-6) return preferred_velocity(a, p, next + 1);
      return sim::Vec2{static_cast<float>(dx / d * speed), static_cast<float>(dy / d * speed)};
    }
    // RVO2's rule, as World::step applies it to a goal.
    sim::Vec2 v = (next < a.waypoints.size() ? a.waypoints[next].from : *a.goal) - p;
    if (sim::abs_sq(v) > speed * speed) v = sim::normalize(v) * speed;
    return v;
  }

  sim::Vec2 noise(std::uint32_t i, std::int64_t step) const {
    const float amplitude = s_.pref_velocity_noise_mps;
    if (amplitude <= 0.0F) return {};
    constexpr std::uint64_t kNoiseStream = 0x6E6F697365ULL;  // apart from the groups' streams
    const auto n = static_cast<std::uint64_t>(step);
    const double length = amplitude * pdm::keyed_uniform01(s_.crowd_seed, kNoiseStream, i, 2 * n);
    const double angle =
        2.0 * std::numbers::pi * pdm::keyed_uniform01(s_.crowd_seed, kNoiseStream, i, 2 * n + 1);
    return {static_cast<float>(length * std::cos(angle)),
            static_cast<float>(length * std::sin(angle))};
  }

  const Scenario& s_;
  std::vector<std::size_t> next_;
  std::vector<Point> previous_;
};

}  // namespace

RunResult run_scenario(const Scenario& s, const RunOptions& options) {
  if (options.record_every_n_steps < 0)
    throw InputError("", 0, "record_every_n_steps", "expected >= 0");
  sim::World world = build_world(s, options.threads);
  std::unique_ptr<sim::PhysicsLayer> physics;
  if (s.physics == PhysicsMode::box2d) {
    physics = std::make_unique<sim::PhysicsLayer>(world, sim::PhysicsSettings{s.body_radius_m});
    for (const Obstacle& o : s.obstacles)
      physics->add_wall(o.vertices);
  }

  RunResult result;
  result.record_every_n_steps = options.record_every_n_steps;
  const bool record = options.record_every_n_steps > 0;
  if (record) result.trajectory.record(world);
  Meter meter(s, positions(world));
  Router router(s, world);
  router.update(world);

  const double dt = s.time_step_s;
  const auto max_steps = static_cast<std::int64_t>(std::ceil(s.duration_limit_s / dt - 1e-9));
  std::optional<std::int64_t> stop_at;  // step count at which the grace period ends
  std::int64_t step = 0;
  while (step < max_steps) {
    if (physics)
      physics->step();
    else
      world.step();
    ++step;
    meter.add_step(positions(world), world.time_s(), dt);
    router.update(world);
    if (record && step % options.record_every_n_steps == 0) result.trajectory.record(world);
    if (options.stop == StopRule::all_arrived && meter.all_arrived()) break;
    if (options.stop == StopRule::highlighted_arrival && meter.highlighted_arrived()) {
      if (!stop_at)
        stop_at = step + static_cast<std::int64_t>(std::llround(s.arrival_grace_s / dt));
      if (step >= *stop_at) break;
    }
  }
  result.summary = meter.finish(step, world.time_s());
  result.arrival_times_s = meter.arrivals();
  return result;
}

std::string format_summary(const Scenario& s, const RunSummary& r) {
  auto seconds = [](std::optional<double> t) {
    return t ? format_fixed(*t, 3) + " s" : std::string("never");
  };
  auto metres = [](double v) {
    return std::isfinite(v) ? format_fixed(v, 3) + " m" : std::string("-");
  };
  std::string not_arrived = std::to_string(r.not_arrived.size());
  if (!r.not_arrived.empty()) {
    not_arrived += " (";
    for (std::size_t k = 0; k < r.not_arrived.size() && k < 10; ++k)
      not_arrived += (k ? ", " : "") + std::to_string(r.not_arrived[k]);
    not_arrived += r.not_arrived.size() > 10 ? ", ...)" : ")";
  }
  const std::pair<std::string, std::string> rows[] = {
      {"scenario", s.name + " (" + std::to_string(s.agents.size()) + " agents, physics " +
                       std::string(to_string(s.physics)) + ", seed " +
                       std::to_string(s.crowd_seed) + ")"},
      {"steps", std::to_string(r.steps) + " (dt " + format_float(s.time_step_s) + " s)"},
      {"simulated time", format_fixed(r.simulated_time_s, 3) + " s"},
      {"highlighted arrival", seconds(r.highlighted_arrival_time_s)},
      {"highlighted exit", s.exit_line ? seconds(r.highlighted_exit_time_s) : "(no exit line)"},
      {"highlighted path", metres(r.highlighted_path_length_m)},
      {"highlighted clearance", metres(r.highlighted_min_clearance_m) + " (ORCA radii)"},
      {"highlighted min dist", metres(r.highlighted_min_center_distance_m) + " (centres)"},
      {"not arrived", not_arrived},
      {"min pair clearance", metres(r.min_pair_clearance_m) + " (ORCA radii)"},
      {"max body overlap", metres(r.max_body_overlap_m)},
      {"min wall clearance", metres(r.min_wall_clearance_m) + " (body)"},
      {"wall crossings", std::to_string(r.wall_crossings)},
  };
  std::size_t width = 0;
  for (const auto& [label, value] : rows)
    width = std::max(width, label.size());
  std::string out;
  for (const auto& [label, value] : rows)
    out += "  " + label + ":" + std::string(width - label.size() + 1, ' ') + value + "\n";
  return out;
}

}  // namespace pdm::scenarios
