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
#include "pdm/report/fit_report.h"
#include "pdm/report/model_comparison.h"

namespace pdm::pipeline {

struct FitJob {
  std::string labels_path;                  ///< labels CSV (docs/formats.md)
  std::optional<std::string> ratings_path;  ///< long ratings CSV, for the rater bootstrap
  /// Study database (`pdm study import`) instead of labels_path: the labels and ratings are
  /// computed from it as `pdm study labels` does and written to out_dir/labels.csv and
  /// ratings.csv, so that the fit can be repeated from files alone.
  std::optional<std::filesystem::path> study_db;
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

/// The results the report shows (report::FitResults: OLS fit, LOOCV, bootstraps, variance split,
/// model comparison, per-scenario fits), the rater-aware fits and the files written.
struct FitSummary : report::FitResults {
  std::optional<regression::MixedFit> mixed;
  std::optional<regression::RaterLoocv> mixed_loocv;
  std::optional<regression::OrdinalFit> ordinal;
  std::optional<regression::RaterLoocv> ordinal_loocv;
  std::vector<std::filesystem::path> written;
};

/// Runs the whole job. Same inputs and seed => byte-identical outputs.
FitSummary run_fit(const FitJob& job);

}  // namespace pdm::pipeline
