#pragma once
// A plane-to-plane homography for pixel tracks (the ETH/UCY `H.txt` convention).
//
// The file holds the 3x3 matrix H row by row: three lines of three numbers (whitespace or comma
// separated, `#` comments allowed). A pixel position (a, b) maps to the ground plane as
// [X Y W]^T = H [a b 1]^T, world = (X / W, Y / W). Which image axis `a` is depends on how the
// matrix was made; docs/formats.md ("Trajectories for `pdm identify`") says which for the
// common datasets.
#include <array>
#include <filesystem>
#include <optional>
#include <string_view>

namespace pdm::identify {

struct Homography {
  std::array<double, 9> h{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major: h[3 * row + column]

  /// The ground-plane point of pixel (a, b), or nothing when it maps to infinity (W = 0 relative
  /// to the matrix scale) or to a non-finite value.
  std::optional<std::array<double, 2>> apply(double a, double b) const;
  /// The inverse mapping (ground plane to pixels).
  Homography inverse() const;
};

/// Parses three rows of three finite numbers; throws InputError naming the line for anything
/// else, and for a singular (non-invertible) matrix.
Homography parse_homography(std::string_view text, std::string_view source);
Homography read_homography(const std::filesystem::path& path);

}  // namespace pdm::identify
