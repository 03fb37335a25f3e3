#pragma once
// 2-D float vector with RVO2's arithmetic: float32, dot = x*x' + y*y', det = x*y' - y*x',
// division as multiplication by the reciprocal. All inline (the reference library defines these
// out of line; inlining is where much of our speed comes from). The build pins
// -ffp-contract=off so that no FMA changes the bits.
#include <cmath>

namespace pdm::sim {

struct Vec2 {
  float x = 0.0F;
  float y = 0.0F;

  constexpr Vec2() = default;
  constexpr Vec2(float x_in, float y_in) : x(x_in), y(y_in) {}

  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator*(float s) const { return {x * s, y * s}; }
  constexpr Vec2 operator/(float s) const {
    const float inv = 1.0F / s;
    return {x * inv, y * inv};
  }
  constexpr Vec2& operator+=(Vec2 o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  constexpr Vec2& operator-=(Vec2 o) {
    x -= o.x;
    y -= o.y;
    return *this;
  }
  constexpr Vec2& operator*=(float s) {
    x *= s;
    y *= s;
    return *this;
  }
  constexpr bool operator==(const Vec2&) const = default;
};

constexpr Vec2 operator*(float s, Vec2 v) {
  return {s * v.x, s * v.y};
}
/// Dot product (RVO2's Vector2 * Vector2).
constexpr float dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
/// Determinant of the 2x2 matrix [a b]; > 0 when b is to the left of a.
constexpr float det(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
constexpr float abs_sq(Vec2 v) {
  return dot(v, v);
}
inline float abs(Vec2 v) {
  return std::sqrt(abs_sq(v));
}
inline Vec2 normalize(Vec2 v) {
  return v / abs(v);
}

}  // namespace pdm::sim
