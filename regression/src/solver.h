#pragma once
// The least-squares core shared by the fit, LOOCV refits and bootstrap replicates.
#include <Eigen/Dense>
#include <array>
#include <optional>
#include <vector>

#include "pdm/regression/dataset.h"
#include "pdm/regression/fit.h"

namespace pdm::regression::detail {

struct Solution {
  Eigen::VectorXd beta;
  Eigen::MatrixXd m;         ///< P R⁻¹, so (X'X + λI)⁻¹ = M Mᵀ
  Eigen::VectorXd leverage;  ///< hat-matrix diagonal
  int rank = 0;
};

/// Minimises |y - X b|² + lambda |b|² by column-pivoting QR of [X; sqrt(lambda) I].
/// nullopt when the (augmented) design is rank-deficient.
std::optional<Solution> solve_least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                            double lambda, bool want_details = true);

/// The regression row of one video: (1, x) with an intercept, else x, x normalised by the paper's
/// table (docs/study-design.md).
Eigen::RowVectorXd design_row(const MotionParameters& p, bool intercept);

/// The five motion estimates of `coefficients`, which hold them last in the paper's parameter
/// order (after the intercept or nothing).
std::array<double, 5> motion_estimates(const std::vector<Coefficient>& coefficients);

}  // namespace pdm::regression::detail
