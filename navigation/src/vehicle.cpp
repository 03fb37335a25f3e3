#include "pdm/navigation/vehicle.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pdm/common/enum_names.h"
#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/navigation/complementary.h"

namespace pdm::navigation {
namespace {

struct VehicleState {
  double x = 0.0;
  double y = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
};

struct Control {
  double accel_mps2 = 0.0;
  double steer_rad = 0.0;
};

VehicleState advance(VehicleState s, Control u, const VehicleSpec& spec, double dt) {
  s.x += s.speed_mps * std::cos(s.heading_rad) * dt;
  s.y += s.speed_mps * std::sin(s.heading_rad) * dt;
  s.heading_rad += s.speed_mps * std::tan(u.steer_rad) / spec.wheelbase_m * dt;
  s.speed_mps = std::max(0.0, s.speed_mps + u.accel_mps2 * dt);
  return s;
}

/// Distance from a point to the vehicle's rectangular body, extended `ahead_m` in front (0 inside).
double clearance(const VehicleState& s, const VehicleSpec& spec, Point2 p, double ahead_m = 0.0) {
  const double c = std::cos(s.heading_rad);
  const double sn = std::sin(s.heading_rad);
  const double dx = p.x - s.x;
  const double dy = p.y - s.y;
  const double lx = c * dx + sn * dy;
  const double ly = -sn * dx + c * dy;
  const double half = 0.5 * spec.length_m;
  const double ox = lx > half ? std::max(lx - half - ahead_m, 0.0) : std::max(-lx - half, 0.0);
  const double oy = std::max(std::abs(ly) - 0.5 * spec.width_m, 0.0);
  return std::hypot(ox, oy);
}

double direction(const CrossingCase& c) {
  return c.goal_y_m >= c.start_y_m ? 1.0 : -1.0;
}

/// The line a waiting pedestrian does not cross, on its start side.
double wait_line_y(const Road& road, const CrossingCase& c) {
  return -direction(c) * (road.half_width_m + road.kerb_wait_offset_m);
}

bool past(double y, double line, double dir) {
  return dir * (y - line) > 1e-12;
}

double walk(double y, const CrossingCase& c, double dt) {
  const double dir = direction(c);
  const double next = y + dir * c.speed_mps * dt;
  return dir > 0 ? std::min(next, c.goal_y_m) : std::max(next, c.goal_y_m);
}

/// A submissive pedestrian waits while a vehicle is coming: moving, not yet past the crossing,
/// and due within a few seconds.
bool vehicle_approaching(const VehicleState& v, const CrossingScenario& sc, const CrossingCase& c) {
  const double rear = v.x - 0.5 * sc.vehicle.length_m;
  const double front = v.x + 0.5 * sc.vehicle.length_m;
  if (rear > sc.road.crossing_x_m + c.body_radius_m) return false;
  if (v.speed_mps < 0.5) return false;
  const double gap_m = std::max(0.0, sc.road.crossing_x_m - front);
  return gap_m / v.speed_mps < 6.0;
}

/// The pedestrian's real behaviour, by its dominance.
double pedestrian_step(double y, const CrossingScenario& sc, const CrossingCase& c,
                       const VehicleState& vehicle, double dt) {
  double next = walk(y, c, dt);
  const double line = wait_line_y(sc.road, c);
  const bool submissive = c.dominance < sc.dominance_threshold;
  if (submissive && !past(y, line, direction(c)) && vehicle_approaching(vehicle, sc, c))
    next = direction(c) > 0 ? std::min(next, line) : std::max(next, line);
  return next;
}

/// The planner's prediction over the horizon: with s > 0, a submissive pedestrian not yet on the
/// road is expected to stop at the kerb; otherwise (and always with s = 0) it keeps walking.
std::vector<double> predict(double y, const CrossingScenario& sc, const CrossingCase& c,
                            const PlannerSettings& pl, int steps) {
  const bool expect_wait = pl.safety_s > 0.0 && c.dominance < sc.dominance_threshold &&
                           !past(y, wait_line_y(sc.road, c), direction(c));
  const double line = wait_line_y(sc.road, c);
  std::vector<double> ys(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    y = walk(y, c, sc.time_step_s);
    if (expect_wait) y = direction(c) > 0 ? std::min(y, line) : std::max(y, line);
    ys[static_cast<std::size_t>(k)] = y;
  }
  return ys;
}

struct Rollout {
  bool feasible = true;
  double cost = 0.0;
  double min_clearance_m = std::numeric_limits<double>::infinity();
};

// Speed, lane, heading, comfort and manoeuvre terms of one rollout step; `reach` is the body's
// lateral half extent.
double comfort_cost(const VehicleState& s, Control u, double v_ref, double reach,
                    const CrossingScenario& sc, const PlannerSettings& pl) {
  const VehicleSpec& spec = sc.vehicle;
  const Road& road = sc.road;
  const double v_des = sc.vehicle_speed_mps;
  const double accel_limit = u.accel_mps2 >= 0 ? spec.max_accel_mps2 : spec.max_brake_mps2;
  const double lateral = s.y - road.lane_center_y_m;
  const double yaw_rate = s.speed_mps * std::tan(u.steer_rad) / spec.wheelbase_m;
  double step_cost = pl.w_speed * std::pow((s.speed_mps - v_ref) / v_des, 2) +
                     pl.w_lateral * std::pow(lateral / road.lane_half_width_m, 2) +
                     pl.w_heading * s.heading_rad * s.heading_rad +
                     pl.w_accel * std::pow(u.accel_mps2 / accel_limit, 2) +
                     pl.w_yaw * std::pow(yaw_rate / 0.5, 2);
  if (std::abs(lateral) + reach > road.lane_half_width_m) step_cost += pl.w_lane;
  return step_cost;
}

// The speed the cost tracks: the desired speed, or while yielding the comfortable stopping
// profile to the stop line (0 at the line).
double reference_speed(const VehicleState& s, bool yielding, double stop_line_x,
                       const CrossingScenario& sc, const PlannerSettings& pl) {
  const double v_des = sc.vehicle_speed_mps;
  if (!yielding) return v_des;
  const double to_line_m = std::max(0.0, stop_line_x - (s.x + 0.5 * sc.vehicle.length_m));
  return std::min(v_des, std::sqrt(2.0 * pl.comfort_brake_mps2 * to_line_m));
}

Rollout evaluate(const VehicleState& start, Control u, double prev_accel,
                 const CrossingScenario& sc, const CrossingCase& c,
                 const std::vector<double>& predicted_y, const PlannerSettings& pl) {
  const VehicleSpec& spec = sc.vehicle;
  const Road& road = sc.road;
  const double dt = sc.time_step_s;
  const double ped_weight = pl.c_ped * std::exp(-pl.safety_s * c.dominance);
  // Crossing rule: a vehicle still before the stop line does not pass it while a pedestrian is
  // (predicted to be) on the road. A vehicle already past it is committed.
  const double stop_line_x = road.crossing_x_m - pl.stop_line_offset_m;
  const bool rule_applies = pl.crossing_rule && start.x + 0.5 * spec.length_m <= stop_line_x;
  // Yielding (a pedestrian predicted on the road within the horizon): the vehicle must stay able
  // to stop before the line (hard: braking at max_brake from the state after this control's
  // first step, so a feasible control always remains at the next re-plan), and the speed term
  // tracks the comfortable stopping profile to the line (0 at the line): a full stop is the
  // cheapest way to wait, a crawl towards the pedestrian's path costs more than standing.
  // Without stop_at_line the rollout, its control held over the whole horizon, may not pass the
  // line, which only allows ever slower approaches (a crawl).
  const bool yielding = rule_applies && pl.stop_at_line &&
                        std::any_of(predicted_y.begin(), predicted_y.end(),
                                    [&](double py) { return std::abs(py) < road.half_width_m; });
  bool first_step = true;
  Rollout r;
  r.cost += pl.w_jerk * std::pow((u.accel_mps2 - prev_accel) / spec.max_brake_mps2, 2);
  VehicleState s = start;
  for (double py : predicted_y) {
    s = advance(s, u, spec, dt);
    // Body corners' lateral reach (small heading): half width plus the heading's sweep.
    const double reach =
        0.5 * spec.width_m + 0.5 * spec.length_m * std::abs(std::sin(s.heading_rad));
    if (std::abs(s.y) + reach > road.half_width_m) return {false, 0.0, 0.0};
    double step_cost =
        comfort_cost(s, u, reference_speed(s, yielding, stop_line_x, sc, pl), reach, sc, pl);
    const Point2 ped{road.crossing_x_m, py};
    const double gap = clearance(s, spec, ped);
    // Hard envelope: the body plus the distance needed to stop at a comfortable deceleration
    // must stay `safety_margin_m` from every predicted pedestrian position.
    const double stopping_m = s.speed_mps * s.speed_mps / (2.0 * pl.comfort_brake_mps2);
    const double envelope_gap = clearance(s, spec, ped, stopping_m);
    r.min_clearance_m = std::min(r.min_clearance_m, envelope_gap);
    if (envelope_gap < pl.safety_margin_m) r.feasible = false;
    if (yielding && first_step) {
      const double stop_m =
          s.speed_mps * s.speed_mps / (2.0 * spec.max_brake_mps2) + s.speed_mps * dt;
      if (s.x + 0.5 * spec.length_m + stop_m > stop_line_x + 1e-9) r.feasible = false;
    }
    first_step = false;
    if (rule_applies && !pl.stop_at_line && std::abs(py) < road.half_width_m &&
        s.x + 0.5 * spec.length_m > stop_line_x)
      r.feasible = false;
    // The paper's dominance-aware proximity term: C_ped * exp(-s * d_i - ||p_i - p_v||).
    step_cost += ped_weight * std::exp(-gap);
    r.cost += step_cost * dt;
  }
  return r;
}

Control plan(const VehicleState& s, double prev_accel, const CrossingScenario& sc,
             const CrossingCase& c, double ped_y, const PlannerSettings& pl, bool& emergency) {
  const int steps = std::max(1, static_cast<int>(std::lround(pl.horizon_s / sc.time_step_s)));
  const std::vector<double> predicted = predict(ped_y, sc, c, pl, steps);
  const VehicleSpec& spec = sc.vehicle;
  Control best{};
  double best_cost = std::numeric_limits<double>::infinity();
  Control safest{-spec.max_brake_mps2, 0.0};
  double safest_clearance = -1.0;
  // Accelerations: brake_samples levels down to -max_brake, zero, accel_samples levels up.
  std::vector<double> accels;
  for (int i = pl.brake_samples; i >= 1; --i)
    accels.push_back(-spec.max_brake_mps2 * i / pl.brake_samples);
  accels.push_back(0.0);
  for (int i = 1; i <= pl.accel_samples; ++i)
    accels.push_back(spec.max_accel_mps2 * i / pl.accel_samples);
  for (double a : accels) {
    for (int j = 0; j < pl.steer_samples; ++j) {
      const double phi =
          pl.steer_samples == 1
              ? 0.0
              : -spec.max_steer_rad + 2.0 * spec.max_steer_rad * j / (pl.steer_samples - 1);
      const Control u{a, phi};
      const Rollout r = evaluate(s, u, prev_accel, sc, c, predicted, pl);
      if (r.feasible && r.cost < best_cost) {
        best_cost = r.cost;
        best = u;
      }
      if (r.min_clearance_m > safest_clearance) {
        safest_clearance = r.min_clearance_m;
        safest = u;
      }
    }
  }
  emergency = !std::isfinite(best_cost);
  return emergency ? safest : best;
}

void check_range(double v, double lo, double hi, const std::string& field) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw InputError("", 0, field,
                     "expected a number in [" + format_double(lo) + ", " + format_double(hi) +
                         "], got " + format_double(v));
}

}  // namespace

const char* to_string(Decision decision) {
  static constexpr EnumNames<Decision, 3> kNames{
      {{{Decision::stop, "stop"}, {Decision::slow, "slow"}, {Decision::continue_, "continue"}}}};
  return kNames.name(decision).data();  // the names are string literals
}

CrossingScenario default_crossing_scenario() {
  CrossingScenario sc;
  // Dominance from the paper's PDM for two parameter sets (see docs/navigation.md):
  // dominant (15 m, 5, 2 s, 1.0 m, 1.4 m/s) -> 0.81; submissive (15 m, 25, 20 s, 0.5 m, 1.2 m/s) ->
  // 0.02.
  const double t_meet = (sc.road.crossing_x_m - sc.vehicle_start_x_m) / sc.vehicle_speed_mps;
  auto timed = [&](std::string name, double d, double speed) {
    CrossingCase c;
    c.name = std::move(name);
    c.dominance = d;
    c.speed_mps = speed;
    // Reaches the vehicle's lane centre when the vehicle, undisturbed, reaches the crossing.
    c.start_y_m = sc.road.lane_center_y_m - speed * t_meet;
    c.goal_y_m = sc.road.half_width_m + 2.0;
    return c;
  };
  const MotionParameters dominant{15.0, 5.0, 2.0, 1.0, 1.4};
  const MotionParameters submissive{15.0, 25.0, 20.0, 0.5, 1.2};
  const regression::Model paper = regression::paper_model();
  sc.cases.push_back(timed("dominant", std::clamp(paper.predict(dominant), 0.0, 1.0), dominant[4]));
  sc.cases.push_back(
      timed("submissive", std::clamp(paper.predict(submissive), 0.0, 1.0), submissive[4]));
  return sc;
}

void validate(const CrossingScenario& sc, const PlannerSettings& pl) {
  check_range(pl.safety_s, 0.0, 1.0, "s");
  check_range(pl.c_ped, 0.0, 1e6, "c_ped");
  check_range(pl.safety_margin_m, 0.0, 10.0, "safety_margin_m");
  check_range(pl.horizon_s, 0.1, 20.0, "horizon_s");
  check_range(pl.accel_samples, 0, 100, "accel_samples");
  check_range(pl.brake_samples, 0, 100, "brake_samples");
  check_range(pl.comfort_brake_mps2, 0.1, 20.0, "comfort_brake_mps2");
  check_range(pl.stop_line_offset_m, 0.0, 50.0, "stop_line_offset_m");
  check_range(pl.standstill_mps, 0.0, 5.0, "standstill_mps");
  check_range(pl.steer_samples, 1, 101, "steer_samples");
  check_range(sc.time_step_s, 0.005, 1.0, "time_step_s");
  check_range(sc.duration_s, sc.time_step_s, 600.0, "duration_s");
  check_range(sc.vehicle_speed_mps, 0.1, 40.0, "vehicle.speed_mps");
  check_range(sc.vehicle.wheelbase_m, 0.5, 10.0, "vehicle.wheelbase_m");
  check_range(sc.vehicle.length_m, 0.5, 20.0, "vehicle.length_m");
  check_range(sc.vehicle.width_m, 0.5, 5.0, "vehicle.width_m");
  check_range(sc.vehicle.max_accel_mps2, 0.1, 20.0, "vehicle.max_accel_mps2");
  check_range(sc.vehicle.max_brake_mps2, 0.1, 20.0, "vehicle.max_brake_mps2");
  check_range(sc.vehicle.max_steer_rad, 0.0, 1.0, "vehicle.max_steer_rad");
  check_range(sc.road.half_width_m, 1.0, 50.0, "road.half_width_m");
  check_range(sc.road.lane_half_width_m, 0.5 * sc.vehicle.width_m, sc.road.half_width_m,
              "road.lane_half_width_m");
  check_range(sc.road.lane_center_y_m, -sc.road.half_width_m + sc.road.lane_half_width_m,
              sc.road.half_width_m - sc.road.lane_half_width_m, "road.lane_center_y_m");
  check_range(sc.road.kerb_wait_offset_m, 0.0, 10.0, "road.kerb_wait_offset_m");
  check_range(sc.dominance_threshold, 0.0, 1.0, "dominance_threshold");
  if (sc.cases.empty())
    throw InputError("", 0, "pedestrians", "expected at least one pedestrian case");
  for (std::size_t i = 0; i < sc.cases.size(); ++i) {
    const auto& c = sc.cases[i];
    const std::string at = "pedestrians[" + std::to_string(i) + "].";
    check_range(c.dominance, 0.0, 1.0, at + "dominance");
    check_range(c.speed_mps, 0.1, 5.0, at + "speed_mps");
    check_range(c.body_radius_m, 0.05, 1.0, at + "body_radius_m");
    if (std::abs(c.start_y_m) <= sc.road.half_width_m + sc.road.kerb_wait_offset_m)
      throw InputError("", 0, at + "start_y_m",
                       "expected a start off the road, beyond the kerb wait line (|y| > " +
                           format_double(sc.road.half_width_m + sc.road.kerb_wait_offset_m) + ")");
    if (std::abs(c.goal_y_m) <= sc.road.half_width_m || (c.goal_y_m > 0) == (c.start_y_m > 0))
      throw InputError("", 0, at + "goal_y_m", "expected a goal off the road on the other side");
  }
}

namespace {

// What one step of a crossing run adds to the result: clearance, speeds before the crossing,
// standstill, and when the vehicle and the pedestrian are through.
void measure_step(CrossingResult& res, const VehicleState& v, double ped_y, double t,
                  const CrossingScenario& sc, const CrossingCase& c, const PlannerSettings& pl) {
  const double gap = clearance(v, sc.vehicle, {sc.road.crossing_x_m, ped_y});
  res.min_clearance_m = std::min(res.min_clearance_m, gap);
  res.collision = res.collision || gap < c.body_radius_m;
  res.max_lateral_offset_m =
      std::max(res.max_lateral_offset_m, std::abs(v.y - sc.road.lane_center_y_m));
  res.trace.push_back({t, v.x, v.y, v.heading_rad, v.speed_mps, ped_y});
  const double front_gap_m = sc.road.crossing_x_m - (v.x + 0.5 * sc.vehicle.length_m);
  if (front_gap_m > 0.0) {
    res.min_speed_before_crossing_mps = std::min(res.min_speed_before_crossing_mps, v.speed_mps);
    if (v.speed_mps < pl.standstill_mps) {
      res.standstill_time_s += sc.time_step_s;
      if (res.stop_gap_m < 0.0) res.stop_gap_m = front_gap_m;
    }
  }
  if (res.vehicle_clear_time_s < 0 &&
      v.x - 0.5 * sc.vehicle.length_m > sc.road.crossing_x_m + c.body_radius_m)
    res.vehicle_clear_time_s = t;
  const double lane_far_edge = sc.road.lane_center_y_m + direction(c) * sc.road.lane_half_width_m;
  if (res.pedestrian_cleared_lane_time_s < 0 &&
      past(ped_y, lane_far_edge + direction(c) * c.body_radius_m, direction(c)))
    res.pedestrian_cleared_lane_time_s = t;
  if (res.pedestrian_cross_time_s < 0 &&
      past(ped_y, -wait_line_y(sc.road, c) - direction(c) * sc.road.kerb_wait_offset_m,
           direction(c)))
    res.pedestrian_cross_time_s = t;
}

// "stop" = the vehicle yields: the pedestrian is through the vehicle's lane before the vehicle
// has passed the crossing. "continue" = the vehicle passes first.
Decision decide(const CrossingResult& res) {
  const bool ped_first = res.pedestrian_cleared_lane_time_s >= 0 &&
                         (res.vehicle_clear_time_s < 0 ||
                          res.pedestrian_cleared_lane_time_s < res.vehicle_clear_time_s);
  return !ped_first                    ? Decision::continue_
         : res.standstill_time_s > 0.0 ? Decision::stop
                                       : Decision::slow;
}

}  // namespace

CrossingResult run_crossing(const CrossingScenario& sc, const CrossingCase& c,
                            const PlannerSettings& pl) {
  validate(sc, pl);
  CrossingResult res;
  res.name = c.name;
  res.dominance = c.dominance;
  res.safety_s = pl.safety_s;
  VehicleState v{sc.vehicle_start_x_m, sc.road.lane_center_y_m, 0.0, sc.vehicle_speed_mps};
  double ped_y = c.start_y_m;
  double prev_accel = 0.0;
  res.min_clearance_m = clearance(v, sc.vehicle, {sc.road.crossing_x_m, ped_y});
  res.min_speed_before_crossing_mps = v.speed_mps;
  res.trace.push_back({0.0, v.x, v.y, v.heading_rad, v.speed_mps, ped_y});
  const int steps = static_cast<int>(std::lround(sc.duration_s / sc.time_step_s));
  for (int k = 0; k < steps; ++k) {
    const double t = (k + 1) * sc.time_step_s;
    bool emergency = false;
    const Control u = plan(v, prev_accel, sc, c, ped_y, pl, emergency);
    res.emergency_steps += emergency ? 1 : 0;
    // Both move from the same frozen state.
    const double next_ped_y = pedestrian_step(ped_y, sc, c, v, sc.time_step_s);
    v = advance(v, u, sc.vehicle, sc.time_step_s);
    ped_y = next_ped_y;
    prev_accel = u.accel_mps2;
    measure_step(res, v, ped_y, t, sc, c, pl);
    if (res.vehicle_clear_time_s >= 0 && res.pedestrian_cross_time_s >= 0) break;
  }
  res.decision = decide(res);
  return res;
}

std::vector<CrossingResult> sweep_safety(const CrossingScenario& sc, const PlannerSettings& pl,
                                         const std::vector<double>& safety_values) {
  std::vector<CrossingResult> out;
  for (double s : safety_values) {
    PlannerSettings p = pl;
    p.safety_s = s;
    for (const auto& c : sc.cases)
      out.push_back(run_crossing(sc, c, p));
  }
  return out;
}

std::vector<double> default_safety_sweep() {
  return {0.0, 0.25, 0.5, 0.75, 1.0};
}

VehicleReport run_vehicle_report(const std::filesystem::path& scenario_path,
                                 const PlannerSettings& planner,
                                 const std::vector<double>& sweep_values) {
  VehicleReport report;
  report.scenario =
      scenario_path.empty() ? default_crossing_scenario() : load_crossing_scenario(scenario_path);
  report.planner = planner;
  validate(report.scenario, planner);
  for (double s : sweep_values)
    check_range(s, 0.0, 1.0, "sweep");
  for (const auto& c : report.scenario.cases)
    report.chosen.push_back(run_crossing(report.scenario, c, planner));
  report.sweep = sweep_safety(report.scenario, planner, sweep_values);
  return report;
}

std::string crossing_results_csv(const std::vector<CrossingResult>& results) {
  std::string out =
      "case,dominance,s,proximity_weight,decision,min_clearance_m,min_speed_before_crossing_mps,"
      "vehicle_clear_time_s,pedestrian_cleared_lane_time_s,pedestrian_cross_time_s,"
      "max_lateral_offset_m,standstill_time_s,stop_gap_m,emergency_steps,collision\n";
  for (const auto& r : results) {
    out += r.name + "," + format_double(r.dominance) + "," + format_double(r.safety_s) + "," +
           format_double(std::exp(-r.safety_s * r.dominance)) + "," + to_string(r.decision) + "," +
           format_double(r.min_clearance_m) + "," + format_double(r.min_speed_before_crossing_mps) +
           "," + format_double(r.vehicle_clear_time_s) + "," +
           format_double(r.pedestrian_cleared_lane_time_s) + "," +
           format_double(r.pedestrian_cross_time_s) + "," + format_double(r.max_lateral_offset_m) +
           "," + format_double(r.standstill_time_s) + "," + format_double(r.stop_gap_m) + "," +
           std::to_string(r.emergency_steps) + "," + (r.collision ? "1" : "0") + "\n";
  }
  return out;
}

std::string crossing_results_table(const std::vector<CrossingResult>& results) {
  auto pad = [](std::string text, std::size_t width) {
    if (text.size() < width) text.insert(0, width - text.size(), ' ');
    return text;
  };
  auto time = [](double t) { return t < 0 ? std::string("never") : format_fixed(t, 1); };
  std::string out =
      "case          d      s  e^(-s d)  decision  min clear m  min speed m/s  stood s  stop gap m "
      " "
      "vehicle past s  ped through lane s\n";
  for (const auto& r : results) {
    std::string name = r.name.substr(0, 12);
    name.resize(12, ' ');
    out += name + pad(format_fixed(r.dominance, 2), 5) + pad(format_fixed(r.safety_s, 2), 7) +
           pad(format_fixed(std::exp(-r.safety_s * r.dominance), 3), 10) +
           pad(to_string(r.decision), 10) + pad(format_fixed(r.min_clearance_m, 2), 13) +
           pad(format_fixed(r.min_speed_before_crossing_mps, 2), 15) +
           pad(format_fixed(r.standstill_time_s, 1), 9) +
           pad(r.stop_gap_m < 0 ? std::string("-") : format_fixed(r.stop_gap_m, 2), 12) +
           pad(time(r.vehicle_clear_time_s), 16) + pad(time(r.pedestrian_cleared_lane_time_s), 20) +
           (r.collision ? "  COLLISION" : "") + (r.emergency_steps > 0 ? "  emergency" : "") + "\n";
  }
  return out;
}

}  // namespace pdm::navigation
