#pragma once
// The five motion parameters of the perception study (paper, Table "Values of Motion
// Parameters"; docs/study-design.md) as one table. x_k = (P_k - default_k) / half_range_k.
#include <array>
#include <cstddef>
#include <string_view>

namespace pdm {

struct MotionParameterInfo {
  std::string_view key;       ///< key used in files and on the command line
  std::string_view label;     ///< the paper's name
  std::string_view rvo_name;  ///< RVO2's name
  std::string_view unit;
  double min;
  double max;
  double default_value;
  bool integer;  ///< Max Neighbors: random draws are rounded
  constexpr double half_range() const { return (max - min) / 2.0; }
};

inline constexpr std::size_t kMotionParameterCount = 5;

/// Order is the paper's: Neighbor Dist, Max Neighbors, Planning Horizon, Radius, Pref Speed.
inline constexpr std::array<MotionParameterInfo, kMotionParameterCount> kMotionParameters{{
    {"neighbor_dist", "Neighbor Dist", "neighborDist", "m", 3.0, 30.0, 15.0, false},
    {"max_neighbors", "Max Neighbors", "maxNeighbors", "count", 1.0, 40.0, 10.0, true},
    {"planning_horizon", "Planning Horizon", "timeHorizon", "s", 1.0, 24.0, 24.0, false},
    {"radius", "Radius", "radius", "m", 0.3, 2.0, 0.8, false},
    {"pref_speed", "Pref Speed", "preferred speed", "m/s", 1.2, 2.2, 1.4, false},
}};

/// The five values in the table's order.
using MotionParameters = std::array<double, kMotionParameterCount>;

constexpr MotionParameters default_motion_parameters() {
  MotionParameters p{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    p[k] = kMotionParameters[k].default_value;
  return p;
}

/// x_k = (P_k - default_k) / half_range_k (the paper's normalisation).
constexpr MotionParameters normalize_motion_parameters(const MotionParameters& p) {
  MotionParameters x{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    x[k] = (p[k] - kMotionParameters[k].default_value) / kMotionParameters[k].half_range();
  return x;
}

constexpr MotionParameters denormalize_motion_parameters(const MotionParameters& x) {
  MotionParameters p{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    p[k] = kMotionParameters[k].default_value + x[k] * kMotionParameters[k].half_range();
  return p;
}

}  // namespace pdm
