#pragma once
// The two benchmark layouts of the simulator (shared by sim_bench and sim_compare): a dense
// jittered grid (4 m spacing, +-1 m jitter, goal = -start) and the sparse Circle ring scaled
// to keep 5.03 m spacing between neighbours. Agents use RVO2's Circle parameters.
#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

#include "pdm/sim/vector2.h"

namespace pdm::bench {

enum class Layout : std::int64_t { kGrid = 0, kRing = 1 };

inline std::string_view layout_name(Layout layout) {
  return layout == Layout::kGrid ? "grid" : "ring";
}

struct Placement {
  sim::Vec2 start;
  sim::Vec2 goal;
};

inline std::vector<Placement> grid_placements(int n) {
  std::mt19937_64 rng(0x5eed);
  // Jitter from raw 64-bit draws: uniform in [-1, 1) m.
  auto jitter = [&rng] {
    return static_cast<float>(static_cast<double>(rng() >> 11) * 0x1.0p-52 - 1.0);
  };
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const float half = 0.5F * static_cast<float>(side - 1) * 4.0F;
  std::vector<Placement> out;
  for (int i = 0; i < n; ++i) {
    const int column = i % side, row = i / side;
    const float x = static_cast<float>(column) * 4.0F - half + jitter();
    const float y = static_cast<float>(row) * 4.0F - half + jitter();
    out.push_back({{x, y}, {-x, -y}});
  }
  return out;
}

inline std::vector<Placement> ring_placements(int n) {
  constexpr float kTwoPi = 6.28318530717958647692F;
  const float radius = 200.0F * static_cast<float>(n) / 250.0F;
  std::vector<Placement> out;
  for (int i = 0; i < n; ++i) {
    const float angle = static_cast<float>(i) * kTwoPi / static_cast<float>(n);
    const sim::Vec2 p = radius * sim::Vec2(std::cos(angle), std::sin(angle));
    out.push_back({p, -p});
  }
  return out;
}

inline std::vector<Placement> placements(Layout layout, int n) {
  return layout == Layout::kGrid ? grid_placements(n) : ring_placements(n);
}

}  // namespace pdm::bench
