#include "pdm/navigation/crowd.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "testing.h"

namespace pdm::navigation {
namespace {

std::filesystem::path demo(const std::string& name) {
  return pdm::testing::source_dir() / "scenarios/navigation" / (name + ".toml");
}

// A perception stub: every agent is seen with the same dominance.
DominanceEstimator constant(double d) {
  return [d](const ObservedWindow& w, std::uint64_t) {
    return std::vector<double>(w.positions.size(), d);
  };
}

TEST(Crowd, RobotTakesTheComplementOfWhatItPerceives) {
  CrowdSettings s;
  s.seeds = 3;
  for (double perceived : {0.1, 0.5, 0.9}) {
    const auto summary = run_crowd(demo("robot_crossing"), s, constant(perceived));
    for (const auto& run : summary.runs_detail) {
      ASSERT_FALSE(run.samples.empty());
      const auto& last = run.samples.back();
      EXPECT_NEAR(last.d_des_estimated, 1.0 - perceived, 1e-12);
      EXPECT_NEAR(last.d_robot, 1.0 - perceived, 1e-9);
      EXPECT_LT(run.robots[0].gap_estimated, 1e-9);
    }
  }
}

// Before its first estimate a robot has no estimated target: the samples say so (NaN) and the
// CSV leaves the cell empty, instead of showing the true target as if it had been estimated.
TEST(Crowd, NoEstimatedTargetBeforeTheFirstEstimate) {
  CrowdSettings s;
  s.seeds = 1;
  const auto summary = run_crowd(demo("robot_crossing"), s, constant(0.3));
  const auto& samples = summary.runs_detail.front().samples;
  std::size_t before = 0, after = 0;
  for (const auto& c : samples) {
    EXPECT_TRUE(std::isfinite(c.d_des_true)) << c.time_s;
    if (c.time_s < s.update_every_s - 1e-9) {
      EXPECT_TRUE(std::isnan(c.d_des_estimated)) << c.time_s;
      ++before;
    } else {
      EXPECT_NEAR(c.d_des_estimated, 0.7, 1e-12) << c.time_s;
      ++after;
    }
  }
  EXPECT_GT(before, 0u);
  EXPECT_GT(after, 0u);
  std::istringstream csv(crowd_complementarity_csv(summary));
  std::string header, first_row;
  std::getline(csv, header);
  std::getline(csv, first_row);
  EXPECT_EQ(header, "seed,time_s,robot,d_robot,d_des_estimated,d_des_true,d_robot_perceived");
  const auto cells = pdm::split(first_row, ',');
  ASSERT_EQ(cells.size(), 7u) << first_row;
  EXPECT_EQ(cells[4], "") << first_row;
  EXPECT_NE(cells[5], "") << first_row;
}

TEST(Crowd, DominantRobotIsFasterThanSubmissiveOne) {
  CrowdSettings s;
  s.seeds = 10;
  // Perceiving submissive pedestrians makes the robot dominant (short horizon, top speed) ...
  const auto bold = run_crowd(demo("robot_crossing"), s, constant(0.0));
  // ... perceiving dominant ones makes it submissive (long horizon, slow).
  const auto meek = run_crowd(demo("robot_crossing"), s, constant(1.0));
  EXPECT_EQ(bold.success_rate, 1.0);
  EXPECT_EQ(meek.success_rate, 1.0);
  EXPECT_LT(bold.time_to_goal_median_s, meek.time_to_goal_median_s);
}

TEST(Crowd, DeterministicForSeedAndThreadCount) {
  CrowdSettings s;
  s.seeds = 4;
  s.noise_m = 0.1;
  // An estimator that depends on the noisy window, so noise draws matter.
  const DominanceEstimator from_window = [](const ObservedWindow& w, std::uint64_t seed) {
    std::vector<double> d(w.positions.size());
    for (std::size_t i = 0; i < d.size(); ++i)
      d[i] = std::fmod(std::abs(w.positions[i].back()[0] * 7.3) + double(seed % 97) / 97.0, 1.0);
    return d;
  };
  const auto a = run_crowd(demo("robot_crossing"), s, from_window);
  s.threads = 2;
  const auto b = run_crowd(demo("robot_crossing"), s, from_window);
  EXPECT_EQ(crowd_runs_csv(a), crowd_runs_csv(b));
  EXPECT_EQ(crowd_complementarity_csv(a), crowd_complementarity_csv(b));
  s.first_seed = 99;
  const auto c = run_crowd(demo("robot_crossing"), s, from_window);
  EXPECT_NE(crowd_complementarity_csv(a), crowd_complementarity_csv(c));
}

TEST(Crowd, TwoRobots) {
  CrowdSettings s;
  s.seeds = 2;
  s.robots = 2;
  const auto summary = run_crowd(demo("robot_crossing"), s, constant(0.3));
  ASSERT_EQ(summary.runs_detail.front().robots.size(), 2U);
  EXPECT_EQ(summary.collision_rate, 0.0);
  EXPECT_FALSE(summary.runs_detail.front().frames.empty());  // the figure's input
}

TEST(Crowd, BadInputsGiveClearMessages) {
  CrowdSettings s;
  s.seeds = 1;
  s.robots = 3;
  try {
    run_crowd(demo("robot_crossing"), s, constant(0.5));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("asked for 3 robots but the scenario has 2"),
              std::string::npos)
        << e.what();
  }
  s.robots = 1;
  s.update_every_s = 0.0;
  EXPECT_THROW(run_crowd(demo("robot_crossing"), s, constant(0.5)), InputError);
  s.update_every_s = 2.0;
  s.guide_lookahead_m = -1.0;
  EXPECT_THROW(run_crowd(demo("robot_crossing"), s, constant(0.5)), InputError);
  s.guide_lookahead_m = 2.0;
  EXPECT_THROW(run_crowd(pdm::testing::temp_dir() / "missing.toml", s, constant(0.5)), InputError);
  const auto bad = pdm::testing::temp_dir() / "bad.toml";
  std::ofstream(bad) << "format = \"pdmkit-scenario\"\nformat_version = 1\nname = 3\n";
  EXPECT_THROW(run_crowd(bad, s, constant(0.5)), InputError);
}

}  // namespace
}  // namespace pdm::navigation
