// Recovery of known truth by the three models: on 100 synthetic studies each, the 95 % intervals
// must cover the true coefficients at 90-98 % (pooled over the coefficients: 500-600 intervals,
// so a true 95 % lands in that band with near certainty while a missing variance component,
// e.g. intervals that ignore the video effect, does not).
//  - OLS and LMM: the synthetic rater panel with a truth it reproduces without clamping
//    (intercept 0.25 + half the paper's D, keeping every video's truth inside 0.15..0.83, video
//    sd 0.05), fitted with an intercept. E[per-rater d] = truth exactly (docs/model.md §4).
//  - CLMM: studies drawn from the CLMM itself (logistic latent answers, a normal rater effect),
//    since the panel's answers follow no cumulative link model and so have no true β.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "pdm/common/random.h"
#include "pdm/regression/fit.h"
#include "pdm/regression/mixed.h"
#include "pdm/regression/ordinal.h"
#include "rater_study.h"

namespace pdm::regression {
namespace {

constexpr int kStudies = 100;

Model panel_truth() {
  Model m = paper_model();
  m.form = FitForm::intercept;
  m.coefficients.intercept = 0.25;
  for (auto& d : m.coefficients.d)
    d /= 2;
  return m;
}

struct Coverage {
  int covered = 0, intervals = 0;
  double share() const { return static_cast<double>(covered) / intervals; }
  void add(const Coefficient& c, double truth) {
    covered += (c.ci_low <= truth && truth <= c.ci_high) ? 1 : 0;
    ++intervals;
  }
};

TEST(RaterModelsCoverage, OlsAndMixedIntervalsCoverThePanelsTruth) {
  const Model truth = panel_truth();
  RaterModel raters;
  raters.video_sd = 0.05;
  std::vector<double> true_values{truth.coefficients.intercept};
  for (double d : truth.coefficients.d)
    true_values.push_back(d);
  Coverage ols, mixed;
  for (std::uint64_t seed = 1; seed <= kStudies; ++seed) {
    const RaterData data = testing::synthetic_study(12, 120, 6, truth, raters, 1000 + seed);
    FitOptions o;
    o.form = FitForm::intercept;
    const FitResult f = fit(data.videos, o);
    const MixedFit m = fit_mixed(data, {true, 0.95});
    for (size_t j = 0; j < true_values.size(); ++j) {
      ols.add(f.coefficients[j], true_values[j]);
      mixed.add(m.coefficients[j], true_values[j]);
    }
  }
  std::printf("coverage of 95 %% intervals: OLS %d/%d, LMM %d/%d\n", ols.covered, ols.intervals,
              mixed.covered, mixed.intervals);
  EXPECT_GE(ols.share(), 0.90);
  EXPECT_LE(ols.share(), 0.98);
  EXPECT_GE(mixed.share(), 0.90);
  EXPECT_LE(mixed.share(), 0.98);
}

/// A study drawn from the CLMM: 24 videos, 60 raters x 6 videos x 4 items.
RaterData clmm_study(const std::array<double, 5>& beta, const std::array<double, 4>& alpha,
                     double rater_sd, std::uint64_t seed) {
  const auto videos = uniform_design(6, seed);
  const auto plan = balanced_plan(videos, 60, 6, seed);
  Dataset data;
  data.source = "clmm study";
  std::map<std::string, int> index;
  for (const auto& v : videos) {
    index[v.id] = static_cast<int>(data.rows.size());
    data.rows.push_back({v.id, v.scenario, v.parameters, 0.5, 0});
  }
  std::vector<Rating> ratings;
  Rng rng(stream_seed(seed, 0x636c6d6d, 0));
  for (const auto& slot : plan) {
    std::string rater = "R";
    rater.append(std::to_string(slot.slot));
    const double b = rater_sd * rng.normal();
    for (const auto& id : slot.videos) {
      const auto x = normalize_motion_parameters(videos[static_cast<size_t>(index[id])].parameters);
      double eta = b;
      for (size_t k = 0; k < 5; ++k)
        eta += beta[k] * x[k];
      for (int j = 0; j < 4; ++j) {
        // Latent logistic answer: y = 1 + #{k : α_k < η + logistic noise}.
        const double u = rng.open_uniform01();
        const double latent = eta + std::log(u / (1 - u));
        int y = 1;
        for (double a : alpha)
          y += latent > a ? 1 : 0;
        const bool reversed = j == 0 || j == 1;  // submissive, withdrawn are answered reversed
        ratings.push_back({rater, id, static_cast<Item>(j), reversed ? 6 - y : y});
      }
    }
  }
  return join_ratings(data, ratings);
}

TEST(RaterModelsCoverage, OrdinalIntervalsCoverTheTruthOfClmmStudies) {
  const std::array<double, 5> beta{0.1, -0.3, -1.6, 0.3, 0.6};
  const std::array<double, 4> alpha{0.0, 1.2, 2.2, 3.4};
  Coverage coverage;
  double sd_sum = 0;
  for (std::uint64_t seed = 1; seed <= kStudies; ++seed) {
    const OrdinalFit f = fit_ordinal(clmm_study(beta, alpha, 0.5, 2000 + seed), {});
    for (size_t k = 0; k < 5; ++k)
      coverage.add(f.coefficients[k], beta[k]);
    sd_sum += f.rater.sd;
  }
  std::printf("coverage of 95 %% intervals: CLMM %d/%d; mean rater sd %.3f (truth 0.5)\n",
              coverage.covered, coverage.intervals, sd_sum / kStudies);
  EXPECT_GE(coverage.share(), 0.90);
  EXPECT_LE(coverage.share(), 0.98);
  EXPECT_NEAR(sd_sum / kStudies, 0.5, 0.05);
}

}  // namespace
}  // namespace pdm::regression
