// `pdm study power`'s engine: 8 participant counts x 100 studies within 60 s on 2 threads,
// bit-identical for any thread count, and its predicted widths (the fitted curve, at a count
// off the grid) within 10 % of the widths observed in independent studies with other seeds.
#include "pdm/regression/power.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace pdm::regression {
namespace {

TEST(StudyPower, EightCountsTimesHundredStudiesIn60sAndPredictsIndependentStudies) {
  PowerOptions o;  // 50..500 participants (8 counts), 48 videos, 100 studies each
  o.threads = 2;
  ASSERT_EQ(o.participants.size(), 8u);
  const auto start = std::chrono::steady_clock::now();
  const PowerResult grid = study_power(o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("power grid: 8 x 100 studies in %.1f s\n", seconds);
  EXPECT_LE(seconds, 60.0);

  PowerOptions check = o;  // other seeds, participant counts between and beyond grid points
  check.seed = 777;
  check.participants = {120, 275, 450};
  const PowerResult observed = study_power(check);
  for (const auto& cell : observed.cells)
    for (size_t k = 0; k < observed.keys.size(); ++k) {
      const double predicted = grid.curve(observed.keys[k], 12).predict(cell.participants);
      std::printf("  %3d participants, %-16s predicted %.4f observed %.4f\n", cell.participants,
                  observed.keys[k].c_str(), predicted, cell.mean_width[k]);
      EXPECT_NEAR(predicted / cell.mean_width[k], 1.0, 0.10);
    }
}

TEST(StudyPower, SameResultForAnyThreadCount) {
  PowerOptions o;
  o.participants = {40, 80};
  o.studies = 12;
  o.threads = 1;
  const PowerResult one = study_power(o);
  o.threads = 3;
  const PowerResult three = study_power(o);
  ASSERT_EQ(one.cells.size(), three.cells.size());
  for (size_t i = 0; i < one.cells.size(); ++i) {
    EXPECT_EQ(one.cells[i].mean_width, three.cells[i].mean_width);
    EXPECT_EQ(one.cells[i].mean_loocv_mae, three.cells[i].mean_loocv_mae);
  }
}

TEST(StudyPower, TargetWidthGivesTheSmallestCountOnTheCurve) {
  WidthCurve c;
  c.a = 0.0025;  // floor 0.05
  c.b = 3.0;
  const auto n = c.participants_for(0.1);
  ASSERT_TRUE(n.has_value());
  EXPECT_LE(c.predict(*n), 0.1);
  EXPECT_GT(c.predict(*n - 1), 0.1);
  EXPECT_NEAR(*n, 400, 1);  // 0.01 = 0.0025 + 3 / n  =>  n = 400 (up to rounding)
  EXPECT_FALSE(c.participants_for(0.05).has_value());
}

}  // namespace
}  // namespace pdm::regression
