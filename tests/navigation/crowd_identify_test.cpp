// Acceptance runs of the robot in the crowd with the real perception: the identification runtime
// on noisy tracks. 100 seeded runs per demonstration scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "pdm/navigation/crowd.h"
#include "testing.h"

namespace pdm::navigation {
namespace {

// min_success: the robot_corridor's robot is pushed back out of the corridor by the oncoming
// pedestrians in some runs and times out (docs/navigation.md). That depends on the d_des it is
// given: with the pedestrians' TRUE dominance as its estimate, 91 of 100 runs arrive (measured);
// with the estimator's former bias (d_des 0.06 too high, a more dominant robot) 100 did.
void acceptance(const std::string& name, double min_success) {
  CrowdSettings s;
  s.seeds = 100;
  s.threads = 2;
  const auto summary =
      run_crowd(pdm::testing::source_dir() / "scenarios/navigation" / (name + ".toml"), s,
                identify_estimator());
  // No body overlap with any pedestrian in any run.
  EXPECT_EQ(summary.collision_rate, 0.0) << name;
  EXPECT_GT(summary.min_distance_min_m, 2.0 * 0.25) << name;
  // The robot's dominance follows the d_des it is given exactly (the QP) when reachable ...
  EXPECT_LT(summary.gap_estimated_mean,
            1e-9 + 0.05 * summary.unreachable_updates / std::max(1, summary.updates))
      << name;
  EXPECT_GT(summary.updates, 100 * 2) << name;
  // ... and d_des from the estimates is close to the one from the true dominance (a loose bound:
  // this measures the estimator's error, reported in docs/navigation.md).
  EXPECT_LT(summary.gap_true_mean, 0.2) << name;
  EXPECT_GE(summary.success_rate, min_success) << name;
  std::printf("%s: success %.3f collision %.3f min distance %.3f m gap(est) %.4f gap(true) %.4f\n",
              name.c_str(), summary.success_rate, summary.collision_rate,
              summary.min_distance_min_m, summary.gap_estimated_mean, summary.gap_true_mean);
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

}  // namespace
}  // namespace pdm::navigation
