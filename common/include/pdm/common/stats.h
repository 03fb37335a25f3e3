#pragma once
// Numeric helpers shared by the study (labels) and regression (fit) libraries.

namespace pdm {

/// Regularised incomplete beta function I_x(a, b) for a, b > 0, x in [0, 1]; `y` = 1 - x,
/// passed separately so that x close to 1 keeps its precision. Continued fraction (modified
/// Lentz), relative accuracy about 1e-15.
double regularized_incomplete_beta(double a, double b, double x, double y);

/// P(T <= t) for Student's t with `dof` > 0 degrees of freedom (dof need not be an integer).
double student_t_cdf(double t, double dof);

/// The p-quantile of Student's t with `dof` > 0 degrees of freedom, by bisection of
/// student_t_cdf to the last bit; NaN unless 0 < p < 1 and dof > 0.
double student_t_quantile(double p, double dof);

}  // namespace pdm
