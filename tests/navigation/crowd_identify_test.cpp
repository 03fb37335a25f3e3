// Acceptance runs of the robot in the crowd with the real perception: the identification runtime
// on noisy tracks. 100 seeded runs per demonstration scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pdm/common/error.h"
#include "pdm/navigation/crowd.h"
#include "pdm/regression/model.h"
#include "testing.h"

namespace pdm::navigation {
namespace {

// min_success: the robot_corridor's robot is pushed back out of the corridor by the oncoming
// pedestrians in some runs and times out (docs/navigation.md). That depends on the d_des it is
// given: with the pedestrians' TRUE dominance as its estimate, 91 of 100 runs arrive (measured).
// The gap to the true d_des is bounded by two references: the same robots given the prior-mean
// dominance for everyone (no perception: perception must close that gap, not widen it), and the
// same robots given the oracle's dominance (identify::oracle_dominance from the exact states,
// radii, goals and speeds: as good as the noisy tracks allow). Issue 14's navigation goal is a
// gap <= 0.05 or, where that is not reached, within 0.01 of the oracle's.
void acceptance(const std::string& name, double min_success) {
  CrowdSettings s;
  s.seeds = 100;
  s.threads = 2;
  const auto path = pdm::testing::source_dir() / "scenarios/navigation" / (name + ".toml");
  const auto summary = run_crowd(path, s, identify_estimator());
  // No body overlap with any pedestrian in any run.
  EXPECT_EQ(summary.collision_rate, 0.0) << name;
  EXPECT_GT(summary.min_distance_min_m, 2.0 * 0.25) << name;
  // The robot's dominance follows the d_des it is given exactly (the QP) when reachable ...
  EXPECT_LT(summary.gap_estimated_mean,
            1e-9 + 0.05 * summary.unreachable_updates / std::max(1, summary.updates))
      << name;
  EXPECT_GT(summary.updates, 100 * 2) << name;
  EXPECT_GE(summary.success_rate, min_success) << name;
  // ... and d_des from the estimates against the one from the true dominance, beside the robots
  // given the prior-mean dominance for everyone and the oracle's.
  const auto prior_only = run_crowd(path, s, prior_estimator());
  const auto oracle = run_crowd(path, s, oracle_estimator());
  EXPECT_LT(summary.gap_true_mean, prior_only.gap_true_mean) << name;
  EXPECT_TRUE(summary.gap_true_mean <= 0.05 || summary.gap_true_mean <= oracle.gap_true_mean + 0.01)
      << name << ": gap " << summary.gap_true_mean << ", oracle's " << oracle.gap_true_mean;
  std::printf(
      "%s: success %.3f collision %.3f min distance %.3f m gap(est) %.4f gap(true) %.4f "
      "(goal 0.05: %s; oracle estimator %.4f, within 0.01: %s); prior-only %.4f\n",
      name.c_str(), summary.success_rate, summary.collision_rate, summary.min_distance_min_m,
      summary.gap_estimated_mean, summary.gap_true_mean,
      summary.gap_true_mean <= 0.05 ? "met" : "NOT met", oracle.gap_true_mean,
      summary.gap_true_mean <= oracle.gap_true_mean + 0.01 ? "met" : "NOT met",
      prior_only.gap_true_mean);
}

TEST(CrowdAcceptance, RobotCrossingHundredSeeds) {
  acceptance("robot_crossing", 0.95);
}
TEST(CrowdAcceptance, RobotCorridorHundredSeeds) {
  acceptance("robot_corridor", 0.9);
}

TEST(CrowdAcceptance, DeterministicWithTheEstimator) {
  CrowdSettings s;
  s.seeds = 3;
  const auto path = pdm::testing::source_dir() / "scenarios/navigation/robot_crossing.toml";
  const auto a = run_crowd(path, s, identify_estimator(0.05));
  s.threads = 2;
  const auto b = run_crowd(path, s, identify_estimator(0.05));
  EXPECT_EQ(crowd_complementarity_csv(a), crowd_complementarity_csv(b));
  EXPECT_EQ(crowd_runs_csv(a), crowd_runs_csv(b));
}

TEST(CrowdEstimators, OracleNeedsTheSimulationTruthAndNamesAreChecked) {
  ObservedWindow window;
  window.times_s = {0.2, 0.4};
  window.positions = {{{0.0, 0.0}, {0.2, 0.0}}};
  EXPECT_THROW(oracle_estimator()(window, 1), InputError);
  EXPECT_THROW(named_estimator("kalman", 0.05), InputError);
  // The prior-only estimator gives every pedestrian one value, the prior mean, inside (0, 1).
  const auto d = named_estimator("prior", 0.05)(window, 1);
  ASSERT_EQ(d.size(), 1U);
  EXPECT_GT(d[0], 0.0);
  EXPECT_LT(d[0], 1.0);
  // A walker alone in an exact simulated world: its track says nothing about the interaction
  // parameters, so the oracle gives what it gives before any interval is seen (its prior mean
  // at the walker's speed).
  SimulationTruth truth;
  truth.step_s = 0.1;
  truth.positions = {{}};
  for (int s = 0; s <= 4; ++s)
    truth.positions[0].push_back({0.1 * s, 0.0});
  truth.radius_m = {0.5}, truth.pref_speed_mps = {1.0}, truth.max_speed_mps = {2.0};
  truth.goals = {{10.0, 0.0}};
  window.truth = &truth;
  window.noise_m = 0.05;
  const double seen_walking = oracle_estimator()(window, 1)[0];
  window.times_s.resize(1), window.positions[0].resize(1);
  EXPECT_DOUBLE_EQ(seen_walking, oracle_estimator()(window, 1)[0]);
}

}  // namespace
}  // namespace pdm::navigation
