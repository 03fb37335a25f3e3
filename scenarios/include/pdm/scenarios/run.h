#pragma once
// Running a scenario through the simulator (optionally with the Box2D physical layer) and
// measuring what the study and the tests need: arrival and exit times, path length, clearances,
// body overlaps and wall contacts.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pdm/scenarios/scenario.h"
#include "pdm/sim/trajectory.h"

namespace pdm::scenarios {

enum class StopRule {
  highlighted_arrival,  ///< the highlighted agent's arrival + arrival_grace_s, or the limit
  all_arrived,          ///< every agent with a goal has arrived, or the limit
  duration_limit,       ///< always run to the limit
};

struct RunOptions {
  int threads = 1;               ///< worker threads of the simulator; results do not depend on it
  int record_every_n_steps = 1;  ///< trajectory frames every n steps (frame 0 = start); 0 = none
  StopRule stop = StopRule::highlighted_arrival;
};

/// Measurements of one run. Distances in m, times in s of simulated time.
struct RunSummary {
  std::int64_t steps = 0;
  double simulated_time_s = 0.0;
  /// First time the highlighted agent was within goal_tolerance_m of its goal.
  std::optional<double> highlighted_arrival_time_s;
  /// First crossing of the exit line (interpolated within the step).
  std::optional<double> highlighted_exit_time_s;
  double highlighted_path_length_m = 0.0;
  /// min over steps and other agents of |p_h - p_j| - r_h - r_j with the ORCA radii.
  double highlighted_min_clearance_m = 0.0;
  double highlighted_min_center_distance_m = 0.0;
  /// Agents with a goal that were never within goal_tolerance_m of it (indices, ascending).
  std::vector<std::size_t> not_arrived;
  /// Time at which the last agent with a goal arrived (when all did).
  std::optional<double> all_arrived_time_s;

  // Safety measures over every pair of agents and every step.
  double min_pair_clearance_m = 0.0;        ///< with ORCA radii (personal space)
  double min_pair_center_distance_m = 0.0;  ///< centre to centre
  double max_body_overlap_m = 0.0;          ///< max(0, 2 * body_radius_m - centre distance)
  /// min over agents and steps of (centre distance to any obstacle edge) - body_radius_m;
  /// negative when a body reaches into a wall. +inf without obstacles.
  double min_wall_clearance_m = 0.0;
  /// Steps in which an agent's centre moved across an obstacle edge or ended inside an obstacle.
  std::int64_t wall_crossings = 0;
};

struct RunResult {
  sim::Trajectory trajectory;  ///< empty when record_every_n_steps == 0
  int record_every_n_steps = 1;
  RunSummary summary;
  std::vector<std::optional<double>> arrival_times_s;  ///< per agent; nullopt = never (or no goal)
};

/// Simulates the scenario from its start until the stop rule holds. Throws pdm::InputError if
/// the simulator rejects a setting; bit-identical for any thread count.
RunResult run_scenario(const Scenario& scenario, const RunOptions& options = {});

/// A short human-readable summary, one aligned "label: value" line per measure.
std::string format_summary(const Scenario& scenario, const RunSummary& summary);

}  // namespace pdm::scenarios
