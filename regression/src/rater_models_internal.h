#pragma once
// Shared by the rater-aware models (mixed.cpp, ordinal.cpp) and the power analysis.
#include <Eigen/Dense>
#include <array>

#include "pdm/regression/mixed.h"

namespace pdm::regression::detail {

/// Refuses data no model of these videos can estimate (the OLS fit's checks on the videos) and
/// fewer than 2 raters.
void validate_rater_data(const RaterData& data, bool intercept);

/// One design row per video (normalised parameters, intercept column first when asked).
Eigen::MatrixXd video_design(const RaterData& data, bool intercept);

/// fit_mixed starting the optimiser at log θ = `start` (LOOCV refits start at the full fit).
MixedFit fit_mixed_from(const RaterData& data, const MixedOptions& options,
                        std::array<double, 2> start);

/// Appends one left-out video's prediction and its absolute error to `out`.
void record_left_out(RaterLoocv& out, double observed, double predicted);
/// Sets `out`'s MAE and RMSE from the recorded errors.
void finish_left_out(RaterLoocv& out);

}  // namespace pdm::regression::detail
