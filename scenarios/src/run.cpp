// Runs a scenario: builds the World (and the Box2D layer), steps until the stop rule, and
// measures the run. Measures are computed in double from the float state, in a fixed order, so
// they are as deterministic as the trajectory.
#include "pdm/scenarios/run.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "geometry.h"
#include "pdm/common/error.h"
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
        world.set_goal(id, a.waypoints.empty() ? *a.goal : a.waypoints.front());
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

/// Moves agents on from waypoint to waypoint (then to the goal) between steps, in agent order.
class Router {
 public:
  explicit Router(const Scenario& s) : s_(s), next_(s.agents.size(), 0) {}
  void update(sim::World& world) {
    const double tolerance = s_.waypoint_tolerance_m;
    for (std::uint32_t i = 0; i < next_.size(); ++i) {
      const ScenarioAgent& a = s_.agents[i];
      if (next_[i] >= a.waypoints.size()) continue;
      const sim::Vec2 p = world.position(sim::AgentId{i});
      const sim::Vec2 w = a.waypoints[next_[i]];
      if (std::hypot(static_cast<double>(p.x) - w.x, static_cast<double>(p.y) - w.y) > tolerance)
        continue;
      ++next_[i];
      world.set_goal(sim::AgentId{i},
                     next_[i] < a.waypoints.size() ? a.waypoints[next_[i]] : *a.goal);
    }
  }

 private:
  const Scenario& s_;
  std::vector<std::size_t> next_;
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
  Router router(s);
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
