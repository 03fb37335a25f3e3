#pragma once
// The five motion parameters of the perception study (paper, Table "Values of Motion
// Parameters"; docs/study-design.md) as one table. x_k = (P_k - default_k) / half_range_k.
#include <array>
#include <cstddef>
#include <optional>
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

/// Indices by name, for any array in the table's order (MotionParameters, an estimate's
/// parameters, a model's coefficients): p[motion::planning_horizon] is p[2].
namespace motion {
inline constexpr std::size_t neighbor_dist = 0;
inline constexpr std::size_t max_neighbors = 1;
inline constexpr std::size_t planning_horizon = 2;
inline constexpr std::size_t radius = 3;
inline constexpr std::size_t pref_speed = 4;
}  // namespace motion
static_assert(kMotionParameters[motion::neighbor_dist].key == "neighbor_dist" &&
              kMotionParameters[motion::max_neighbors].key == "max_neighbors" &&
              kMotionParameters[motion::planning_horizon].key == "planning_horizon" &&
              kMotionParameters[motion::radius].key == "radius" &&
              kMotionParameters[motion::pref_speed].key == "pref_speed");

/// The index of a parameter named by its key ("planning_horizon"), the paper's label ("Planning
/// Horizon") or RVO2's name ("timeHorizon"); nullopt when none matches.
constexpr std::optional<std::size_t> motion_parameter_index(std::string_view name) {
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const auto& info = kMotionParameters[k];
    if (name == info.key || name == info.label || name == info.rvo_name) return k;
  }
  return std::nullopt;
}

/// As motion_parameter_index, but throws pdm::InputError naming `name` and the valid keys.
std::size_t require_motion_parameter_index(std::string_view name);

/// The value of the parameter `name` (see motion_parameter_index) in `p`; throws InputError.
inline double motion_parameter(const MotionParameters& p, std::string_view name) {
  return p[require_motion_parameter_index(name)];
}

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
