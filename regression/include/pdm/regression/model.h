#pragma once
// PDM model files (JSON, format "pdmkit-pdm-model", docs/model.md): the coefficients by
// parameter key, the form, the normalisation, the fitted data's hash and fit statistics.
// The paper's model is built in under the name "paper".
#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/common/motion_parameters.h"
#include "pdm/regression/fit.h"

namespace pdm::regression {

inline constexpr std::string_view kModelFormat = "pdmkit-pdm-model";
inline constexpr int kModelFormatVersion = 1;

struct FitStatistics {
  double rss = 0;
  double sigma = 0;
  double r2_uncentred = 0;
  double r2_centred = 0;
  double df_residual = 0;
};

/// Coefficients of one fit (the pooled one, or one scenario's).
struct ModelCoefficients {
  std::array<double, 5> d{};  ///< D in the paper's parameter order (docs/study-design.md)
  double intercept = 0;
};

/// Which model the coefficients belong to (`pdm fit --model`).
enum class ModelKind {
  ols,      ///< the paper's least squares on the labels (form: no_intercept|intercept|ridge)
  mixed,    ///< the LMM of per-rater dominance: fixed effects only (form no_intercept|intercept)
  ordinal,  ///< the CLMM of the answers: latent-scale β, thresholds, rater sd
};
std::string_view model_kind_name(ModelKind kind);  ///< "ols" | "mixed" | "ordinal"
/// Parses "ols" | "mixed" | "ordinal"; throws InputError otherwise.
ModelKind parse_model_kind(std::string_view text);

/// The LMM's variance components (sd, dominance units).
struct MixedComponents {
  double rater_sd = 0, video_sd = 0, residual_sd = 0;
};

/// The CLMM's threshold and rater-effect parameters (latent logit scale).
struct OrdinalParameters {
  std::array<double, 4> thresholds{};
  double rater_sd = 0;
};

struct Model {
  std::string name;  ///< "paper" for the built-in one; otherwise free text
  ModelKind kind = ModelKind::ols;
  FitForm form = FitForm::no_intercept;  ///< ordinal: no_intercept (the thresholds carry it)
  double lambda = 0;
  ModelCoefficients coefficients;
  MotionParameters defaults = default_motion_parameters();
  MotionParameters half_ranges{};  ///< filled from the table by default
  std::string data_sha256;         ///< empty when unknown (the paper's model)
  int n = 0;                       ///< videos fitted
  std::optional<FitStatistics> statistics;
  std::optional<double> loocv_mae;
  std::optional<double> loocv_rmse;
  std::map<std::string, ModelCoefficients> per_scenario;  ///< only with --per-scenario
  std::optional<MixedComponents> mixed;                   ///< kind mixed
  std::optional<OrdinalParameters> ordinal;               ///< kind ordinal
  std::string tool_version;
  std::string source;  ///< where it was loaded from (not written)

  Model();
  /// x_k = (P_k - default_k) / half_range_k with this model's normalisation.
  MotionParameters normalise(const MotionParameters& p) const;
  /// Raw d = b0 + D · x (not clamped). `scenario` selects a per-scenario fit when present.
  /// Ordinal models give the implied dominance of η = D · x (in 0..1 by construction).
  double predict(const MotionParameters& p, std::string_view scenario = {}) const;
};

/// Builds a model from a fit (and optional LOOCV / per-scenario fits).
Model model_from_fit(const FitResult& fit, const Dataset& data, const LoocvResult* loocv,
                     std::span<const ScenarioFit> per_scenario = {});

/// The JSON `form` of a model: the OLS forms as they are, "mixed_no_intercept",
/// "mixed_intercept", "ordinal_logit".
std::string model_form_text(const Model& model);

/// Serialises with a fixed key order and shortest round-trip floats (byte-stable).
std::string model_to_json(const Model& model);
/// Parses and validates; throws InputError naming `source` and the field on any problem,
/// including another format or format_version.
Model model_from_json(std::string_view text, std::string_view source);
/// "paper" (built in) or a path to a model file.
Model load_model(const std::string& name_or_path);
/// The built-in paper model: D = (0.01, -0.07, -0.41, 0.05, 0.14), LOOCV MAE 0.15, n = 48.
Model paper_model();

/// d clamped to [0, 1], for uses that need a [0, 1] quantity (e.g. the synthetic panel's truth).
double clamp_dominance(double d);

/// A prediction with what a reader needs to trust it.
struct Prediction {
  MotionParameters parameters{};
  MotionParameters x{};                    ///< normalised with the model's normalisation
  double d = 0;                            ///< raw D · x (+ intercept), never clamped
  bool outside_unit = false;               ///< d < 0 or d > 1
  std::vector<std::string> outside_range;  ///< keys outside the study's min..max
};
Prediction predict(const Model& model, const MotionParameters& p, std::string_view scenario = {});

/// "neighbor_dist=20,radius=1.1": the parameter keys of docs/formats.md; unnamed keys keep the
/// model's defaults. Throws InputError naming the key or value.
MotionParameters parse_parameter_assignments(std::string_view text, const Model& model);
/// "a,b,c,d,e": the five values in the paper's parameter order (docs/study-design.md).
MotionParameters parse_parameter_list(std::string_view text);

/// A human-readable summary (form, D, normalisation, data, statistics), several lines.
std::string describe_model(const Model& model);

}  // namespace pdm::regression
