#pragma once
// Multiple linear regression of the dominance label d on the normalised motion parameters x
// (docs/model.md §1-§2). The paper's form has no intercept; an intercept and a ridge penalty are
// explicit options, never silent replacements. Solved by column-pivoting Householder QR.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/regression/dataset.h"

namespace pdm::regression {

enum class FitForm {
  no_intercept,  ///< d = D · x (the paper's form)
  intercept,     ///< d = b0 + D · x
  ridge,         ///< d = D · x, minimising |d - X D|² + lambda |D|²
};
std::string_view form_name(FitForm form);
/// Parses "no_intercept" | "intercept" | "ridge"; throws InputError otherwise.
FitForm parse_form(std::string_view text);

/// The coefficient names in design-row order: "intercept" first when `intercept`, then the five
/// motion parameter keys.
std::vector<std::string> coefficient_keys(bool intercept);

struct FitOptions {
  FitForm form = FitForm::no_intercept;
  double lambda = 0;         ///< ridge penalty (form ridge only; must be > 0 there)
  double confidence = 0.95;  ///< level of the t-based confidence intervals
};

struct Coefficient {
  std::string key;  ///< "intercept" or a motion parameter key
  double estimate = 0;
  double std_error = 0;  ///< ridge: sandwich σ² (X'X+λI)⁻¹X'X(X'X+λI)⁻¹, conditional on λ
  double t_value = 0;
  double ci_low = 0;  ///< estimate ± t_{df, (1+confidence)/2} · std_error
  double ci_high = 0;
};

struct FitResult {
  FitForm form = FitForm::no_intercept;
  double lambda = 0;
  double confidence = 0.95;
  std::vector<Coefficient> coefficients;  ///< intercept first when present, then the 5 keys
  int n = 0;                              ///< videos
  double df_model = 0;                    ///< p, or trace(H) for ridge
  double df_residual = 0;                 ///< n - df_model
  double rss = 0;
  double sigma = 0;  ///< sqrt(rss / df_residual)
  /// 1 - RSS / Σ d_i²: the R² that matches a model without intercept (reported for every form).
  double r2_uncentred = 0;
  /// 1 - RSS / Σ (d_i - mean d)²: the usual R² (the one to read for the intercept form).
  double r2_centred = 0;
  std::vector<double> fitted;
  std::vector<double> residuals;
  std::vector<double> leverage;  ///< diagonal of the hat matrix (ridge: X(X'X+λI)⁻¹X')

  /// The five motion coefficients D in the paper's parameter order (docs/study-design.md).
  std::array<double, 5> motion_coefficients() const;
  double intercept() const;  ///< 0 unless form is intercept
};

/// Fits `data`. Refuses (InputError naming source, line and field) NaN or infinite values, fewer
/// videos than coefficients + 1, a constant parameter column, a rank-deficient design, and a
/// non-positive lambda for ridge.
FitResult fit(const Dataset& data, const FitOptions& options);

struct LoocvResult {
  std::vector<double> predicted;           ///< d̂_i^(-i) by actually refitting without video i
  std::vector<double> predicted_shortcut;  ///< d_i - e_i / (1 - h_ii) from the full fit
  std::vector<double> abs_error;           ///< |d_i - d̂_i^(-i)|
  double mae = 0;
  double rmse = 0;
  double max_shortcut_difference = 0;  ///< max_i |refit - shortcut| (≈ 1e-15 expected)
};

/// Leave-one-out cross-validation of the paper's error (docs/model.md §2).
LoocvResult leave_one_out(const Dataset& data, const FitOptions& options);

enum class BootstrapMethod {
  videos,  ///< resample the videos (rows) with replacement
  raters,  ///< cluster bootstrap: resample participants with replacement, recompute labels
};

struct BootstrapOptions {
  int replicates = 1000;
  std::uint64_t seed = 1;
  double confidence = 0.95;  ///< percentile interval level
};

struct BootstrapResult {
  BootstrapMethod method = BootstrapMethod::videos;
  int replicates = 0;  ///< requested
  int used = 0;        ///< replicates whose fit succeeded (the others were rank-deficient)
  std::vector<std::string> keys;
  std::vector<double> mean, sd, ci_low, ci_high;  ///< per coefficient, same order as the fit
};

/// Percentile bootstrap CIs over videos. Same seed => same result.
BootstrapResult bootstrap_videos(const Dataset& data, const FitOptions& options,
                                 const BootstrapOptions& boot);
/// Percentile bootstrap CIs resampling participants (clusters of ratings) with replacement and
/// recomputing every video's label from the resampled ratings; the parameters stay fixed.
/// Videos that get no ratings in a replicate are left out of that replicate's fit.
BootstrapResult bootstrap_raters(const Dataset& data, std::span<const Rating> ratings,
                                 const FitOptions& options, const BootstrapOptions& boot);

/// Per-scenario fits (an explicit option): one fit per scenario in sorted scenario order.
struct ScenarioFit {
  std::string scenario;
  FitResult fit;
};
std::vector<ScenarioFit> fit_per_scenario(const Dataset& data, const FitOptions& options);

/// Two-sided Student-t quantile: the t with P(T <= t) = p for `df` degrees of freedom.
double student_t_quantile(double p, double df);

}  // namespace pdm::regression
