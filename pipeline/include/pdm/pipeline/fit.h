#pragma once
// `pdm fit`: fit the PDM to a labels file, cross-validate, bootstrap, and write the model file
// and a report (report.md, report.html with embedded figures, figures/*.png|svg, loocv.csv).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pdm/regression/fit.h"
#include "pdm/regression/model.h"
#include "pdm/report/model_comparison.h"

namespace pdm::pipeline {

struct FitJob {
  std::string labels_path;                  ///< labels CSV (docs/formats.md)
  std::optional<std::string> ratings_path;  ///< long ratings CSV, for the rater bootstrap
  regression::FitOptions options;
  bool per_scenario = false;
  int bootstrap_replicates = 1000;  ///< 0 = no bootstrap
  std::uint64_t seed = 1;
  std::filesystem::path out_dir;
  /// The model written to model.json. mixed and ordinal need ratings; the report then adds
  /// the comparison with the OLS fit ("Rater-aware models").
  regression::ModelKind model = regression::ModelKind::ols;
  /// Fit all three models and compare them (needs ratings); model.json stays `model`'s.
  bool compare_models = false;
};

struct FitSummary {
  regression::FitResult fit;
  regression::LoocvResult loocv;
  std::optional<regression::BootstrapResult> bootstrap_videos, bootstrap_raters;
  /// Share of the residual variance explained by rater sampling noise of the labels (needs
  /// ratings); the rest is between-video variation the parameters do not explain.
  std::optional<double> rater_variance, residual_variance;
  std::optional<regression::MixedFit> mixed;
  std::optional<regression::RaterLoocv> mixed_loocv;
  std::optional<regression::OrdinalFit> ordinal;
  std::optional<regression::RaterLoocv> ordinal_loocv;
  std::optional<report::ModelComparison> comparison;  ///< when a rater-aware model was fitted
  std::vector<std::filesystem::path> written;
};

/// Runs the whole job. Same inputs and seed => byte-identical outputs.
FitSummary run_fit(const FitJob& job);

}  // namespace pdm::pipeline
