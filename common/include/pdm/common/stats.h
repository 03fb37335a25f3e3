#pragma once
// Numeric helpers shared by the libraries: Student's t (study labels, regression confidence
// intervals) and the incomplete beta behind it, from Boost.Math; means, variances, medians and
// sample quantiles.
#include <vector>

namespace pdm {

/// Regularised incomplete beta function I_x(a, b) for a, b > 0, x in [0, 1]; `y` = 1 - x,
/// passed separately so that x close to 1 keeps its precision (the upper half is evaluated as
/// the complement I_y(b, a) from `y`). Boost.Math's ibeta/ibetac. NaN outside the domain.
double regularized_incomplete_beta(double a, double b, double x, double y);

/// P(T <= t) for Student's t with `dof` > 0 degrees of freedom (dof need not be an integer);
/// NaN when dof <= 0 or an argument is NaN.
double student_t_cdf(double t, double dof);

/// The p-quantile of Student's t with `dof` > 0 degrees of freedom (Boost.Math's inverse);
/// NaN unless 0 < p < 1 and dof > 0.
double student_t_quantile(double p, double dof);

struct MeanVariance {
  double mean = 0;
  double variance = 0;  ///< sample variance: sum of squared deviations / (n - 1)
};

/// The mean (values summed in order, divided by n) and the sample variance of `values`; NaN mean
/// for no values, NaN variance for fewer than two.
MeanVariance mean_and_variance(const std::vector<double>& values);

/// The median: the middle value, or the mean of the two middle values of an even count; NaN for
/// no values. Values must not be NaN (as for quantile).
double median(std::vector<double> values);

/// The sample p-quantile, 0 <= p <= 1, interpolating linearly between order statistics: with
/// the values sorted as v[0..n-1] and h = p (n - 1), v[floor h] + (h - floor h)(v[floor h + 1] -
/// v[floor h]) (R's type 7, numpy's default). quantile(v, 0.5) is median(v) up to rounding. NaN for
/// no values or p outside [0, 1].
double quantile(std::vector<double> values, double p);

}  // namespace pdm
