#pragma once
// The pages of the `pdm fit` report (docs/model.md): inputs and settings, coefficients with t and
// bootstrap intervals beside the paper's, LOOCV, the variance split, the rater-aware models,
// per-scenario fits and the per-video table, with their figures. Drawn from the results alone;
// pipeline/fit.h computes them and writes the files.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pdm/regression/dataset.h"
#include "pdm/regression/fit.h"
#include "pdm/regression/model.h"
#include "pdm/report/model_comparison.h"
#include "pdm/report/report.h"

namespace pdm::report {

/// What the fit was run on and how (the report's "Inputs and settings").
struct FitReportInputs {
  std::string labels_name;  ///< file name of the labels CSV
  std::string labels_sha256;
  std::optional<std::string> ratings_name;  ///< file name of the ratings CSV, when given
  std::string ratings_sha256;
  std::size_t rating_rows = 0, participants = 0;
  regression::FitOptions options;
  int bootstrap_replicates = 0;
  std::uint64_t seed = 1;
  regression::ModelKind model = regression::ModelKind::ols;  ///< the model written to model.json
  std::string model_form;  ///< regression::model_form_text of that model
};

/// The fitted results the report shows.
struct FitResults {
  regression::FitResult fit;
  regression::LoocvResult loocv;
  std::optional<regression::BootstrapResult> bootstrap_videos, bootstrap_raters;
  /// Share of the residual variance explained by rater sampling noise of the labels (needs
  /// ratings); the rest is between-video variation the parameters do not explain.
  std::optional<double> rater_variance, residual_variance;
  std::optional<ModelComparison> comparison;          ///< when a rater-aware model was fitted
  std::vector<regression::ScenarioFit> per_scenario;  ///< when per-scenario fits were asked for
};

/// The report as a document (write it with write_report).
Document fit_report_document(const regression::Dataset& data, const FitReportInputs& inputs,
                             const FitResults& results);

}  // namespace pdm::report
