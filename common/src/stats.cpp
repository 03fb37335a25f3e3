#include "pdm/common/stats.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <cmath>
#include <cstddef>
#include <limits>

namespace pdm {
namespace {

namespace bm = boost::math;

// Bad arguments give NaN (the documented contract) instead of Boost's default exceptions;
// quantiles that do not fit in a double give +-inf.
using Policy = bm::policies::policy<bm::policies::domain_error<bm::policies::ignore_error>,
                                    bm::policies::overflow_error<bm::policies::ignore_error>>;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// The k-th smallest value (0-based); partially reorders `values` so that the k values before
/// index k are the k smallest.
double nth_smallest(std::vector<double>& values, std::size_t k) {
  const auto it = values.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(values.begin(), it, values.end());
  return *it;
}

/// After nth_smallest(values, k) with k >= 1: the (k-1)-th smallest value, the largest of the k
/// values in front.
double largest_before(const std::vector<double>& values, std::size_t k) {
  return *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k));
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x, double y) {
  if (!(a > 0) || !(b > 0) || !(x >= 0 && x <= 1) || !(y >= 0 && y <= 1)) return kNan;
  if (x <= 0) return 0;
  if (y <= 0) return 1;
  return x <= 0.5 ? bm::ibeta(a, b, x, Policy()) : bm::ibetac(b, a, y, Policy());
}

double student_t_cdf(double t, double dof) {
  if (!(dof > 0) || std::isnan(t)) return kNan;
  return bm::cdf(bm::students_t_distribution<double, Policy>(dof), t);
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0)) return kNan;
  return bm::quantile(bm::students_t_distribution<double, Policy>(dof), p);
}

MeanVariance mean_and_variance(const std::vector<double>& values) {
  const auto n = static_cast<double>(values.size());
  MeanVariance out;
  for (double v : values)
    out.mean += v;
  out.mean /= n;
  double squares = 0;
  for (double v : values)
    squares += (v - out.mean) * (v - out.mean);
  out.variance = squares / (n - 1);
  return out;
}

double median(std::vector<double> values) {
  if (values.empty()) return kNan;
  const std::size_t n = values.size();
  const double upper = nth_smallest(values, n / 2);
  if (n % 2 == 1) return upper;
  return 0.5 * (largest_before(values, n / 2) + upper);
}

double quantile(std::vector<double> values, double p) {
  if (values.empty() || !(p >= 0 && p <= 1)) return kNan;
  const double h = p * static_cast<double>(values.size() - 1);
  const auto lower = static_cast<std::size_t>(std::floor(h));
  if (lower + 1 >= values.size()) return nth_smallest(values, values.size() - 1);
  const double above = nth_smallest(values, lower + 1);
  const double below = largest_before(values, lower + 1);
  const double fraction = h - static_cast<double>(lower);
  return fraction == 0 ? below : below + fraction * (above - below);
}

}  // namespace pdm
