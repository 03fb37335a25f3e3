#pragma once
// Dominance-aware vehicle among crossing pedestrians (paper, "Vehicle-Pedestrian Interaction"):
// a sampling planner in the spirit of AutonoVi. A kinematic bicycle is rolled out under sampled
// (acceleration, steering) controls held over a short horizon; each rollout costs
//   path + comfort + manoeuvre + sum_i C_ped * exp(-s * d_i - clearance_i)
// and rollouts that come closer than a hard safety margin to a predicted pedestrian are rejected.
// Pedestrians behave by dominance (dominant keep walking, submissive wait at the kerb while a
// vehicle approaches) and, when s > 0, the planner predicts them that way; s = 0 makes the
// planner dominance-blind (every pedestrian is predicted to keep walking, one C_ped for all).
#include <filesystem>
#include <string>
#include <vector>

namespace pdm::navigation {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

/// Straight road along +x; the vehicle keeps to one lane. Units in metres.
struct Road {
  double half_width_m = 3.5;        ///< road from y = -half_width to +half_width
  double lane_center_y_m = -1.75;   ///< the vehicle's lane centre
  double lane_half_width_m = 1.75;  ///< half the vehicle's lane width
  double crossing_x_m = 0.0;        ///< where pedestrians cross
  double kerb_wait_offset_m = 0.5;  ///< waiting pedestrians stand this far behind the kerb
};

struct VehicleSpec {
  double wheelbase_m = 2.7;
  double length_m = 4.5;
  double width_m = 1.8;
  double max_accel_mps2 = 2.5;
  double max_brake_mps2 = 6.0;  ///< largest deceleration, > 0
  double max_steer_rad = 0.05;  ///< largest sampled steering angle
};

/// One crossing case: a pedestrian walking across the road at `crossing_x_m`.
struct CrossingCase {
  std::string name;
  double dominance = 0.5;   ///< PDM dominance in [0, 1]
  double speed_mps = 1.4;   ///< walking speed
  double start_y_m = -6.0;  ///< start on the kerb side (below -half_width)
  double goal_y_m = 6.0;    ///< other side of the road
  double body_radius_m = 0.25;
};

struct CrossingScenario {
  std::string name = "crossing";
  Road road;
  VehicleSpec vehicle;
  double vehicle_start_x_m = -40.0;
  double vehicle_speed_mps = 10.0;  ///< initial and desired speed
  double time_step_s = 0.1;
  double duration_s = 20.0;
  double dominance_threshold = 0.5;  ///< d >= threshold: keeps walking; below: waits
  std::vector<CrossingCase> cases;
};

struct PlannerSettings {
  double safety_s = 0.5;  ///< s in [0, 1]; 0 ignores dominance entirely
  double c_ped = 5.0;     ///< C_ped
  double safety_margin_m =
      1.0;  ///< hard lower bound on predicted clearance (pedestrian centre to body)
  double comfort_brake_mps2 =
      3.0;  ///< the hard envelope extends the body by v^2 / (2 * this) ahead
  bool crossing_rule =
      true;  ///< do not pass the stop line while a pedestrian is predicted on the road
  double stop_line_offset_m = 2.0;  ///< stop line this far before the crossing
  /// While yielding (crossing rule active, a pedestrian predicted on the road) the speed term
  /// tracks the comfortable stopping profile to the stop line, sqrt(2 * comfort_brake * gap), so
  /// standing at the line costs nothing and crawling towards the pedestrian's path costs more.
  bool stop_at_line = true;
  double standstill_mps = 0.1;  ///< speeds below this count as standing still
  double horizon_s = 3.0;
  int brake_samples = 8;  ///< decelerations evenly spaced down to -max_brake (0 is always sampled)
  int accel_samples = 4;  ///< accelerations evenly spaced up to +max_accel
  int steer_samples = 7;  ///< evenly from -max_steer to +max_steer
  // Weights of the rollout cost's terms, each the square of the quantity named (summed over the
  // rollout's steps unless said otherwise).
  double w_speed = 4.0;    ///< (speed - reference speed) / desired speed
  double w_lateral = 2.0;  ///< offset from the lane centre / lane half-width
  double w_heading = 5.0;  ///< heading against the road direction (rad)
  double w_accel = 0.3;    ///< acceleration / its limit (max accel, or max brake when braking)
  double w_yaw = 0.5;      ///< yaw rate / (0.5 rad/s)
  double w_jerk = 0.3;     ///< (acceleration - previous control's) / max brake, once per rollout
  double w_lane = 20.0;    ///< manoeuvre: body outside the own lane (the weight itself per step)
};

/// stop: the vehicle comes to a standstill before the crossing and the pedestrian is through the
/// vehicle's lane before the vehicle has passed; slow: the pedestrian goes first but the vehicle
/// never stood still (a rolling yield); continue_: the vehicle passes first.
enum class Decision { stop, slow, continue_ };

/// One simulation step of a crossing run (for figures).
struct CrossingSample {
  double time_s = 0.0;
  double vehicle_x_m = 0.0;  ///< centre of the body
  double vehicle_y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  double pedestrian_y_m = 0.0;  ///< the pedestrian walks along x = crossing_x_m
};

struct CrossingResult {
  std::string name;
  double dominance = 0.0;
  double safety_s = 0.0;
  Decision decision = Decision::continue_;
  double min_clearance_m = 0.0;  ///< pedestrian centre to vehicle body, over the run
  double min_speed_before_crossing_mps = 0.0;
  double standstill_time_s = 0.0;  ///< time below standstill_mps with the front before the crossing
  double stop_gap_m =
      -1.0;  ///< front of the vehicle to the crossing when it first stood; -1: never
  double vehicle_clear_time_s = -1.0;     ///< rear of the vehicle past the crossing; -1 if never
  double pedestrian_cross_time_s = -1.0;  ///< pedestrian reached the far kerb; -1 if never
  double pedestrian_cleared_lane_time_s =
      -1.0;                           ///< pedestrian through the vehicle's lane; -1 if never
  double max_lateral_offset_m = 0.0;  ///< largest |y - lane centre|
  int emergency_steps = 0;            ///< steps on which every rollout broke the margin
  bool collision = false;             ///< clearance below the pedestrian's body radius
  std::vector<CrossingSample> trace;  ///< every step, starting with the initial state
};

/// The two crossing cases of the paper's figure (dominant and submissive pedestrian), each timed
/// to reach the vehicle's lane when the vehicle, at its speed, reaches the crossing.
CrossingScenario default_crossing_scenario();

/// Reads a crossing scenario (TOML, docs/navigation.md). Throws pdm::InputError with
/// "file:line: field: message" on bad input.
CrossingScenario load_crossing_scenario(const std::filesystem::path& path);
/// Throws pdm::InputError naming the field when a value is out of range.
void validate(const CrossingScenario& scenario, const PlannerSettings& planner);

/// Simulates one case with the planner in the loop (deterministic: no random draws).
CrossingResult run_crossing(const CrossingScenario& scenario, const CrossingCase& pedestrian,
                            const PlannerSettings& planner);

/// Every case for every s in `safety_values`.
std::vector<CrossingResult> sweep_safety(const CrossingScenario& scenario,
                                         const PlannerSettings& planner,
                                         const std::vector<double>& safety_values);

const char* to_string(Decision decision);

/// `pdm vehicle`: every case at the chosen s, plus the sweep over `sweep_values`.
struct VehicleReport {
  CrossingScenario scenario;
  PlannerSettings planner;
  std::vector<CrossingResult> chosen;  ///< at planner.safety_s
  std::vector<CrossingResult> sweep;   ///< s-major, then case order
};
/// The s values of the sweep `pdm vehicle` and the reproduce pipeline run: 0, 0.25, ..., 1.
std::vector<double> default_safety_sweep();
/// Loads `scenario_path` (or uses default_crossing_scenario() when empty) and runs everything.
VehicleReport run_vehicle_report(const std::filesystem::path& scenario_path,
                                 const PlannerSettings& planner,
                                 const std::vector<double>& sweep_values);
/// Results as CSV (header row; shortest round-trip numbers).
std::string crossing_results_csv(const std::vector<CrossingResult>& results);
/// A fixed-width table for people.
std::string crossing_results_table(const std::vector<CrossingResult>& results);

}  // namespace pdm::navigation
