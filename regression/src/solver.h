#pragma once
// The least-squares core shared by the fit, LOOCV refits and bootstrap replicates.
#include <Eigen/Dense>
#include <optional>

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

}  // namespace pdm::regression::detail
