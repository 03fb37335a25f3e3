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

namespace pdm::results {

struct FitJob {
  std::string labels_path;                  ///< labels CSV (docs/formats.md)
  std::optional<std::string> ratings_path;  ///< long ratings CSV, for the rater bootstrap
  regression::FitOptions options;
  bool per_scenario = false;
  int bootstrap_replicates = 1000;  ///< 0 = no bootstrap
  std::uint64_t seed = 1;
  std::filesystem::path out_dir;
};

struct FitSummary {
  regression::FitResult fit;
  regression::LoocvResult loocv;
  std::optional<regression::BootstrapResult> bootstrap_videos, bootstrap_raters;
  /// Share of the residual variance explained by rater sampling noise of the labels (needs
  /// ratings); the rest is between-video variation the parameters do not explain.
  std::optional<double> rater_variance, residual_variance;
  std::vector<std::filesystem::path> written;
};

/// Runs the whole job. Same inputs and seed => byte-identical outputs.
FitSummary run_fit(const FitJob& job);

}  // namespace pdm::results
