#pragma once
// Robots in a crowd (paper, "Socially-Aware Robot Navigation"): robots are ORCA agents among a
// scenario's pedestrians. Every `update_every_s` the robots re-estimate the pedestrians'
// dominance from their noisy observed tracks with the identification runtime, form
// d_des = mean (1 - d_i) and take the complementary parameters P_des (complementary.h).
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "pdm/navigation/complementary.h"

namespace pdm::navigation {

/// What only the simulation knows: every agent's exact position at each simulator step since
/// the start of the run (step 0 = time 0), and its radius, goal, preferred and maximum speed at
/// the time of the estimate. `run_crowd` hands it to the estimator beside the observed window;
/// estimators of observed data ignore it, `oracle_estimator` reads it.
struct SimulationTruth {
  double step_s = 0.1;
  std::vector<std::vector<std::array<double, 2>>> positions;  ///< [agent][simulator step]
  std::vector<double> radius_m, pref_speed_mps, max_speed_mps;
  std::vector<std::array<double, 2>> goals;  ///< the agent's own goal (a robot's: its plan's end)
};

/// Observed tracks of the pedestrians up to now: per pedestrian index, positions at `times_s`.
struct ObservedWindow {
  std::vector<double> times_s;
  std::vector<std::vector<std::array<double, 2>>> positions;  ///< [pedestrian][observation]
  double noise_m = 0.0;                    ///< sigma of the tracking noise on `positions`
  const SimulationTruth* truth = nullptr;  ///< set by run_crowd (simulated runs only)
};
/// Estimates every pedestrian's dominance in [0, 1] from the window (one value per pedestrian).
using DominanceEstimator =
    std::function<std::vector<double>(const ObservedWindow&, std::uint64_t seed)>;

struct CrowdSettings {
  int robots = 1;   ///< robots: the highlighted agent, then the group "robots"
  int seeds = 100;  ///< runs, seeds first_seed .. first_seed + seeds - 1
  std::uint64_t first_seed = 1;
  double update_every_s = 2.0;   ///< how often the robots re-estimate and re-plan
  double observe_every_s = 0.2;  ///< tracking interval of the observed tracks
  double window_s = 12.0;        ///< observation window given to the estimator
  double noise_m = 0.05;         ///< sigma of the Gaussian tracking noise
  /// d_des smoothing over updates: d <- d + a (d_new - d). a = 1 uses the newest estimate only;
  /// 0 means a = 1/k at the k-th update (the running mean, right when the crowd is fixed).
  double smoothing = 0.5;
  /// Complementarity gaps are averaged from this time on ("once the estimates settle"): by
  /// default after the second update, when the estimator has seen at least 4 s of tracks.
  double settle_s = 4.0;
  double body_radius_m = 0.0;        ///< 0: the scenario's body radius
  double robot_max_speed_mps = 1.5;  ///< the robots' hard speed limit
  /// Robots follow their global plan, the straight start-goal segment, by pure pursuit with this
  /// look-ahead (m), instead of heading for the goal from wherever the crowd pushed them; a robot
  /// shoved out of a corridor's mouth returns to the corridor. 0 = head straight for the goal.
  double guide_lookahead_m = 2.0;
  RobotProfile robot = default_robot_profile();
  regression::Model model = regression::paper_model();  ///< the pedestrians' and robots' PDM
  DesiredDominanceWeighting weighting;
  int threads = 1;  ///< runs in parallel; results do not depend on it
  /// Pedestrian parameters are drawn per seed, uniformly in this box (physical units).
  MotionParameters pedestrian_min{5.0, 3.0, 1.0, 0.3, 1.2};
  MotionParameters pedestrian_max{20.0, 30.0, 24.0, 0.9, 1.8};

  /// The robot the paper leaves open: nominal (15 m, 10, 12 s, 0.5 m, 1.3 m/s), speed at most
  /// 1.5 m/s, radius at least 0.4 m (its footprint); speed and radius changes cost most.
  static RobotProfile default_robot_profile();
};

/// Hall's proxemic zones used for intrusions (centre-to-centre distances).
inline constexpr double kIntimateZoneM = 0.45;
inline constexpr double kPersonalZoneM = 1.2;

struct RobotRunMetrics {
  bool reached_goal = false;
  bool collision = false;          ///< body overlap: centre distance < 2 * body radius
  double time_to_goal_s = 0.0;     ///< when reached
  double path_length_ratio = 0.0;  ///< path length / displacement from start to the end point
  double min_distance_m = 0.0;     ///< centre to centre, to any pedestrian
  double intimate_time_s = 0.0;    ///< time with a pedestrian closer than 0.45 m
  double personal_time_s = 0.0;    ///< time with a pedestrian closer than 1.2 m
  double gap_estimated = 0.0;      ///< mean |d_robot - d_des(estimated)| after settling
  double gap_true = 0.0;           ///< mean |d_robot - d_des(true dominance)| after settling
  double bias_true = 0.0;          ///< mean d_des(estimated) - d_des(true) after settling (signed)
  double gap_before_update = 0.0;  ///< mean |d_robot - new d_des| just before each re-plan
  /// Mean |d_perceived - d_robot| at updates after settling: d_perceived is the identification
  /// runtime's estimate of the robot itself from its own noisy track (what an observer would see).
  double gap_perceived = 0.0;
  double remaining_distance_m = 0.0;  ///< distance to the goal at the end (0 when reached)
  double max_path_deviation_m = 0.0;  ///< largest distance from the straight start-goal segment
  int updates = 0;                    ///< re-plans
  int unreachable_updates = 0;        ///< updates where d_des was out of the robot's reach
};

/// One complementarity sample (per update).
struct ComplementaritySample {
  double time_s = 0.0;
  int robot = 0;                   ///< index among the run's robots
  double d_robot = 0.0;            ///< the robot's dominance at time_s
  double d_des_estimated = 0.0;    ///< target it tracks, from estimates (NaN before an update)
  double d_des_true = 0.0;         ///< target from the pedestrians' true dominance
  double d_robot_perceived = 0.0;  ///< the estimator's view of the robot (NaN before an update)
};

struct CrowdRun {
  std::uint64_t seed = 0;
  std::vector<RobotRunMetrics> robots;
  std::vector<ComplementaritySample> samples;
  // For the figure: per frame (every observe interval) positions of every agent.
  std::vector<double> frame_times_s;
  std::vector<std::vector<std::array<double, 2>>> frames;  ///< [frame][agent]
  std::vector<double> agent_dominance;  ///< pedestrians: true; robots: their last d
  std::vector<bool> is_robot;
  /// Per-pedestrian estimation error over updates after settling (d_est - d_true).
  double pedestrian_error_sum = 0.0;
  double pedestrian_abs_error_sum = 0.0;
  int pedestrian_error_count = 0;
};

struct CrowdSummary {
  std::string scenario;
  int runs = 0;
  int robots_per_run = 0;
  // Over all robot-runs (RobotRunMetrics): shares, medians, extremes and means of its fields.
  double success_rate = 0.0;              ///< share that reached the goal
  double collision_rate = 0.0;            ///< share with a body overlap
  double time_to_goal_median_s = 0.0;     ///< over successful robot-runs
  double path_length_ratio_median = 0.0;  ///< over successful robot-runs
  double min_distance_min_m = 0.0;        ///< smallest of min_distance_m
  double min_distance_median_m = 0.0;     ///< median of min_distance_m
  double intimate_time_mean_s = 0.0;      ///< mean of intimate_time_s
  double personal_time_mean_s = 0.0;      ///< mean of personal_time_s
  double gap_estimated_mean = 0.0;        ///< mean of gap_estimated
  double gap_true_mean = 0.0;             ///< mean of gap_true
  double gap_before_update_mean = 0.0;    ///< mean of gap_before_update
  double gap_true_max = 0.0;              ///< largest gap_true (the worst robot-run)
  double bias_true_mean = 0.0;            ///< mean of bias_true (signed)
  double gap_perceived_mean = 0.0;        ///< mean of gap_perceived
  /// Per-pedestrian estimates after settling: mean d_est - d_true and mean |d_est - d_true|.
  double pedestrian_error_mean = 0.0;
  double pedestrian_abs_error_mean = 0.0;
  int updates = 0;
  int unreachable_updates = 0;
  std::vector<CrowdRun> runs_detail;  ///< every run (frames kept for the first only)
  /// The scene, for figures: obstacle polygons (m) and the body radius used for collisions.
  std::vector<std::vector<std::array<double, 2>>> obstacles;
  double body_radius_m = 0.0;
};

/// The estimator the robots use by default: the identification runtime (identify/) on the
/// noisy window, with the paper's model and its default settings except the measurement noise
/// (sigma, m); deterministic for a seed.
DominanceEstimator identify_estimator(double measurement_noise_m = 0.05);

/// The yardstick "as good as these data allow" (docs/identify.md, Validation): per agent,
/// identify::oracle_dominance over the window, i.e. the brute-force posterior-mean dominance
/// given the exact states of everyone, the true radii, the agent's goal and preferred speed, from
/// the window's noisy observations of the agent. Needs the window's `truth` (an InputError
/// without it). Like the identification runtime, its ORCA roll-outs do not see walls.
DominanceEstimator oracle_estimator(const regression::Model& model = regression::paper_model());

/// Every pedestrian gets the mean dominance of the identification runtime's prior (the study
/// box): the robots' complementarity without perception.
DominanceEstimator prior_estimator(const regression::Model& model = regression::paper_model());

/// The estimators by name, as `pdm navigate --estimator` takes them: "identify"
/// (identify_estimator(measurement_noise_m)), "prior", "oracle"; anything else is an InputError.
DominanceEstimator named_estimator(const std::string& name, double measurement_noise_m);

/// Runs `settings.seeds` seeded runs of the scenario. Throws pdm::InputError on a bad scenario
/// or settings (file, field and what was expected).
CrowdSummary run_crowd(const std::filesystem::path& scenario_path, const CrowdSettings& settings,
                       const DominanceEstimator& estimator);

/// Per robot-run CSV (one row per seed and robot) and complementarity-over-time CSV.
std::string crowd_runs_csv(const CrowdSummary& summary);
std::string crowd_complementarity_csv(const CrowdSummary& summary);

}  // namespace pdm::navigation
