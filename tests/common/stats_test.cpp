#include "pdm/common/stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Stats, StudentCdfIsSymmetricAndMatchesClosedForms) {
  for (double t : {-30.0, -2.0, -0.3, 0.0, 0.7, 4.0}) {
    EXPECT_NEAR(pdm::student_t_cdf(t, 1), 0.5 + std::atan(t) / kPi, 1e-14) << t;  // Cauchy
    EXPECT_NEAR(pdm::student_t_cdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-14) << t;
    EXPECT_NEAR(pdm::student_t_cdf(t, 5.5) + pdm::student_t_cdf(-t, 5.5), 1.0, 1e-15) << t;
  }
}

TEST(Stats, StudentQuantileMatchesClosedFormsAndTables) {
  for (double p : {0.6, 0.9, 0.975, 0.995, 0.9995}) {
    EXPECT_NEAR(pdm::student_t_quantile(p, 1), std::tan(kPi * (p - 0.5)),
                1e-9 * std::tan(kPi * (p - 0.5)));
    EXPECT_NEAR(pdm::student_t_quantile(p, 2), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-10);
    EXPECT_NEAR(pdm::student_t_quantile(1 - p, 7), -pdm::student_t_quantile(p, 7), 1e-12);
  }
  EXPECT_NEAR(pdm::student_t_quantile(0.975, 10), 2.228139, 1e-6);  // printed tables
  EXPECT_NEAR(pdm::student_t_quantile(0.975, 47), 2.011741, 1e-6);
  EXPECT_NEAR(pdm::student_t_quantile(0.975, 1e7), 1.959964, 1e-6);  // -> normal
}

TEST(Stats, StudentQuantileReachesFarTails) {
  // t(0.99999, 1) = tan(0.49999 pi) ~ 31831: outside the default bracket [-1000, 1000].
  const double p = 0.99999;
  EXPECT_NEAR(pdm::student_t_quantile(p, 1), std::tan(kPi * (p - 0.5)), 1e-6);
  EXPECT_NEAR(pdm::student_t_quantile(1 - p, 1), -std::tan(kPi * (p - 0.5)), 1e-6);
}

TEST(Stats, StudentQuantileIsNanOutsideItsDomain) {
  EXPECT_TRUE(std::isnan(pdm::student_t_quantile(0.0, 3)));
  EXPECT_TRUE(std::isnan(pdm::student_t_quantile(1.0, 3)));
  EXPECT_TRUE(std::isnan(pdm::student_t_quantile(0.5, 0)));
  EXPECT_TRUE(std::isnan(pdm::student_t_quantile(std::nan(""), 3)));
}

TEST(Stats, IncompleteBetaMatchesClosedForms) {
  // I_x(1, b) = 1 - (1 - x)^b; I_x(a, 1) = x^a.
  for (double x : {0.01, 0.3, 0.5, 0.9, 0.999}) {
    EXPECT_NEAR(pdm::regularized_incomplete_beta(1, 3.5, x, 1 - x), 1 - std::pow(1 - x, 3.5),
                1e-14);
    EXPECT_NEAR(pdm::regularized_incomplete_beta(2.5, 1, x, 1 - x), std::pow(x, 2.5), 1e-14);
  }
  EXPECT_EQ(pdm::regularized_incomplete_beta(2, 3, 0, 1), 0.0);
  EXPECT_EQ(pdm::regularized_incomplete_beta(2, 3, 1, 0), 1.0);
}

TEST(Stats, IncompleteBetaUsesYNearOne) {
  // I_x(1, b) = 1 - (1 - x)^b = 1 - y^b. With y = 1e-12 the double nearest 1 - y is off by
  // 9e-17 (8.9e-5 of y), which would move y^0.5 by 4e-11: the result must come from y.
  const double y = 1e-12;
  EXPECT_NEAR(pdm::regularized_incomplete_beta(1, 0.5, 1 - y, y), 1 - std::sqrt(y), 1e-15);
  // I_x(a, b) + I_y(b, a) = 1.
  for (double x : {0.1, 0.5, 0.77, 0.999})
    EXPECT_NEAR(pdm::regularized_incomplete_beta(2.5, 4, x, 1 - x) +
                    pdm::regularized_incomplete_beta(4, 2.5, 1 - x, x),
                1.0, 1e-15)
        << x;
  EXPECT_TRUE(std::isnan(pdm::regularized_incomplete_beta(-1, 2, 0.5, 0.5)));
}

TEST(Stats, MeanAndSampleVarianceMatchHandValues) {
  // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, squared deviations sum to 32, so 32 / 7 with n - 1.
  const auto mv = pdm::mean_and_variance({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(mv.mean, 5.0);
  EXPECT_DOUBLE_EQ(mv.variance, 32.0 / 7.0);
  const auto pair = pdm::mean_and_variance({-1.5, 1.5});
  EXPECT_EQ(pair.mean, 0.0);
  EXPECT_EQ(pair.variance, 4.5);
  const auto one = pdm::mean_and_variance({3.0});
  EXPECT_EQ(one.mean, 3.0);
  EXPECT_TRUE(std::isnan(one.variance));
  EXPECT_TRUE(std::isnan(pdm::mean_and_variance({}).mean));
}

TEST(Stats, MedianOfOddAndEvenCounts) {
  EXPECT_EQ(pdm::median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(pdm::median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(pdm::median({7.0}), 7.0);
  EXPECT_EQ(pdm::median({-1.0, 5.0, 5.0, 5.0}), 5.0);
  EXPECT_TRUE(std::isnan(pdm::median({})));
}

TEST(Stats, QuantileOfAnArithmeticSequenceIsLinear) {
  // Values 1..n in shuffled order: the type-7 quantile is 1 + p (n - 1) for every p.
  std::vector<double> v;
  for (int k = 1; k <= 11; ++k)
    v.push_back(k);
  std::shuffle(v.begin(), v.end(), std::mt19937(7));
  for (double p : {0.0, 0.05, 0.25, 0.5, 0.625, 0.9, 1.0})
    EXPECT_NEAR(pdm::quantile(v, p), 1 + p * 10, 1e-12) << p;
  EXPECT_EQ(pdm::quantile(v, 0.25), 3.5);
}

TEST(Stats, QuantileMatchesSortAndInterpolate) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (int n : {1, 2, 3, 10, 101}) {
    std::vector<double> v(n);
    for (auto& x : v)
      x = normal(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (double p : {0.0, 0.1, 0.33, 0.5, 0.8, 1.0}) {
      const double h = p * (n - 1);
      const auto lo = static_cast<std::size_t>(h);
      const double expected = lo + 1 < sorted.size()
                                  ? sorted[lo] + (h - lo) * (sorted[lo + 1] - sorted[lo])
                                  : sorted[lo];
      EXPECT_NEAR(pdm::quantile(v, p), expected, 1e-15) << n << " " << p;
    }
    EXPECT_NEAR(pdm::quantile(v, 0.5), pdm::median(v), 1e-15) << n;
  }
}

TEST(Stats, QuantileIsNanOutsideItsDomain) {
  EXPECT_TRUE(std::isnan(pdm::quantile({}, 0.5)));
  EXPECT_TRUE(std::isnan(pdm::quantile({1.0, 2.0}, -0.1)));
  EXPECT_TRUE(std::isnan(pdm::quantile({1.0, 2.0}, 1.5)));
  EXPECT_TRUE(std::isnan(pdm::quantile({1.0, 2.0}, std::nan(""))));
}

}  // namespace
