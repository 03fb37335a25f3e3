// Cumulative link mixed model with a logit link and a random rater intercept, Laplace
// approximation (docs/model.md "Ordinal model"). For rater r with answers i,
//   g_r(b) = Σ_i log P(y_i | η_i + b) - b² / (2σ²),
//   log L_r ≈ g_r(b̂_r) - log σ - ½ log(-g_r''(b̂_r)),
// b̂_r the mode of g_r (concave: a damped 1-D Newton iteration). The same approximation as
// ordinal::clmm (it works with u = b / σ; the Laplace approximation is invariant under that
// linear change of variable).
#include "pdm/regression/ordinal.h"

#include <algorithm>
#include <cmath>
#include <nlopt.hpp>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "rater_models_internal.h"
#include "solver.h"

namespace pdm::regression {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::array<double, 5> OrdinalFit::motion_coefficients() const {
  return detail::motion_estimates(coefficients);
}

std::array<double, 4> OrdinalFit::threshold_values() const {
  std::array<double, 4> a{};
  for (size_t k = 0; k < 4; ++k)
    a[k] = thresholds[k].estimate;
  return a;
}

namespace {

constexpr int kParameters = 10;  // α_1, 3 log gaps, 5 β, log σ_b

double logistic(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

/// One answer category's probability and its first two derivatives in the linear predictor.
struct CategoryTerms {
  double log_p, d1, d2;  ///< log P, d log P / dη, d² log P / dη²
};

CategoryTerms category_terms(const std::array<double, 4>& alpha, int category, double eta) {
  // P = F(z1) - F(z0), z_k = α_k - η (α_0 = -∞, α_5 = +∞); dz/dη = -1.
  double p, f1 = 0, f0 = 0, g1 = 0, g0 = 0;
  const bool has_upper = category<5, has_lower = category> 1;
  const double z1 = has_upper ? alpha[static_cast<size_t>(category - 1)] - eta : 0;
  const double z0 = has_lower ? alpha[static_cast<size_t>(category - 2)] - eta : 0;
  if (!has_lower)
    p = logistic(z1);
  else if (!has_upper)
    p = logistic(-z0);
  else
    p = z0 > 0 ? logistic(-z0) - logistic(-z1) : logistic(z1) - logistic(z0);
  if (has_upper) {
    const double F = logistic(z1);
    f1 = F * (1 - F);
    g1 = f1 * (1 - 2 * F);
  }
  if (has_lower) {
    const double F = logistic(z0);
    f0 = F * (1 - F);
    g0 = f0 * (1 - 2 * F);
  }
  const double d1 = -(f1 - f0) / p;
  return {std::log(p), d1, (g1 - g0) / p - d1 * d1};
}

/// The answers grouped by rater: (video, category, count) with category 1..5 after reversal.
struct Answer {
  int video, category, count;
};

std::vector<std::vector<Answer>> answers_by_rater(const RaterData& data) {
  std::vector<std::vector<Answer>> out(data.raters.size());
  for (const auto& c : data.cells) {
    std::array<int, 6> counts{};
    for (size_t j = 0; j < 4; ++j) {
      const bool reversed =
          j == static_cast<size_t>(Item::submissive) || j == static_cast<size_t>(Item::withdrawn);
      ++counts[static_cast<size_t>(reversed ? 6 - c.items[j] : c.items[j])];
    }
    for (int k = 1; k <= 5; ++k)
      if (counts[static_cast<size_t>(k)] > 0)
        out[static_cast<size_t>(c.rater)].push_back({c.video, k, counts[static_cast<size_t>(k)]});
  }
  return out;
}

struct Parameters {
  std::array<double, 4> alpha{};
  VectorXd beta;
  double sigma = 1;
};

Parameters unpack(const std::vector<double>& x) {
  Parameters p;
  p.alpha[0] = x[0];
  for (size_t k = 1; k < 4; ++k)
    p.alpha[k] = p.alpha[k - 1] + std::exp(x[k]);
  p.beta = VectorXd(5);
  for (size_t k = 0; k < 5; ++k)
    p.beta(static_cast<Eigen::Index>(k)) = x[4 + k];
  p.sigma = std::exp(x[9]);
  return p;
}

class LaplaceLikelihood {
 public:
  explicit LaplaceLikelihood(const RaterData& data)
      : x_(detail::video_design(data, false)), answers_(answers_by_rater(data)) {
    for (const auto& rater : answers_)
      for (const auto& a : rater)
        observations_ += a.count;
  }

  int observations() const { return observations_; }
  const MatrixXd& design() const { return x_; }

  double log_likelihood(const std::vector<double>& x) const {
    const Parameters p = unpack(x);
    const VectorXd eta = x_ * p.beta;
    double total = 0;
    for (const auto& rater : answers_)
      total += rater_term(rater, eta, p);
    return total;
  }

 private:
  /// g(b), g'(b), g''(b) for one rater.
  std::array<double, 3> terms(const std::vector<Answer>& answers, const VectorXd& eta,
                              const Parameters& p, double b) const {
    const double prec = 1.0 / (p.sigma * p.sigma);
    std::array<double, 3> g{-0.5 * b * b * prec, -b * prec, -prec};
    for (const auto& a : answers) {
      const CategoryTerms t = category_terms(p.alpha, a.category, eta(a.video) + b);
      g[0] += a.count * t.log_p;
      g[1] += a.count * t.d1;
      g[2] += a.count * t.d2;
    }
    return g;
  }

  double rater_term(const std::vector<Answer>& answers, const VectorXd& eta,
                    const Parameters& p) const {
    if (answers.empty()) return 0;
    double b = 0;
    auto g = terms(answers, eta, p, b);
    for (int iteration = 0; iteration < 100; ++iteration) {
      double step = -g[1] / g[2];
      auto next = terms(answers, eta, p, b + step);
      for (int halving = 0; halving < 30 && next[0] < g[0]; ++halving) {
        step /= 2;
        next = terms(answers, eta, p, b + step);
      }
      b += step;
      g = next;
      if (std::fabs(step) < 1e-12 * (1 + std::fabs(b))) break;
    }
    return g[0] - std::log(p.sigma) - 0.5 * std::log(-g[2]);
  }

  MatrixXd x_;
  std::vector<std::vector<Answer>> answers_;
  int observations_ = 0;
};

std::vector<double> starting_point(const RaterData& data) {
  std::array<double, 6> counts{};
  double total = 0;
  for (const auto& rater : answers_by_rater(data))
    for (const auto& a : rater) {
      counts[static_cast<size_t>(a.category)] += a.count;
      total += a.count;
    }
  std::vector<double> x(kParameters, 0.0);
  double cumulative = 0;
  std::array<double, 4> alpha{};
  for (size_t k = 0; k < 4; ++k) {
    cumulative += counts[k + 1];
    const double share = std::clamp((cumulative + 0.5) / (total + 1.0), 1e-4, 1 - 1e-4);
    alpha[k] = std::log(share / (1 - share));
  }
  x[0] = alpha[0];
  for (size_t k = 1; k < 4; ++k)
    x[k] = std::log(std::max(alpha[k] - alpha[k - 1], 0.05));
  x[9] = std::log(0.5);
  return x;
}

struct Optimum {
  std::vector<double> x;
  double log_likelihood = 0;
  int evaluations = 0;
};

Optimum maximise(const LaplaceLikelihood& likelihood, std::vector<double> x) {
  struct Context {
    const LaplaceLikelihood* likelihood;
    int evaluations = 0;
  } context{&likelihood};
  nlopt::opt opt(nlopt::LN_BOBYQA, kParameters);
  std::vector<double> lower(kParameters, -HUGE_VAL), upper(kParameters, HUGE_VAL);
  for (size_t k = 1; k < 4; ++k)
    lower[k] = -12, upper[k] = 5;  // threshold gaps between 6e-6 and 150 logits
  lower[9] = -12, upper[9] = 4;    // σ_b between 6e-6 and 55 logits
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_max_objective(
      [](const std::vector<double>& v, std::vector<double>&, void* data) {
        auto* c = static_cast<Context*>(data);
        ++c->evaluations;
        return c->likelihood->log_likelihood(v);
      },
      &context);
  opt.set_xtol_abs(1e-9);
  opt.set_ftol_abs(1e-11);
  opt.set_maxeval(40000);
  opt.set_initial_step(0.25);
  double value = 0;
  try {
    opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    value = likelihood.log_likelihood(x);
  } catch (const std::exception& e) {
    throw RuntimeError(std::string("ordinal model: optimisation failed: ") + e.what());
  }
  return {x, value, context.evaluations};
}

/// Central-difference Hessian and gradient of the log-likelihood at x.
std::pair<MatrixXd, VectorXd> derivatives(const LaplaceLikelihood& l,
                                          const std::vector<double>& x) {
  const double h = 1e-4;
  const double f0 = l.log_likelihood(x);
  MatrixXd hess(kParameters, kParameters);
  VectorXd grad(kParameters);
  auto at = [&](int i, double di, int j, double dj) {
    auto y = x;
    y[static_cast<size_t>(i)] += di;
    y[static_cast<size_t>(j)] += dj;
    return l.log_likelihood(y);
  };
  for (int i = 0; i < kParameters; ++i) {
    const double fp = at(i, h, i, 0), fm = at(i, -h, i, 0);
    grad(i) = (fp - fm) / (2 * h);
    hess(i, i) = (fp - 2 * f0 + fm) / (h * h);
    for (int j = 0; j < i; ++j) {
      const double v =
          (at(i, h, j, h) - at(i, h, j, -h) - at(i, -h, j, h) + at(i, -h, j, -h)) / (4 * h * h);
      hess(i, j) = hess(j, i) = v;
    }
  }
  return {hess, grad};
}

Coefficient wald(std::string key, double estimate, double se, double z) {
  return {std::move(key), estimate, se, estimate / se, estimate - z * se, estimate + z * se};
}

/// The standard normal p-quantile, 0 < p < 1: bisection of Φ(z) = erfc(-z / √2) / 2 to the last
/// bit (Student's t quantile with huge degrees of freedom loses digits in its continued
/// fraction).
double normal_quantile(double p) {
  double lo = -40, hi = 40;
  for (;;) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) return mid;
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
}

OrdinalFit fit_ordinal_from(const RaterData& data, const OrdinalOptions& options,
                            std::vector<double> start, bool want_errors = true) {
  if (!(options.confidence > 0 && options.confidence < 1))
    throw InputError("confidence: expected a level in (0, 1), got " +
                     format_double(options.confidence));
  detail::validate_rater_data(data, false);
  const LaplaceLikelihood likelihood(data);
  const Optimum optimum = maximise(likelihood, std::move(start));
  // LOOCV refits need only the estimates: no Hessian (standard errors stay 0 there).
  const auto [hess, grad] = want_errors
                                ? derivatives(likelihood, optimum.x)
                                : std::pair{MatrixXd(MatrixXd::Identity(kParameters, kParameters)),
                                            VectorXd(VectorXd::Zero(kParameters))};
  const MatrixXd cov = want_errors ? MatrixXd((-hess).inverse())
                                   : MatrixXd(MatrixXd::Zero(kParameters, kParameters));
  const Parameters p = unpack(optimum.x);
  OrdinalFit f;
  f.confidence = options.confidence;
  f.log_likelihood = optimum.log_likelihood;
  f.evaluations = optimum.evaluations;
  f.gradient_norm = grad.norm();
  f.observations = likelihood.observations();
  f.raters = static_cast<int>(data.raters.size());
  f.videos = static_cast<int>(data.videos.rows.size());
  const double z = normal_quantile(0.5 + options.confidence / 2.0);
  const auto keys = coefficient_keys(false);
  for (int k = 0; k < 5; ++k)
    f.coefficients.push_back(
        wald(keys[static_cast<size_t>(k)], p.beta(k), std::sqrt(cov(4 + k, 4 + k)), z));
  // α = J ψ: α_1 = ψ_1, α_k = α_{k-1} + exp(ψ_k).
  MatrixXd jac = MatrixXd::Zero(4, 4);
  for (int k = 0; k < 4; ++k) {
    jac(k, 0) = 1;
    for (int j = 1; j <= k; ++j)
      jac(k, j) = std::exp(optimum.x[static_cast<size_t>(j)]);
  }
  const MatrixXd cov_alpha = jac * cov.topLeftCorner(4, 4) * jac.transpose();
  for (int k = 0; k < 4; ++k)
    f.thresholds.push_back(wald(std::to_string(k + 1) + "|" + std::to_string(k + 2),
                                p.alpha[static_cast<size_t>(k)], std::sqrt(cov_alpha(k, k)), z));
  const double var = p.sigma * p.sigma, logistic_var = M_PI * M_PI / 3.0;
  f.rater = {"rater", f.raters, var, p.sigma, var / (var + logistic_var)};
  f.rater_sd_std_error = p.sigma * std::sqrt(cov(9, 9));
  const VectorXd eta = likelihood.design() * p.beta;
  double mean_slope = 0;
  for (Eigen::Index v = 0; v < eta.size(); ++v) {
    f.implied_d.push_back(implied_dominance(p.alpha, eta(v), p.sigma));
    const double h = 1e-5;
    mean_slope += (implied_dominance(p.alpha, eta(v) + h, p.sigma) -
                   implied_dominance(p.alpha, eta(v) - h, p.sigma)) /
                  (2 * h);
  }
  mean_slope /= static_cast<double>(eta.size());
  for (int k = 0; k < 5; ++k)
    f.implied_slopes[static_cast<size_t>(k)] = p.beta(k) * mean_slope;
  return f;
}

std::vector<double> parameters_of(const OrdinalFit& f) {
  std::vector<double> x(kParameters);
  const auto a = f.threshold_values();
  x[0] = a[0];
  for (size_t k = 1; k < 4; ++k)
    x[k] = std::log(a[k] - a[k - 1]);
  for (size_t k = 0; k < 5; ++k)
    x[4 + k] = f.coefficients[k].estimate;
  x[9] = std::log(f.rater.sd);
  return x;
}

}  // namespace

double implied_dominance(const std::array<double, 4>& alpha, double eta, double rater_sd) {
  // E[y] = 1 + Σ_k P(y > k) = 1 + Σ_k logistic(η + b - α_k); averaged over b ~ N(0, σ²) by the
  // trapezoidal rule on ±8 sd (spectrally accurate for this smooth integrand).
  constexpr int kNodes = 161;
  constexpr double kRange = 8.0;
  const double step = 2 * kRange / (kNodes - 1);
  double expected = 0, weight_sum = 0;
  for (int i = 0; i < kNodes; ++i) {
    const double u = -kRange + step * i;
    const double w = std::exp(-0.5 * u * u);
    double above = 0;
    for (double a : alpha)
      above += logistic(eta + rater_sd * u - a);
    expected += w * above;
    weight_sum += w;
  }
  return (expected / weight_sum) / 4.0;
}

OrdinalFit fit_ordinal(const RaterData& data, const OrdinalOptions& options) {
  detail::validate_rater_data(data, false);
  return fit_ordinal_from(data, options, starting_point(data));
}

RaterLoocv leave_one_video_out_ordinal(const RaterData& data, const OrdinalOptions& options) {
  const OrdinalFit full = fit_ordinal(data, options);
  const auto start = parameters_of(full);
  const MatrixXd x = detail::video_design(data, false);
  RaterLoocv out;
  for (int v = 0; v < static_cast<int>(data.videos.rows.size()); ++v) {
    const OrdinalFit f = fit_ordinal_from(without_video(data, v), options, start, false);
    double eta = 0;
    for (int k = 0; k < 5; ++k)
      eta += x(v, k) * f.coefficients[static_cast<size_t>(k)].estimate;
    const double pred = implied_dominance(f.threshold_values(), eta, f.rater.sd);
    detail::record_left_out(out, data.videos.rows[static_cast<size_t>(v)].d, pred);
  }
  detail::finish_left_out(out);
  return out;
}

}  // namespace pdm::regression
