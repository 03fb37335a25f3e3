#pragma once
// Cumulative link mixed model of the raw Likert answers (docs/model.md "Ordinal model"): every
// answer y (1..5, Submissive and Withdrawn reversed as 6 - y so that 5 is always the dominant
// end) of rater r to video v is modelled as
//   P(y <= k) = logistic(α_k - x_v · β - b_r),   b_r ~ N(0, σ_b²),   k = 1..4,
// four thresholds shared by the items, no intercept (the thresholds carry it), fitted by maximum
// likelihood with the Laplace approximation of the integral over each rater's b_r.
#include <array>
#include <span>
#include <vector>

#include "pdm/regression/mixed.h"

namespace pdm::regression {

struct OrdinalOptions {
  double confidence = 0.95;  ///< level of the Wald (normal) intervals
};

struct OrdinalFit {
  double confidence = 0.95;
  std::vector<Coefficient> coefficients;  ///< β on the latent (logit) scale, the 5 keys
  std::vector<Coefficient> thresholds;    ///< α_1..α_4, keys "1|2" .. "4|5"
  VarianceComponent rater;  ///< σ_b² on the latent scale; share = σ_b² / (σ_b² + π²/3)
  double rater_sd_std_error = 0;
  double log_likelihood = 0;  ///< Laplace approximation at the optimum
  int observations = 0, raters = 0, videos = 0;
  int evaluations = 0;       ///< likelihood evaluations of the optimiser
  double gradient_norm = 0;  ///< |∇ log-likelihood| over the optimiser's parameters (FD)
  /// Average slope of the implied dominance per normalised unit, the paper's D scale:
  /// β_k · mean over videos of ∂d/∂η.
  std::array<double, 5> implied_slopes{};
  std::vector<double> implied_d;  ///< implied dominance of every video (data.videos order)
  std::array<double, 5> motion_coefficients() const;
  std::array<double, 4> threshold_values() const;
};

/// Fits the CLMM: NLopt BOBYQA over (α_1, log of the threshold gaps, β, log σ_b); each
/// evaluation finds every rater's conditional mode of b_r by a 1-D Newton iteration. Standard
/// errors from a central-difference Hessian of the Laplace log-likelihood. Throws InputError on
/// data the model cannot fit (see join_ratings, fit_mixed), RuntimeError if the optimiser fails.
OrdinalFit fit_ordinal(const RaterData& data, const OrdinalOptions& options);

/// The implied dominance on the paper's 0..1 scale of a video with linear predictor η:
/// (E[y] - 1) / 4 with E[y] averaged over the rater effect b ~ N(0, σ_b²) — what the label
/// formula gives in expectation over raters (all four items have the same thresholds).
double implied_dominance(const std::array<double, 4>& thresholds, double eta, double rater_sd);

/// A model file for the CLMM (kind ordinal; `loocv` may be null).
Model model_from_ordinal(const OrdinalFit& fit, const RaterData& data, const RaterLoocv* loocv);

/// Leave-one-video-out: each video's label predicted by the implied dominance of the CLMM
/// refitted without that video's answers.
RaterLoocv leave_one_video_out_ordinal(const RaterData& data, const OrdinalOptions& options);

}  // namespace pdm::regression
