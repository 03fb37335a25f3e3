// The regression against an independent computation (normal equations in long double), and its
// refusals of inputs it cannot fit honestly.
#include "pdm/regression/fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/regression/panel.h"

namespace pdm::regression {
namespace {

using LMatrix = std::vector<std::vector<long double>>;

/// A fixed fixture: 20 videos with parameters uniform in the paper's ranges and labels from a
/// known linear rule plus deterministic "noise" (a sine of the row index).
Dataset fixture(int per_scenario = 5) {
  Dataset data;
  data.source = "fixture.csv";
  int i = 0;
  for (const auto& v : uniform_design(per_scenario, 42)) {
    const auto x = normalize_motion_parameters(v.parameters);
    const double d = 0.02 * x[0] - 0.05 * x[1] - 0.4 * x[2] + 0.07 * x[3] + 0.12 * x[4] +
                     0.08 * std::sin(1.7 * i + 0.3);
    data.rows.push_back({v.id, v.scenario, v.parameters, d, i + 2});
    ++i;
  }
  return data;
}

LMatrix design(const Dataset& data, bool intercept) {
  LMatrix x;
  for (const auto& row : data.rows) {
    const auto n = normalize_motion_parameters(row.parameters);
    std::vector<long double> r;
    if (intercept) r.push_back(1.0L);
    // Recompute the normalisation in long double from the raw values, independently.
    for (size_t k = 0; k < 5; ++k)
      r.push_back((static_cast<long double>(row.parameters[k]) -
                   static_cast<long double>(kMotionParameters[k].default_value)) /
                  ((static_cast<long double>(kMotionParameters[k].max) -
                    static_cast<long double>(kMotionParameters[k].min)) /
                   2.0L));
    (void)n;
    x.push_back(r);
  }
  return x;
}

/// Inverse by Gauss-Jordan with partial pivoting, in long double.
LMatrix inverse(LMatrix a) {
  const size_t p = a.size();
  LMatrix inv(p, std::vector<long double>(p, 0));
  for (size_t i = 0; i < p; ++i)
    inv[i][i] = 1;
  for (size_t c = 0; c < p; ++c) {
    size_t best = c;
    for (size_t r = c + 1; r < p; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[best][c])) best = r;
    std::swap(a[c], a[best]);
    std::swap(inv[c], inv[best]);
    const long double piv = a[c][c];
    for (size_t k = 0; k < p; ++k) {
      a[c][k] /= piv;
      inv[c][k] /= piv;
    }
    for (size_t r = 0; r < p; ++r) {
      if (r == c) continue;
      const long double f = a[r][c];
      for (size_t k = 0; k < p; ++k) {
        a[r][k] -= f * a[c][k];
        inv[r][k] -= f * inv[c][k];
      }
    }
  }
  return inv;
}

struct Reference {
  std::vector<long double> beta, se;
};

/// beta = (X'X + λI)⁻¹ X'y over rows not equal to `skip`.
Reference reference_fit(const LMatrix& x, const std::vector<long double>& y, long double lambda,
                        size_t skip = SIZE_MAX) {
  const size_t p = x[0].size();
  LMatrix a(p, std::vector<long double>(p, 0));
  std::vector<long double> b(p, 0);
  size_t n = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (i == skip) continue;
    ++n;
    for (size_t j = 0; j < p; ++j) {
      b[j] += x[i][j] * y[i];
      for (size_t k = 0; k < p; ++k)
        a[j][k] += x[i][j] * x[i][k];
    }
  }
  for (size_t j = 0; j < p; ++j)
    a[j][j] += lambda;
  const LMatrix inv = inverse(a);
  Reference r;
  r.beta.assign(p, 0);
  for (size_t j = 0; j < p; ++j)
    for (size_t k = 0; k < p; ++k)
      r.beta[j] += inv[j][k] * b[k];
  long double rss = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (i == skip) continue;
    long double f = 0;
    for (size_t j = 0; j < p; ++j)
      f += x[i][j] * r.beta[j];
    rss += (y[i] - f) * (y[i] - f);
  }
  const long double s2 = rss / static_cast<long double>(n - p);
  for (size_t j = 0; j < p; ++j)
    r.se.push_back(std::sqrt(s2 * inv[j][j]));
  return r;
}

void expect_matches_reference(const Dataset& data, const FitOptions& options) {
  const bool intercept = options.form == FitForm::intercept;
  const LMatrix x = design(data, intercept);
  std::vector<long double> y;
  for (const auto& row : data.rows)
    y.push_back(row.d);
  const long double lambda = options.form == FitForm::ridge ? options.lambda : 0.0L;
  const auto ref = reference_fit(x, y, lambda);
  const FitResult f = fit(data, options);
  ASSERT_EQ(f.coefficients.size(), ref.beta.size());
  for (size_t j = 0; j < ref.beta.size(); ++j) {
    EXPECT_NEAR(f.coefficients[j].estimate, static_cast<double>(ref.beta[j]), 1e-9) << j;
    if (options.form != FitForm::ridge) {
      EXPECT_NEAR(f.coefficients[j].std_error, static_cast<double>(ref.se[j]), 1e-9) << j;
    }
  }
  const LoocvResult cv = leave_one_out(data, options);
  for (size_t i = 0; i < x.size(); ++i) {
    const auto held = reference_fit(x, y, lambda, i);
    long double pred = 0;
    for (size_t j = 0; j < held.beta.size(); ++j)
      pred += x[i][j] * held.beta[j];
    EXPECT_NEAR(cv.predicted[i], static_cast<double>(pred), 1e-9) << "video " << i;
    EXPECT_NEAR(cv.predicted_shortcut[i], static_cast<double>(pred), 1e-9) << "video " << i;
  }
  EXPECT_LT(cv.max_shortcut_difference, 1e-12);
}

TEST(Fit, NoInterceptMatchesLongDoubleNormalEquations) {
  expect_matches_reference(fixture(), {});
}

TEST(Fit, InterceptMatchesLongDoubleNormalEquations) {
  expect_matches_reference(fixture(), {FitForm::intercept, 0, 0.95});
}

TEST(Fit, RidgeMatchesLongDoubleNormalEquationsAndItsHatShortcut) {
  expect_matches_reference(fixture(), {FitForm::ridge, 0.5, 0.95});
}

TEST(Fit, StatisticsFollowTheirDefinitions) {
  const Dataset data = fixture();
  const FitResult f = fit(data, {});
  double rss = 0, ss_raw = 0, mean = 0;
  for (size_t i = 0; i < data.rows.size(); ++i) {
    EXPECT_NEAR(f.residuals[i], data.rows[i].d - f.fitted[i], 1e-15);
    rss += f.residuals[i] * f.residuals[i];
    ss_raw += data.rows[i].d * data.rows[i].d;
    mean += data.rows[i].d;
  }
  mean /= static_cast<double>(data.rows.size());
  double ss_centred = 0;
  for (const auto& r : data.rows)
    ss_centred += (r.d - mean) * (r.d - mean);
  EXPECT_NEAR(f.rss, rss, 1e-12);
  EXPECT_NEAR(f.r2_uncentred, 1 - rss / ss_raw, 1e-12);
  EXPECT_NEAR(f.r2_centred, 1 - rss / ss_centred, 1e-12);
  EXPECT_DOUBLE_EQ(f.df_residual, 20 - 5);
  double h_sum = 0;
  for (double h : f.leverage)
    h_sum += h;
  EXPECT_NEAR(h_sum, 5.0, 1e-12);  // trace of an OLS hat matrix is the column count
  const double t = student_t_quantile(0.975, 15);
  EXPECT_NEAR(t, 2.131450, 1e-6);  // t_{0.975, 15} from printed tables
  for (const auto& c : f.coefficients)
    EXPECT_NEAR(c.ci_high - c.estimate, t * c.std_error, 1e-12);
}

TEST(Fit, StudentQuantileMatchesClosedFormsAndTables) {
  // df = 1 (Cauchy) and df = 2 have closed-form quantiles.
  for (double p : {0.6, 0.9, 0.975, 0.995}) {
    EXPECT_NEAR(student_t_quantile(p, 1), std::tan(3.14159265358979323846 * (p - 0.5)), 1e-9);
    EXPECT_NEAR(student_t_quantile(p, 2), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-10);
    EXPECT_NEAR(student_t_quantile(1 - p, 7), -student_t_quantile(p, 7), 1e-12);
  }
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228139, 1e-6);  // printed tables
  EXPECT_NEAR(student_t_quantile(0.975, 120), 1.979930, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.959964, 1e-6);  // -> normal
}

TEST(Fit, LoocvMaeIsTheMeanAbsoluteHeldOutError) {
  const Dataset data = fixture();
  const auto cv = leave_one_out(data, {});
  double sum = 0, sq = 0;
  for (size_t i = 0; i < data.rows.size(); ++i) {
    sum += std::fabs(data.rows[i].d - cv.predicted[i]);
    sq += std::pow(data.rows[i].d - cv.predicted[i], 2);
  }
  EXPECT_NEAR(cv.mae, sum / 20, 1e-15);
  EXPECT_NEAR(cv.rmse, std::sqrt(sq / 20), 1e-15);
  EXPECT_GT(cv.mae, 0.0);
}

std::string error_of(const Dataset& data, const FitOptions& options = {}) {
  try {
    (void)fit(data, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(FitRefuses, FewerVideosThanCoefficientsPlusOne) {
  Dataset data = fixture();
  data.rows.resize(5);
  const auto message = error_of(data);
  EXPECT_NE(message.find("5 videos"), std::string::npos) << message;
  EXPECT_NE(message.find("need at least 6"), std::string::npos) << message;
  data = fixture();
  data.rows.resize(6);
  EXPECT_NE(error_of(data, {FitForm::intercept, 0, 0.95}).find("need at least 7"),
            std::string::npos);
  EXPECT_EQ(error_of(data), "");  // 6 videos are enough for the 5-coefficient form
}

TEST(FitRefuses, ConstantColumnNamingTheParameter) {
  Dataset data = fixture();
  for (auto& r : data.rows)
    r.parameters[3] = 0.8;
  const auto message = error_of(data);
  EXPECT_NE(message.find("radius"), std::string::npos) << message;
  EXPECT_NE(message.find("constant column"), std::string::npos) << message;
}

TEST(FitRefuses, NanNamingVideoLineAndField) {
  Dataset data = fixture();
  data.rows[4].parameters[4] = std::numeric_limits<double>::quiet_NaN();
  const auto message = error_of(data);
  EXPECT_NE(message.find("fixture.csv:6: pref_speed"), std::string::npos) << message;
  EXPECT_NE(message.find(data.rows[4].video), std::string::npos) << message;
  data = fixture();
  data.rows[0].d = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_of(data).find("fixture.csv:2: d"), std::string::npos);
}

TEST(FitRefuses, RankDeficientDesign) {
  Dataset data = fixture();
  // Make x_radius equal x_pref_speed in every video: two columns, one direction.
  for (auto& r : data.rows) {
    const double x5 = (r.parameters[4] - 1.4) / 0.5;
    r.parameters[3] = 0.8 + 0.85 * x5;
  }
  const auto message = error_of(data);
  EXPECT_NE(message.find("rank-deficient (rank 4 of 5)"), std::string::npos) << message;
  // Ridge is the explicit way to fit such data.
  EXPECT_EQ(error_of(data, {FitForm::ridge, 0.1, 0.95}), "");
}

TEST(FitRefuses, BadLambda) {
  EXPECT_NE(error_of(fixture(), {FitForm::ridge, 0, 0.95}).find("lambda"), std::string::npos);
  EXPECT_NE(error_of(fixture(), {FitForm::no_intercept, 0.3, 0.95}).find("only the ridge"),
            std::string::npos);
}

TEST(Bootstrap, VideosIsSeededAndBracketsTheEstimate) {
  const Dataset data = fixture(12);
  const BootstrapOptions boot{400, 7, 0.95};
  const auto a = bootstrap_videos(data, {}, boot);
  const auto b = bootstrap_videos(data, {}, boot);
  const auto f = fit(data, {});
  ASSERT_EQ(a.keys.size(), 5u);
  EXPECT_EQ(a.used, 400);
  for (size_t j = 0; j < 5; ++j) {
    EXPECT_EQ(a.ci_low[j], b.ci_low[j]);
    EXPECT_EQ(a.ci_high[j], b.ci_high[j]);
    EXPECT_LT(a.ci_low[j], f.coefficients[j].estimate);
    EXPECT_GT(a.ci_high[j], f.coefficients[j].estimate);
    // The bootstrap sd should be of the order of the analytic SE (within a factor of 2).
    EXPECT_GT(a.sd[j], 0.5 * f.coefficients[j].std_error);
    EXPECT_LT(a.sd[j], 2.0 * f.coefficients[j].std_error);
  }
  const auto c = bootstrap_videos(data, {}, {400, 8, 0.95});
  EXPECT_NE(a.ci_low[2], c.ci_low[2]);
}

TEST(Bootstrap, RatersResamplesParticipantsAndRecomputesLabels) {
  const auto videos = uniform_design(12, 3);
  const auto plan = balanced_plan(videos, 390, 6, 3);
  RaterModel raters;
  raters.video_sd = 0;
  const auto panel = simulate_panel(videos, plan, paper_model(), raters, 3);
  const auto ratings = panel_ratings(panel);
  const auto data = panel_dataset(videos, ratings);
  const auto boot = bootstrap_raters(data, ratings, {}, {300, 11, 0.95});
  const auto f = fit(data, {});
  EXPECT_EQ(boot.used, 300);
  for (size_t j = 0; j < 5; ++j) {
    EXPECT_LT(boot.ci_low[j], f.coefficients[j].estimate);
    EXPECT_GT(boot.ci_high[j], f.coefficients[j].estimate);
    // With rater noise only, resampling raters should give intervals of the same order as the
    // analytic ones (which see only the label noise).
    EXPECT_LT(boot.sd[j], 2.0 * f.coefficients[j].std_error) << j;
    EXPECT_GT(boot.sd[j], 0.4 * f.coefficients[j].std_error) << j;
  }
  std::vector<Rating> stray = ratings;
  stray.push_back({"X", "ZZ-99", Item::dominant, 3});
  EXPECT_THROW((void)bootstrap_raters(data, stray, {}, {10, 1, 0.95}), InputError);
}

TEST(Fit, PerScenarioFitsEachScenarioSeparately) {
  const Dataset data = fixture(12);
  const auto fits = fit_per_scenario(data, {});
  ASSERT_EQ(fits.size(), 4u);
  EXPECT_EQ(fits[0].scenario, "corridor");  // sorted
  for (const auto& s : fits)
    EXPECT_EQ(s.fit.n, 12);
}

}  // namespace
}  // namespace pdm::regression
