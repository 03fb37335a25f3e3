#include "pdm/navigation/complementary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "pdm/common/error.h"

namespace pdm::navigation {
namespace {

constexpr std::size_t kHorizon = 2;

double dot5(const MotionParameters& a, const MotionParameters& b) {
  double s = 0;
  for (std::size_t k = 0; k < 5; ++k)
    s += a[k] * b[k];
  return s;
}

struct Brute {
  double cost = std::numeric_limits<double>::infinity();
  MotionParameters x{};
};

// Grid over neighbour distance, radius, speed (and every integer Max Neighbors); planning horizon
// is solved from the equality, so every grid point satisfies D·x = d_des exactly.
Brute brute_force(const regression::Model& model, const RobotProfile& robot, double target,
                  int steps) {
  Brute best;
  const MotionParameters x0 = normalize_motion_parameters(robot.nominal);
  MotionParameters lo{}, hi{};
  for (std::size_t k = 0; k < 5; ++k) {
    const auto& info = kMotionParameters[k];
    lo[k] = (std::max(robot.lower[k], info.min) - info.default_value) / info.half_range();
    hi[k] = (std::min(robot.upper[k], info.max) - info.default_value) / info.half_range();
  }
  const auto& mn = kMotionParameters[1];
  const auto at = [&](std::size_t k, int i) { return lo[k] + (hi[k] - lo[k]) * i / steps; };
  for (double n = std::ceil(std::max(robot.lower[1], mn.min));
       n <= std::min(robot.upper[1], mn.max); n += 1) {
    MotionParameters x{};
    x[1] = (n - mn.default_value) / mn.half_range();
    for (int a = 0; a <= steps; ++a)
      for (int b = 0; b <= steps; ++b)
        for (int c = 0; c <= steps; ++c) {
          x[0] = at(0, a);
          x[3] = at(3, b);
          x[4] = at(4, c);
          x[kHorizon] = 0;
          const double rest = dot5(model.coefficients.d, x);
          x[kHorizon] = (target - rest) / model.coefficients.d[kHorizon];
          if (x[kHorizon] < lo[kHorizon] || x[kHorizon] > hi[kHorizon]) continue;
          double cost = 0;
          for (std::size_t k = 0; k < 5; ++k)
            cost += robot.weights[k] * (x[k] - x0[k]) * (x[k] - x0[k]);
          if (cost < best.cost) best = {cost, x};
        }
  }
  return best;
}

void expect_inside(const ComplementarySolution& s, const RobotProfile& robot) {
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_GE(s.parameters[k], std::max(robot.lower[k], kMotionParameters[k].min)) << k;
    EXPECT_LE(s.parameters[k], std::min(robot.upper[k], kMotionParameters[k].max)) << k;
  }
  EXPECT_EQ(s.parameters[1], std::round(s.parameters[1]));
}

TEST(Complementary, DesiredDominanceIsMeanOfComplements) {
  const std::vector<ObservedPedestrian> peds{{0.9, 1, 0}, {0.7, 5, 1}, {0.2, 9, 3}};
  EXPECT_NEAR(*desired_dominance(peds), ((1 - 0.9) + (1 - 0.7) + (1 - 0.2)) / 3.0, 1e-15);
  EXPECT_FALSE(desired_dominance({}).has_value());
  // Out-of-range PDM values are clamped to [0, 1] first.
  const std::vector<ObservedPedestrian> wild{{1.3, 1, 0}, {-0.2, 1, 0}};
  EXPECT_NEAR(*desired_dominance(wild), 0.5, 1e-15);
}

TEST(Complementary, WeightingFavoursNearAndVisiblePedestrians) {
  const std::vector<ObservedPedestrian> peds{{1.0, 1.0, 0.0}, {0.0, 10.0, 0.0}};
  DesiredDominanceWeighting near;
  near.distance_scale_m = 2.0;
  // The near dominant pedestrian dominates: d_des is pulled towards 1 - 1 = 0.
  EXPECT_LT(*desired_dominance(peds, near), 0.05);
  const std::vector<ObservedPedestrian> behind{{1.0, 1.0, 3.0}, {0.0, 1.0, 0.1}};
  DesiredDominanceWeighting fov;
  fov.field_of_view_rad = 2.0;
  fov.outside_weight = 0.25;
  EXPECT_NEAR(*desired_dominance(behind, fov), (0.25 * 0.0 + 1.0 * 1.0) / 1.25, 1e-15);
}

TEST(Complementary, MeetsEqualityAndMatchesBruteForce) {
  const regression::Model model = regression::paper_model();
  struct Case {
    RobotProfile robot;
    double target;
  };
  std::vector<Case> cases;
  cases.push_back({RobotProfile{}, 0.5});
  RobotProfile slow;  // cannot go faster than 1.5 m/s, speed changes are costly
  slow.upper[4] = 1.5;
  slow.weights = {0.2, 0.5, 1.0, 2.0, 4.0};
  cases.push_back({slow, 0.8});
  cases.push_back({slow, 0.1});
  RobotProfile odd;
  odd.nominal = {8.0, 4.0, 10.0, 0.5, 1.3};
  odd.weights = {3.0, 0.1, 0.7, 1.0, 0.05};
  odd.lower[3] = 0.4;
  odd.upper[3] = 1.0;
  cases.push_back({odd, 0.35});
  cases.push_back({odd, 0.95});
  for (const auto& c : cases) {
    const auto s = solve_complementary(model, c.robot, c.target);
    ASSERT_TRUE(s.reachable) << c.target;
    EXPECT_NEAR(s.achieved_dominance, c.target, 1e-9);
    EXPECT_NEAR(dot5(model.coefficients.d, normalize_motion_parameters(s.parameters)), c.target,
                1e-9);
    expect_inside(s, c.robot);
    const Brute b = brute_force(model, c.robot, c.target, 60);
    ASSERT_TRUE(std::isfinite(b.cost));
    // The exact optimum is never worse than any feasible grid point, and the grid gets close.
    EXPECT_LE(s.cost, b.cost + 1e-12) << c.target;
    EXPECT_NEAR(s.cost, b.cost, 0.01 + 0.02 * b.cost) << c.target;
    for (std::size_t k = 0; k < 5; ++k)
      EXPECT_NEAR(s.normalized[k], b.x[k], 0.1) << k;
  }
}

TEST(Complementary, SpeedLimitIsAHardBound) {
  RobotProfile slow;
  slow.upper[4] = 1.5;
  const auto s = solve_complementary(regression::paper_model(), slow, 0.9);
  ASSERT_TRUE(s.reachable);
  EXPECT_LE(s.parameters[4], 1.5);
  EXPECT_NEAR(s.achieved_dominance, 0.9, 1e-9);
}

TEST(Complementary, ReportsUnreachableAndUsesNearestReach) {
  RobotProfile tight;  // planning horizon cannot go below 12 s: high dominance is out of reach
  tight.lower[2] = 12.0;
  const auto s = solve_complementary(regression::paper_model(), tight, 0.95);
  EXPECT_FALSE(s.reachable);
  EXPECT_LT(s.reachable_max, 0.95);
  EXPECT_NEAR(s.achieved_dominance, s.reachable_max, 1e-12);
  EXPECT_FALSE(s.note.empty());
  expect_inside(s, tight);
  const auto low = solve_complementary(regression::paper_model(), tight, -0.9);
  EXPECT_FALSE(low.reachable);
  EXPECT_NEAR(low.achieved_dominance, low.reachable_min, 1e-12);
}

TEST(Complementary, NominalAlreadyCompliantCostsNothing) {
  RobotProfile robot;
  robot.nominal = {15.0, 10.0, 12.5, 0.8, 1.4};  // d = -0.41 * (12.5 - 24) / 11.5 = 0.41
  const auto s = solve_complementary(regression::paper_model(), robot, 0.41);
  EXPECT_NEAR(s.cost, 0.0, 1e-20);
  EXPECT_NEAR(s.parameters[2], 12.5, 1e-12);
}

TEST(Complementary, BadProfilesGiveClearMessages) {
  RobotProfile robot;
  robot.weights[3] = 0.0;
  try {
    solve_complementary(regression::paper_model(), robot, 0.5);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("weights.radius"), std::string::npos) << e.what();
  }
  RobotProfile empty;
  empty.lower[4] = 3.0;
  EXPECT_THROW(solve_complementary(regression::paper_model(), empty, 0.5), InputError);
  EXPECT_THROW(solve_complementary(regression::paper_model(), RobotProfile{}, std::nan("")),
               InputError);
}

// A model file with its own normalisation (defaults and half ranges other than the table's) is
// restated in the table's normalisation, not used as if it had the table's: the solution reaches
// the requested dominance as the model itself predicts it.
TEST(Complementary, ModelWithItsOwnNormalisationIsConvertedExactly) {
  regression::Model model = regression::paper_model();
  model.defaults = {10.0, 20.0, 12.0, 1.0, 1.6};
  model.half_ranges = {5.0, 10.0, 6.0, 0.5, 0.4};
  model.coefficients.intercept = 0.1;
  const MotionParameters p{20.0, 7.0, 5.0, 0.6, 1.5};
  const auto restated = table_coefficients(model);
  double restated_d = restated.intercept;
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    restated_d += restated.d[k] * normalize_motion_parameters(p)[k];
  EXPECT_NEAR(restated_d, model.predict(p), 1e-12);
  const auto s = solve_complementary(model, RobotProfile{}, 0.3);
  ASSERT_TRUE(s.reachable) << s.note;
  EXPECT_NEAR(model.predict(s.parameters), 0.3, 1e-9);
  EXPECT_NEAR(s.achieved_dominance, 0.3, 1e-9);
  // The table's own normalisation: the coefficients are taken bit for bit.
  const auto paper = table_coefficients(regression::paper_model());
  EXPECT_EQ(paper.d, regression::paper_model().coefficients.d);
  EXPECT_EQ(paper.intercept, 0.0);
  model.half_ranges[2] = 0.0;
  EXPECT_THROW(table_coefficients(model), InputError);
}

}  // namespace
}  // namespace pdm::navigation
