#pragma once
// The side-by-side comparison of the paper's OLS fit with the rater-aware models (LMM, CLMM),
// as the fit report and `pdm reproduce`'s report show it (docs/model.md "Rater-aware models").
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "pdm/regression/fit.h"
#include "pdm/regression/mixed.h"
#include "pdm/regression/ordinal.h"
#include "pdm/report/report.h"

namespace pdm::report {

struct ComparedModel {
  std::string kind;                                     ///< "ols" | "mixed" | "ordinal"
  std::vector<regression::Coefficient> coefficients;    ///< with intervals at `confidence`
  std::optional<std::array<double, 5>> implied_slopes;  ///< ordinal: on the paper's scale
  std::vector<regression::Coefficient> thresholds;      ///< ordinal
  std::vector<regression::VarianceComponent> variances;
  double loocv_mae = 0, loocv_rmse = 0;
  std::string interval;  ///< how the intervals are formed, e.g. "t, 43 df"
  int evaluations = 0;   ///< optimiser evaluations (0 for OLS)
  double gradient_norm = 0;
};

struct ModelComparison {
  double confidence = 0.95;
  int videos = 0, raters = 0, rater_video_cells = 0, answers = 0;
  std::vector<ComparedModel> models;  ///< ols first, then mixed and ordinal when fitted
};

ComparedModel compared_ols(const regression::FitResult& fit, const regression::LoocvResult& cv);
ComparedModel compared_mixed(const regression::MixedFit& fit, const regression::RaterLoocv& cv);
ComparedModel compared_ordinal(const regression::OrdinalFit& fit, const regression::RaterLoocv& cv);

/// Appends the section "Rater-aware models" (heading level `level`): coefficients with
/// intervals side by side, LOOCV error, variance shares, the CLMM's thresholds.
void add_model_comparison(Document& doc, const ModelComparison& comparison, int level = 2);

}  // namespace pdm::report
