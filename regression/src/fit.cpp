#include "pdm/regression/fit.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "pdm/common/enum_names.h"
#include "pdm/common/error.h"
#include "pdm/common/random.h"
#include "pdm/common/stats.h"
#include "pdm/common/text.h"
#include "solver.h"

namespace pdm::regression {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace detail {

std::optional<Solution> solve_least_squares(const MatrixXd& x, const VectorXd& y, double lambda,
                                            bool want_details) {
  const auto n = x.rows(), p = x.cols();
  MatrixXd a = x;
  VectorXd b = y;
  if (lambda > 0) {
    a.conservativeResize(n + p, p);
    a.bottomRows(p) = std::sqrt(lambda) * MatrixXd::Identity(p, p);
    b.conservativeResize(n + p);
    b.tail(p).setZero();
  }
  Eigen::ColPivHouseholderQR<MatrixXd> qr(a);
  qr.setThreshold(1e-10);
  Solution s;
  s.rank = static_cast<int>(qr.rank());
  if (s.rank < p) return std::nullopt;
  s.beta = qr.solve(b);
  if (!want_details) return s;
  const MatrixXd r = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const MatrixXd r_inv = r.triangularView<Eigen::Upper>().solve(MatrixXd::Identity(p, p));
  s.m = qr.colsPermutation() * r_inv;
  // X P R⁻¹ is the first n rows of the thin Q, so h_ii is the squared norm of its row i.
  const MatrixXd q1 = x * s.m;
  s.leverage = q1.rowwise().squaredNorm();
  return s;
}

Eigen::RowVectorXd design_row(const MotionParameters& p, bool intercept) {
  const auto x = normalize_motion_parameters(p);
  const int offset = intercept ? 1 : 0;
  Eigen::RowVectorXd row(5 + offset);
  if (offset) row(0) = 1.0;
  for (int k = 0; k < 5; ++k)
    row(offset + k) = x[static_cast<size_t>(k)];
  return row;
}

std::array<double, 5> motion_estimates(const std::vector<Coefficient>& coefficients) {
  std::array<double, 5> d{};
  const size_t offset = coefficients.size() - d.size();
  for (size_t k = 0; k < d.size(); ++k)
    d[k] = coefficients[offset + k].estimate;
  return d;
}

}  // namespace detail

std::vector<std::string> coefficient_keys(bool intercept) {
  std::vector<std::string> keys;
  if (intercept) keys.emplace_back("intercept");
  for (const auto& info : kMotionParameters)
    keys.emplace_back(info.key);
  return keys;
}

namespace {

constexpr EnumNames<FitForm, 3> kFormNames{{{{FitForm::no_intercept, "no_intercept"},
                                             {FitForm::intercept, "intercept"},
                                             {FitForm::ridge, "ridge"}}}};

}  // namespace

std::string_view form_name(FitForm form) {
  return kFormNames.name(form);
}

FitForm parse_form(std::string_view text) {
  return kFormNames.parse_or_throw(text, "form");
}

std::array<double, 5> FitResult::motion_coefficients() const {
  return detail::motion_estimates(coefficients);
}

double FitResult::intercept() const {
  return form == FitForm::intercept ? coefficients.front().estimate : 0.0;
}

namespace {

bool has_intercept(FitForm form) {
  return form == FitForm::intercept;
}
double ridge_lambda(const FitOptions& o) {
  return o.form == FitForm::ridge ? o.lambda : 0.0;
}

std::vector<std::string> coefficient_keys(FitForm form) {
  return regression::coefficient_keys(has_intercept(form));
}

Eigen::RowVectorXd design_row(const MotionParameters& p, FitForm form) {
  return detail::design_row(p, has_intercept(form));
}

MatrixXd design_matrix(const Dataset& data, FitForm form) {
  MatrixXd x(static_cast<Eigen::Index>(data.rows.size()), has_intercept(form) ? 6 : 5);
  for (size_t i = 0; i < data.rows.size(); ++i)
    x.row(static_cast<Eigen::Index>(i)) = design_row(data.rows[i].parameters, form);
  return x;
}

VectorXd labels(const Dataset& data) {
  VectorXd y(static_cast<Eigen::Index>(data.rows.size()));
  for (size_t i = 0; i < data.rows.size(); ++i)
    y(static_cast<Eigen::Index>(i)) = data.rows[i].d;
  return y;
}

std::string source_of(const Dataset& data) {
  return data.source.empty() ? std::string("dataset") : data.source;
}

void validate_options(const FitOptions& o) {
  if (o.form == FitForm::ridge && !(o.lambda > 0 && std::isfinite(o.lambda)))
    throw InputError("lambda: the ridge form needs a finite lambda > 0, got " +
                     format_double(o.lambda));
  if (o.form != FitForm::ridge && o.lambda != 0)
    throw InputError("lambda: only the ridge form takes a lambda (form is " +
                     std::string(form_name(o.form)) + ")");
  if (!(o.confidence > 0 && o.confidence < 1))
    throw InputError("confidence: expected a level in (0, 1), got " + format_double(o.confidence));
}

/// Refuses inputs the regression cannot honestly fit, naming the culprit.
void validate_data(const Dataset& data, FitForm form) {
  const std::string source = source_of(data);
  for (const auto& row : data.rows) {
    if (!std::isfinite(row.d))
      throw InputError(source, row.line, "d",
                       "video " + row.video + ": label is not a finite number");
    for (size_t k = 0; k < kMotionParameterCount; ++k)
      if (!std::isfinite(row.parameters[k]))
        throw InputError(source, row.line, std::string(kMotionParameters[k].key),
                         "video " + row.video + ": not a finite number");
  }
  const size_t p = coefficient_keys(form).size();
  if (data.rows.size() < p + 1)
    throw InputError(source, 0, "",
                     std::to_string(data.rows.size()) + " videos, but the " +
                         std::string(form_name(form)) + " form has " + std::to_string(p) +
                         " coefficients: need at least " + std::to_string(p + 1) + " videos");
  for (size_t k = 0; k < kMotionParameterCount; ++k) {
    const double first = data.rows.front().parameters[k];
    const bool constant =
        std::all_of(data.rows.begin(), data.rows.end(),
                    [&](const Observation& o) { return o.parameters[k] == first; });
    if (constant)
      throw InputError(source, 0, std::string(kMotionParameters[k].key),
                       "constant column (" + format_double(first) +
                           " in every video): its coefficient cannot be estimated");
  }
}

BootstrapResult summarise(BootstrapMethod method, const std::vector<std::string>& keys,
                          const std::vector<std::vector<double>>& draws, int requested,
                          double confidence) {
  BootstrapResult r;
  r.method = method;
  r.replicates = requested;
  r.used = draws.empty() ? 0 : static_cast<int>(draws.front().size());
  r.keys = keys;
  if (r.used < 2) throw RuntimeError("bootstrap: fewer than 2 replicates could be fitted");
  const double alpha = 1.0 - confidence;
  for (const auto& column : draws) {
    const auto [mean, variance] = mean_and_variance(column);
    r.mean.push_back(mean);
    r.sd.push_back(std::sqrt(variance));
    r.ci_low.push_back(quantile(column, alpha / 2.0));
    r.ci_high.push_back(quantile(column, 1.0 - alpha / 2.0));
  }
  return r;
}

/// Refits one resampled design and appends its coefficients to `draws` (column j gets beta_j);
/// a rank-deficient resample adds nothing.
void append_replicate(const MatrixXd& xb, const VectorXd& yb, double lambda,
                      std::vector<std::vector<double>>& draws) {
  const auto s = detail::solve_least_squares(xb, yb, lambda, false);
  if (!s) return;
  for (Eigen::Index j = 0; j < xb.cols(); ++j)
    draws[static_cast<size_t>(j)].push_back(s->beta(j));
}

void validate_boot(const BootstrapOptions& b) {
  if (b.replicates < 2) throw InputError("bootstrap: need at least 2 replicates");
  if (!(b.confidence > 0 && b.confidence < 1))
    throw InputError("bootstrap: confidence must be in (0, 1)");
}

}  // namespace

FitResult fit(const Dataset& data, const FitOptions& options) {
  validate_options(options);
  validate_data(data, options.form);
  const MatrixXd x = design_matrix(data, options.form);
  const VectorXd y = labels(data);
  const double lambda = ridge_lambda(options);
  auto solved = detail::solve_least_squares(x, y, lambda);
  if (!solved) {
    Eigen::ColPivHouseholderQR<MatrixXd> qr(x);
    qr.setThreshold(1e-10);
    throw InputError(source_of(data), 0, "",
                     "design is rank-deficient (rank " + std::to_string(qr.rank()) + " of " +
                         std::to_string(x.cols()) +
                         "): some normalised parameters are linear combinations of others");
  }
  const auto& s = *solved;
  FitResult r;
  r.form = options.form;
  r.lambda = lambda;
  r.confidence = options.confidence;
  r.n = static_cast<int>(x.rows());
  const VectorXd fitted = x * s.beta;
  const VectorXd resid = y - fitted;
  r.rss = resid.squaredNorm();
  r.df_model = lambda > 0 ? s.leverage.sum() : static_cast<double>(x.cols());
  r.df_residual = r.n - r.df_model;
  r.sigma = std::sqrt(r.rss / r.df_residual);
  r.r2_uncentred = 1.0 - r.rss / y.squaredNorm();
  r.r2_centred = 1.0 - r.rss / (y.array() - y.mean()).square().sum();
  const MatrixXd inv = s.m * s.m.transpose();
  const MatrixXd cov = lambda > 0 ? MatrixXd(r.sigma * r.sigma * inv * (x.transpose() * x) * inv)
                                  : MatrixXd(r.sigma * r.sigma * inv);
  const double t = student_t_quantile(0.5 + options.confidence / 2.0, r.df_residual);
  const auto keys = coefficient_keys(options.form);
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    Coefficient c;
    c.key = keys[static_cast<size_t>(j)];
    c.estimate = s.beta(j);
    c.std_error = std::sqrt(cov(j, j));
    c.t_value = c.estimate / c.std_error;
    c.ci_low = c.estimate - t * c.std_error;
    c.ci_high = c.estimate + t * c.std_error;
    r.coefficients.push_back(c);
  }
  r.fitted.assign(fitted.data(), fitted.data() + fitted.size());
  r.residuals.assign(resid.data(), resid.data() + resid.size());
  r.leverage.assign(s.leverage.data(), s.leverage.data() + s.leverage.size());
  return r;
}

LoocvResult leave_one_out(const Dataset& data, const FitOptions& options) {
  const FitResult full = fit(data, options);
  const MatrixXd x = design_matrix(data, options.form);
  const VectorXd y = labels(data);
  const auto n = x.rows();
  const double lambda = ridge_lambda(options);
  LoocvResult r;
  double abs_sum = 0, sq_sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& row = data.rows[static_cast<size_t>(i)];
    MatrixXd xi(n - 1, x.cols());
    VectorXd yi(n - 1);
    xi << x.topRows(i), x.bottomRows(n - 1 - i);
    yi << y.head(i), y.tail(n - 1 - i);
    auto s = detail::solve_least_squares(xi, yi, lambda, false);
    if (!s)
      throw InputError(source_of(data), row.line, "video",
                       "leaving out video " + row.video +
                           " makes the design rank-deficient: LOOCV needs every video to be "
                           "replaceable by the others");
    const double pred = x.row(i).dot(s->beta);
    const double h = full.leverage[static_cast<size_t>(i)];
    const double e = full.residuals[static_cast<size_t>(i)];
    const double shortcut = y(i) - e / (1.0 - h);
    r.predicted.push_back(pred);
    r.predicted_shortcut.push_back(shortcut);
    r.abs_error.push_back(std::fabs(y(i) - pred));
    r.max_shortcut_difference = std::max(r.max_shortcut_difference, std::fabs(pred - shortcut));
    abs_sum += std::fabs(y(i) - pred);
    sq_sum += (y(i) - pred) * (y(i) - pred);
  }
  r.mae = abs_sum / static_cast<double>(n);
  r.rmse = std::sqrt(sq_sum / static_cast<double>(n));
  return r;
}

BootstrapResult bootstrap_videos(const Dataset& data, const FitOptions& options,
                                 const BootstrapOptions& boot) {
  validate_boot(boot);
  (void)fit(data, options);  // validates the full data set
  const MatrixXd x = design_matrix(data, options.form);
  const VectorXd y = labels(data);
  const auto n = x.rows();
  const double lambda = ridge_lambda(options);
  std::vector<std::vector<double>> draws(static_cast<size_t>(x.cols()));
  for (int b = 0; b < boot.replicates; ++b) {
    Rng rng(stream_seed(boot.seed, 0x766964656f73ULL, static_cast<uint64_t>(b)));
    MatrixXd xb(n, x.cols());
    VectorXd yb(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto j = static_cast<Eigen::Index>(rng.below(static_cast<uint64_t>(n)));
      xb.row(i) = x.row(j);
      yb(i) = y(j);
    }
    append_replicate(xb, yb, lambda, draws);
  }
  return summarise(BootstrapMethod::videos, coefficient_keys(options.form), draws, boot.replicates,
                   boot.confidence);
}

BootstrapResult bootstrap_raters(const Dataset& data, std::span<const Rating> ratings,
                                 const FitOptions& options, const BootstrapOptions& boot) {
  validate_boot(boot);
  (void)fit(data, options);
  std::map<std::string, Eigen::Index> video_index;
  for (size_t i = 0; i < data.rows.size(); ++i)
    video_index.emplace(data.rows[i].video, static_cast<Eigen::Index>(i));
  struct Answer {
    Eigen::Index video;
    int item;
    int value;
  };
  std::map<std::string, std::vector<Answer>> by_participant;
  for (const auto& r : ratings) {
    auto it = video_index.find(r.video);
    if (it == video_index.end())
      throw InputError("ratings: video '" + r.video + "' (participant " + r.participant +
                       ") is not in the labels file " + source_of(data));
    by_participant[r.participant].push_back({it->second, static_cast<int>(r.item), r.value});
  }
  if (by_participant.size() < 2) throw InputError("ratings: need at least 2 participants");
  std::vector<const std::vector<Answer>*> clusters;
  for (const auto& [id, answers] : by_participant)
    clusters.push_back(&answers);

  const MatrixXd x = design_matrix(data, options.form);
  const auto n = x.rows();
  const double lambda = ridge_lambda(options);
  std::vector<std::vector<double>> draws(static_cast<size_t>(x.cols()));
  MatrixXd sums(n, 4), counts(n, 4);
  for (int b = 0; b < boot.replicates; ++b) {
    Rng rng(stream_seed(boot.seed, 0x726174657273ULL, static_cast<uint64_t>(b)));
    sums.setZero();
    counts.setZero();
    for (size_t c = 0; c < clusters.size(); ++c)
      for (const auto& a : *clusters[rng.below(clusters.size())]) {
        sums(a.video, a.item) += a.value;
        counts(a.video, a.item) += 1;
      }
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < n; ++i)
      if ((counts.row(i).array() > 0).all()) rows.push_back(i);
    const auto m = static_cast<Eigen::Index>(rows.size());
    if (m < x.cols() + 1) continue;
    MatrixXd xb(m, x.cols());
    VectorXd yb(m);
    for (Eigen::Index k = 0; k < m; ++k) {
      const auto i = rows[static_cast<size_t>(k)];
      const auto mean = (sums.row(i).array() / counts.row(i).array()).eval();
      xb.row(k) = x.row(i);
      yb(k) = dominance_label(mean(0), mean(1), mean(2), mean(3));
    }
    append_replicate(xb, yb, lambda, draws);
  }
  return summarise(BootstrapMethod::raters, coefficient_keys(options.form), draws, boot.replicates,
                   boot.confidence);
}

std::vector<ScenarioFit> fit_per_scenario(const Dataset& data, const FitOptions& options) {
  std::map<std::string, Dataset> groups;
  for (const auto& row : data.rows) {
    auto& g = groups[row.scenario];
    g.source = source_of(data) + " [scenario " + row.scenario + "]";
    g.rows.push_back(row);
  }
  std::vector<ScenarioFit> out;
  for (const auto& [scenario, group] : groups)
    out.push_back({scenario, fit(group, options)});
  return out;
}

}  // namespace pdm::regression
