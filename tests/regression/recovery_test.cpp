// Recovery and calibration of the synthetic study (brief acceptance points): 390 participants x
// 6 videos over 48 videos (4 scenarios x 12), the paper's D as truth. These are ctests (each a
// few seconds in Release), not benchmarks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pdm/regression/fit.h"
#include "pdm/regression/panel.h"

namespace pdm::regression {
namespace {

struct Trial {
  std::array<double, 5> d{};
  double loocv_mae = 0;
};

Trial run_trial(std::uint64_t seed, const RaterModel& raters) {
  const auto videos = uniform_design(12, seed);
  const auto plan = balanced_plan(videos, 390, 6, seed);
  const auto panel = simulate_panel(videos, plan, paper_model(), raters, seed);
  const auto ratings = panel_ratings(panel);
  const auto data = panel_dataset(videos, ratings);
  Trial t;
  t.d = fit(data, {}).motion_coefficients();
  t.loocv_mae = leave_one_out(data, {}).mae;
  return t;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(Recovery, PaperCoefficientsWithinThreeHundredthsForAtLeast95Of100Seeds) {
  RaterModel raters;    // defaults for rater noise, careless share
  raters.video_sd = 0;  // rater noise only
  const auto truth = paper_model().coefficients.d;
  int within = 0;
  std::array<double, 5> worst{};
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const auto t = run_trial(seed, raters);
    bool ok = true;
    for (size_t k = 0; k < 5; ++k) {
      worst[k] = std::max(worst[k], std::fabs(t.d[k] - truth[k]));
      ok = ok && std::fabs(t.d[k] - truth[k]) <= 0.03;
    }
    within += ok ? 1 : 0;
  }
  std::printf(
      "recovery: %d/100 seeds within +-0.03 on every coefficient; worst |error| = "
      "%.4f %.4f %.4f %.4f %.4f\n",
      within, worst[0], worst[1], worst[2], worst[3], worst[4]);
  EXPECT_GE(within, 95);
}

TEST(Calibration, DefaultRaterModelGivesLoocvMaeMedianBetweenTenAndTwentyHundredths) {
  std::vector<double> with_video, without_video;
  RaterModel defaults;
  RaterModel raters_only = defaults;
  raters_only.video_sd = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    with_video.push_back(run_trial(seed, defaults).loocv_mae);
    without_video.push_back(run_trial(seed, raters_only).loocv_mae);
  }
  const double m_on = median(with_video), m_off = median(without_video);
  std::printf(
      "calibration: median LOOCV MAE over 100 seeds = %.4f (video effects on), %.4f "
      "(off: raters only)\n",
      m_on, m_off);
  EXPECT_GT(m_on, 0.10);
  EXPECT_LT(m_on, 0.20);
  EXPECT_LT(m_off, m_on);  // the video effects carry most of the error, as intended
}

}  // namespace
}  // namespace pdm::regression
