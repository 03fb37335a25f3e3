#include "pdm/common/stats.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
