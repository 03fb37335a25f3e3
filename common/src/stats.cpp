#include "pdm/common/stats.h"

#include <cmath>

namespace pdm {
namespace {

// Continued fraction of the incomplete beta function (modified Lentz).
double beta_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    double num = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + num * d;
    c = 1.0 + num / c;
    if (std::abs(d) < kTiny) d = kTiny;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    num = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + num * d;
    c = 1.0 + num / c;
    if (std::abs(d) < kTiny) d = kTiny;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return h;
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x, double y) {
  if (x <= 0) return 0;
  if (y <= 0) return 1;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log(y);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * beta_fraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * beta_fraction(b, a, y) / b;
}

double student_t_cdf(double t, double dof) {
  const double x = dof / (dof + t * t), y = t * t / (dof + t * t);
  // Lower tail P(T < -|t|) = I_x(dof/2, 1/2) / 2, computed from the smaller side.
  const double tail = x < 0.5 ? 0.5 * regularized_incomplete_beta(dof / 2.0, 0.5, x, y)
                              : 0.5 * (1.0 - regularized_incomplete_beta(0.5, dof / 2.0, y, x));
  return t >= 0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0)) return std::nan("");
  // [-1000, 1000] holds every quantile a confidence interval asks for; only extreme tails with
  // very few degrees of freedom need the bracket widened, by one halving per doubling.
  // 200 halvings of the default bracket reach adjacent doubles for |t| > 1e-40.
  double lo = -1e3, hi = 1e3;
  int halvings = 200;
  for (; student_t_cdf(hi, dof) < p && hi < 1e300; ++halvings)
    lo = hi, hi *= 2;
  for (; student_t_cdf(lo, dof) >= p && lo > -1e300; ++halvings)
    hi = lo, lo *= 2;
  for (int i = 0; i < halvings; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace pdm
