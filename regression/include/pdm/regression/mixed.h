#pragma once
// Rater-aware models of the perception study (docs/model.md "Rater-aware models"):
//  - a linear mixed model (LMM) of each rater's own dominance d_rv (the label formula on one
//    rater's four answers to one video) with the five normalised parameters as fixed effects and
//    random intercepts for raters and videos, fitted by REML;
//  - a cumulative link mixed model (CLMM, pdm/regression/ordinal.h) of the raw Likert answers.
// Both start from the same join of the answers with the videos' parameters (RaterData).
#include <span>
#include <string>
#include <vector>

#include "pdm/regression/dataset.h"
#include "pdm/regression/fit.h"
#include "pdm/regression/model.h"

namespace pdm::regression {

/// The answers joined with the videos: raters and videos numbered from 0 (videos in the order of
/// the labels file, raters in sorted id order).
struct RaterData {
  Dataset videos;                   ///< one row per video (its parameters and its label d)
  std::vector<std::string> raters;  ///< participant ids
  struct Cell {                     ///< one rater's four answers to one video
    int rater = 0;
    int video = 0;
    std::array<int, 4> items{};  ///< by Item, 1..5 as answered
    double d = 0;                ///< dominance_label of the four answers
  };
  std::vector<Cell> cells;  ///< sorted by (rater, video)
};

/// Joins `ratings` (long form) with `videos`. Cells without all four items are left out; a
/// rating of a video not in `videos`, or a rater answering an item of a video twice, is an
/// InputError naming the participant and video.
RaterData join_ratings(const Dataset& videos, std::span<const Rating> ratings);

struct MixedOptions {
  bool intercept = false;    ///< d = b0 + D · x instead of the paper's d = D · x
  double confidence = 0.95;  ///< level of the Wald intervals (t, videos - p degrees of freedom)
};

/// A variance component of the LMM (or the CLMM's rater effect, on the latent scale).
struct VarianceComponent {
  std::string group;  ///< "rater", "video", "residual"
  int levels = 0;     ///< raters or videos; observations for the residual
  double variance = 0;
  double sd = 0;
  double share = 0;  ///< variance / total variance of the model
};

struct MixedFit {
  bool intercept = false;
  double confidence = 0.95;
  std::vector<Coefficient> coefficients;     ///< intercept first when present, then the 5 keys
  std::vector<VarianceComponent> variances;  ///< rater, video, residual
  int observations = 0, raters = 0, videos = 0;
  double df = 0;              ///< degrees of freedom of the t intervals: videos - fixed effects
  double reml_criterion = 0;  ///< -2 REML log-likelihood at the optimum (lme4's "REML criterion")
  int evaluations = 0;        ///< REML evaluations the optimiser used
  double gradient_norm = 0;   ///< |∇ criterion| over log θ at the optimum (finite differences)
  std::vector<double> video_effects;  ///< conditional modes of the video intercepts (BLUPs)

  std::array<double, 5> motion_coefficients() const;
  double intercept_value() const;  ///< 0 unless intercept
};

/// Fits the LMM by profiled REML: NLopt BOBYQA over log(σ_rater/σ) and log(σ_video/σ), the fixed
/// effects and σ² profiled out of each evaluation by a sparse Cholesky factorisation of the
/// penalised normal equations. Throws InputError for fewer videos than fixed effects + 1, a
/// constant parameter column or fewer than 2 raters; RuntimeError if the optimiser fails.
MixedFit fit_mixed(const RaterData& data, const MixedOptions& options);

/// Leave-one-video-out cross-validation: each video's label d (the mean over its raters) is
/// predicted by the fixed effects of the LMM refitted without that video's answers, comparable
/// with the OLS LOOCV of the labels.
struct RaterLoocv {
  std::vector<double> predicted;  ///< per video, in data.videos order
  std::vector<double> abs_error;
  double mae = 0;
  double rmse = 0;
};
RaterLoocv leave_one_video_out_mixed(const RaterData& data, const MixedOptions& options);

/// A model file for the LMM's fixed effects (kind mixed; `loocv` may be null).
Model model_from_mixed(const MixedFit& fit, const RaterData& data, const RaterLoocv* loocv);

/// The subset of `data` without video `video` (and renumbered videos); raters stay.
RaterData without_video(const RaterData& data, int video);

}  // namespace pdm::regression
