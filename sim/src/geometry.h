#pragma once
// Scalar helpers shared by the obstacle tree and the ORCA code, in RVO2's evaluation order.
#include "pdm/sim/vector2.h"

namespace pdm::sim::detail {

inline constexpr float kEpsilon = 1e-5F;  // RVO2's RVO_EPSILON

constexpr float sqr(float a) {
  return a * a;
}

/// Signed area test: > 0 when c lies left of the directed line a -> b.
constexpr float left_of(Vec2 a, Vec2 b, Vec2 c) {
  return det(a - c, b - a);
}

/// Squared distance from point c to segment [a, b] [m^2].
constexpr float dist_sq_point_segment(Vec2 a, Vec2 b, Vec2 c) {
  const float r = dot(c - a, b - a) / abs_sq(b - a);
  if (r < 0.0F) return abs_sq(c - a);
  if (r > 1.0F) return abs_sq(c - b);
  return abs_sq(c - (a + r * (b - a)));
}

}  // namespace pdm::sim::detail
