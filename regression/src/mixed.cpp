// The linear mixed model d_rv = x_v · β + a_r + w_v + ε by profiled REML (docs/model.md
// "Linear mixed model"), in the formulation of lme4 (Bates et al. 2015, "Fitting Linear
// Mixed-Effects Models Using lme4", section 3): with relative covariance factor
// Λ = diag(θ_r I_R, θ_v I_V) the penalised normal equations of (u, β) are
//   [Λ'Z'ZΛ + I  Λ'Z'X] [u]   [Λ'Z'y]
//   [X'ZΛ        X'X  ] [β] = [X'y  ],
// and with r² the penalised residual sum of squares at their solution the REML criterion is
//   log det(whole matrix) + (n - p) (1 + log(2π r² / (n - p))),
// a function of θ only. Its Cholesky factor is sparse (a rater meets 6 videos), so every
// evaluation is one sparse LDLᵀ factorisation with a fixed fill-reducing ordering.
#include "pdm/regression/mixed.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlopt.hpp>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "rater_models_internal.h"
#include "solver.h"

namespace pdm::regression {

using Eigen::MatrixXd;
using Eigen::VectorXd;

RaterData join_ratings(const Dataset& videos, std::span<const Rating> ratings) {
  std::map<std::string, int> video_index;
  for (size_t i = 0; i < videos.rows.size(); ++i)
    video_index.emplace(videos.rows[i].video, static_cast<int>(i));
  std::map<std::pair<std::string, int>, std::pair<std::array<int, 4>, int>> answers;
  for (const auto& r : ratings) {
    auto it = video_index.find(r.video);
    if (it == video_index.end())
      throw InputError("ratings: video '" + r.video + "' (participant " + r.participant +
                       ") is not among the labelled videos of " + videos.source);
    auto& [items, seen] = answers[{r.participant, it->second}];
    const int bit = 1 << static_cast<int>(r.item);
    if (seen & bit)
      throw InputError("ratings: participant " + r.participant + " answered '" +
                       std::string(kItemKeys[static_cast<size_t>(r.item)]) + "' of video " +
                       r.video + " twice");
    seen |= bit;
    items[static_cast<size_t>(r.item)] = r.value;
  }
  RaterData out;
  out.videos = videos;
  std::map<std::string, int> rater_index;
  for (const auto& [key, value] : answers) {
    if (value.second != 0xF) continue;
    auto [it, fresh] = rater_index.emplace(key.first, static_cast<int>(out.raters.size()));
    if (fresh) out.raters.push_back(key.first);
    const auto& v = value.first;
    out.cells.push_back({it->second, key.second, v, dominance_label(v[0], v[1], v[2], v[3])});
  }
  return out;
}

RaterData without_video(const RaterData& data, int video) {
  RaterData out;
  out.videos.source = data.videos.source;
  for (size_t i = 0; i < data.videos.rows.size(); ++i)
    if (static_cast<int>(i) != video) out.videos.rows.push_back(data.videos.rows[i]);
  out.raters = data.raters;
  for (const auto& c : data.cells) {
    if (c.video == video) continue;
    auto copy = c;
    if (copy.video > video) --copy.video;
    out.cells.push_back(copy);
  }
  return out;
}

std::array<double, 5> MixedFit::motion_coefficients() const {
  return detail::motion_estimates(coefficients);
}

double MixedFit::intercept_value() const {
  return intercept ? coefficients.front().estimate : 0.0;
}

namespace detail {

void validate_rater_data(const RaterData& data, bool intercept) {
  // The OLS fit of the labels refuses what no model of these videos can estimate (non-finite
  // values, constant or collinear parameter columns, too few videos) with the same messages.
  FitOptions o;
  o.form = intercept ? FitForm::intercept : FitForm::no_intercept;
  (void)fit(data.videos, o);
  if (data.raters.size() < 2)
    throw InputError(data.videos.source, 0, "ratings",
                     "need the answers of at least 2 raters for a rater-aware model, got " +
                         std::to_string(data.raters.size()));
}

MatrixXd video_design(const RaterData& data, bool intercept) {
  MatrixXd x(static_cast<Eigen::Index>(data.videos.rows.size()), intercept ? 6 : 5);
  for (size_t i = 0; i < data.videos.rows.size(); ++i)
    x.row(static_cast<Eigen::Index>(i)) = design_row(data.videos.rows[i].parameters, intercept);
  return x;
}

}  // namespace detail

namespace {

/// The REML criterion as a function of log θ, with everything that does not depend on θ
/// computed once.
class RemlProblem {
 public:
  RemlProblem(const RaterData& data, bool intercept)
      : raters_(static_cast<int>(data.raters.size())),
        videos_(static_cast<int>(data.videos.rows.size())),
        xv_(detail::video_design(data, intercept)),
        p_(static_cast<int>(xv_.cols())),
        n_(static_cast<int>(data.cells.size())) {
    count_r_ = VectorXd::Zero(raters_);
    count_v_ = VectorXd::Zero(videos_);
    zty_r_ = VectorXd::Zero(raters_);
    zty_v_ = VectorXd::Zero(videos_);
    ztx_r_ = MatrixXd::Zero(raters_, p_);
    xtx_ = MatrixXd::Zero(p_, p_);
    xty_ = VectorXd::Zero(p_);
    for (const auto& c : data.cells) {
      const auto x = xv_.row(c.video);
      count_r_(c.rater) += 1;
      count_v_(c.video) += 1;
      zty_r_(c.rater) += c.d;
      zty_v_(c.video) += c.d;
      ztx_r_.row(c.rater) += x;
      xtx_ += x.transpose() * x;
      xty_ += c.d * x.transpose();
      yty_ += c.d * c.d;
      pairs_.push_back({c.rater, c.video});
    }
    analyse();
  }

  int fixed_effects() const { return p_; }
  int observations() const { return n_; }
  int unknowns() const { return raters_ + videos_ + p_; }

  /// REML criterion at log θ = (log θ_rater, log θ_video).
  double criterion(double log_theta_r, double log_theta_v) {
    factorise(std::exp(log_theta_r), std::exp(log_theta_v));
    double logdet = 0;
    for (Eigen::Index i = 0; i < ldlt_.vectorD().size(); ++i)
      logdet += std::log(ldlt_.vectorD()(i));
    const double df = n_ - p_;
    return logdet + df * (1.0 + std::log(2.0 * M_PI * r2_ / df));
  }

  /// After criterion(): the solution (u, β), r² and the β block of the inverse matrix.
  const VectorXd& solution() const { return solution_; }
  double penalised_rss() const { return r2_; }
  MatrixXd beta_inverse_block() {
    const int q = raters_ + videos_;
    MatrixXd block(p_, p_);
    for (int j = 0; j < p_; ++j) {
      VectorXd e = VectorXd::Zero(q + p_);
      e(q + j) = 1.0;
      block.col(j) = ldlt_.solve(e).tail(p_);
    }
    return block;
  }
  double theta_r() const { return theta_r_; }
  double theta_v() const { return theta_v_; }
  int raters() const { return raters_; }
  int videos() const { return videos_; }

 private:
  Eigen::SparseMatrix<double> matrix(double tr, double tv) const {
    const int q = raters_ + videos_;
    std::vector<Eigen::Triplet<double>> t;
    const size_t qs = static_cast<size_t>(q), ps = static_cast<size_t>(p_);
    t.reserve(qs + 2 * pairs_.size() + 2 * qs * ps + ps * ps);
    for (int r = 0; r < raters_; ++r)
      t.emplace_back(r, r, tr * tr * count_r_(r) + 1.0);
    for (int v = 0; v < videos_; ++v)
      t.emplace_back(raters_ + v, raters_ + v, tv * tv * count_v_(v) + 1.0);
    for (const auto& [r, v] : pairs_) {  // duplicates are summed by setFromTriplets
      t.emplace_back(r, raters_ + v, tr * tv);
      t.emplace_back(raters_ + v, r, tr * tv);
    }
    for (int j = 0; j < p_; ++j) {
      for (int r = 0; r < raters_; ++r)
        if (count_r_(r) > 0) {
          t.emplace_back(r, q + j, tr * ztx_r_(r, j));
          t.emplace_back(q + j, r, tr * ztx_r_(r, j));
        }
      for (int v = 0; v < videos_; ++v) {
        t.emplace_back(raters_ + v, q + j, tv * count_v_(v) * xv_(v, j));
        t.emplace_back(q + j, raters_ + v, tv * count_v_(v) * xv_(v, j));
      }
      for (int k = 0; k < p_; ++k)
        t.emplace_back(q + j, q + k, xtx_(j, k));
    }
    Eigen::SparseMatrix<double> m(q + p_, q + p_);
    m.setFromTriplets(t.begin(), t.end());
    return m;
  }

  void analyse() { ldlt_.analyzePattern(matrix(1.0, 1.0)); }

  void factorise(double tr, double tv) {
    theta_r_ = tr;
    theta_v_ = tv;
    ldlt_.factorize(matrix(tr, tv));
    if (ldlt_.info() != Eigen::Success)
      throw RuntimeError("mixed model: the penalised normal equations are not positive definite");
    VectorXd rhs(raters_ + videos_ + p_);
    rhs << tr * zty_r_, tv * zty_v_, xty_;
    solution_ = ldlt_.solve(rhs);
    r2_ = yty_ - solution_.dot(rhs);
  }

  int raters_, videos_;
  MatrixXd xv_;
  int p_, n_;
  VectorXd count_r_, count_v_, zty_r_, zty_v_, xty_;
  MatrixXd ztx_r_, xtx_;
  double yty_ = 0;
  std::vector<std::pair<int, int>> pairs_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
  VectorXd solution_;
  double r2_ = 0, theta_r_ = 1, theta_v_ = 1;
};

constexpr double kLogThetaMin = -12.0, kLogThetaMax = 6.0;

struct RemlOptimum {
  std::array<double, 2> log_theta{};
  double criterion = 0;
  int evaluations = 0;
};

RemlOptimum minimise_reml(RemlProblem& problem, std::array<double, 2> start) {
  struct Context {
    RemlProblem* problem;
    int evaluations = 0;
  } context{&problem};
  nlopt::opt opt(nlopt::LN_BOBYQA, 2);
  opt.set_lower_bounds({kLogThetaMin, kLogThetaMin});
  opt.set_upper_bounds({kLogThetaMax, kLogThetaMax});
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) {
        auto* c = static_cast<Context*>(data);
        ++c->evaluations;
        return c->problem->criterion(x[0], x[1]);
      },
      &context);
  opt.set_xtol_abs(1e-10);
  opt.set_ftol_abs(1e-13);
  opt.set_maxeval(5000);
  opt.set_initial_step(0.5);
  std::vector<double> x{std::clamp(start[0], kLogThetaMin, kLogThetaMax),
                        std::clamp(start[1], kLogThetaMin, kLogThetaMax)};
  double value = 0;
  try {
    opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    // BOBYQA stops here when the criterion no longer changes in the last digits: x is the
    // best point found, which the gradient check below judges.
    value = problem.criterion(x[0], x[1]);
  } catch (const std::exception& e) {
    throw RuntimeError(std::string("mixed model: REML optimisation failed: ") + e.what());
  }
  return {{x[0], x[1]}, value, context.evaluations};
}

/// Central-difference gradient of the criterion over log θ (a convergence check); components at
/// an active bound are left out.
double gradient_norm(RemlProblem& problem, const std::array<double, 2>& at) {
  const double h = 1e-5;
  double sum = 0;
  for (int k = 0; k < 2; ++k) {
    if (at[static_cast<size_t>(k)] <= kLogThetaMin + 1e-6) continue;
    auto plus = at, minus = at;
    plus[static_cast<size_t>(k)] += h;
    minus[static_cast<size_t>(k)] -= h;
    const double g =
        (problem.criterion(plus[0], plus[1]) - problem.criterion(minus[0], minus[1])) / (2 * h);
    sum += g * g;
  }
  return std::sqrt(sum);
}

}  // namespace

namespace detail {

MixedFit fit_mixed_from(const RaterData& data, const MixedOptions& options,
                        std::array<double, 2> start) {
  if (!(options.confidence > 0 && options.confidence < 1))
    throw InputError("confidence: expected a level in (0, 1), got " +
                     format_double(options.confidence));
  validate_rater_data(data, options.intercept);
  RemlProblem problem(data, options.intercept);
  const RemlOptimum optimum = minimise_reml(problem, start);
  MixedFit f;
  f.gradient_norm = gradient_norm(problem, optimum.log_theta);
  f.reml_criterion = problem.criterion(optimum.log_theta[0], optimum.log_theta[1]);
  f.evaluations = optimum.evaluations;
  f.intercept = options.intercept;
  f.confidence = options.confidence;
  f.observations = problem.observations();
  f.raters = problem.raters();
  f.videos = problem.videos();
  const int p = problem.fixed_effects();
  const double sigma2 = problem.penalised_rss() / (f.observations - p);
  const VectorXd beta = problem.solution().tail(p);
  const MatrixXd cov = sigma2 * problem.beta_inverse_block();
  f.df = f.videos - p;
  const double t = student_t_quantile(0.5 + options.confidence / 2.0, f.df);
  const auto keys = coefficient_keys(options.intercept);
  for (int j = 0; j < p; ++j) {
    Coefficient c;
    c.key = keys[static_cast<size_t>(j)];
    c.estimate = beta(j);
    c.std_error = std::sqrt(cov(j, j));
    c.t_value = c.estimate / c.std_error;
    c.ci_low = c.estimate - t * c.std_error;
    c.ci_high = c.estimate + t * c.std_error;
    f.coefficients.push_back(c);
  }
  const double var_r = sigma2 * problem.theta_r() * problem.theta_r();
  const double var_v = sigma2 * problem.theta_v() * problem.theta_v();
  const double total = var_r + var_v + sigma2;
  f.variances = {{"rater", f.raters, var_r, std::sqrt(var_r), var_r / total},
                 {"video", f.videos, var_v, std::sqrt(var_v), var_v / total},
                 {"residual", f.observations, sigma2, std::sqrt(sigma2), sigma2 / total}};
  const VectorXd& u = problem.solution();
  for (int v = 0; v < f.videos; ++v)
    f.video_effects.push_back(problem.theta_v() * u(f.raters + v));
  return f;
}

}  // namespace detail

MixedFit fit_mixed(const RaterData& data, const MixedOptions& options) {
  return detail::fit_mixed_from(data, options, {0.0, 0.0});
}

RaterLoocv leave_one_video_out_mixed(const RaterData& data, const MixedOptions& options) {
  const MixedFit full = fit_mixed(data, options);
  const std::array<double, 2> start{std::log(full.variances[0].sd / full.variances[2].sd),
                                    std::log(full.variances[1].sd / full.variances[2].sd)};
  const MatrixXd x = detail::video_design(data, options.intercept);
  RaterLoocv out;
  for (int v = 0; v < static_cast<int>(data.videos.rows.size()); ++v) {
    const MixedFit f = detail::fit_mixed_from(without_video(data, v), options, start);
    double pred = 0;
    for (Eigen::Index j = 0; j < x.cols(); ++j)
      pred += x(v, j) * f.coefficients[static_cast<size_t>(j)].estimate;
    detail::record_left_out(out, data.videos.rows[static_cast<size_t>(v)].d, pred);
  }
  detail::finish_left_out(out);
  return out;
}

namespace detail {

void record_left_out(RaterLoocv& out, double observed, double predicted) {
  out.predicted.push_back(predicted);
  out.abs_error.push_back(std::fabs(observed - predicted));
}

void finish_left_out(RaterLoocv& out) {
  double abs_sum = 0, sq_sum = 0;
  for (const double err : out.abs_error) {
    abs_sum += err;
    sq_sum += err * err;
  }
  const auto n = static_cast<double>(out.abs_error.size());
  out.mae = abs_sum / n;
  out.rmse = std::sqrt(sq_sum / n);
}

}  // namespace detail

}  // namespace pdm::regression
