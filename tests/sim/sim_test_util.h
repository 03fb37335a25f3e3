#pragma once
// Scenes shared by the simulator tests.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "pdm/sim/world.h"

namespace pdm::sim::test {

/// Uniform float in [lo, hi) from raw 64-bit draws.
inline float draw(std::mt19937_64& rng, float lo, float hi) {
  const double unit = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return lo + static_cast<float>(unit) * (hi - lo);
}

/// RVO2's Circle example: n agents on a circle of radius_m walking to the antipode.
inline World circle_world(int n = 250, float radius_m = 200.0F) {
  World world(WorldSettings{0.25F, 1});
  const AgentSettings settings;  // the defaults are Circle's parameters
  constexpr float kTwoPi = 6.28318530717958647692F;
  for (int i = 0; i < n; ++i) {
    const float angle = static_cast<float>(i) * kTwoPi / static_cast<float>(n);
    const Vec2 p = radius_m * Vec2(std::cos(angle), std::sin(angle));
    const AgentId id = world.add_agent(p, settings);
    world.set_goal(id, -p);
  }
  return world;
}

/// Jittered grid (spacing_m, +-jitter_m) crossing the centre (goal = -start), with optional
/// square pillars.
inline World grid_world(int n, std::uint64_t seed, bool pillars, float spacing_m = 4.0F,
                        float jitter_m = 1.0F) {
  World world(WorldSettings{0.25F, 1});
  std::mt19937_64 rng(seed);
  const std::vector<Vec2> centres{
      {-12.0F, -12.0F}, {12.0F, -12.0F}, {-12.0F, 12.0F}, {12.0F, 12.0F}};
  const Vec2 wall_a(-5.0F, 30.0F);
  const Vec2 wall_b(5.0F, 22.0F);
  // Cells whose agent (radius 1.5 m) would start inside or touching an obstacle are skipped.
  auto blocked = [&](Vec2 p) {
    if (!pillars) return false;
    for (const Vec2 c : centres) {
      if (std::fabs(p.x - c.x) < 3.5F && std::fabs(p.y - c.y) < 3.5F) return true;
    }
    const Vec2 ab = wall_b - wall_a;
    const float t = std::clamp(dot(p - wall_a, ab) / abs_sq(ab), 0.0F, 1.0F);
    return abs(p - (wall_a + t * ab)) < 2.0F;
  };
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n) * 1.2)));
  const float half = 0.5F * static_cast<float>(side - 1) * spacing_m;
  int placed = 0;
  for (int cell = 0; placed < n; ++cell) {
    const auto column = cell % side, row = cell / side;
    const float x = static_cast<float>(column) * spacing_m - half + draw(rng, -jitter_m, jitter_m);
    const float y = static_cast<float>(row) * spacing_m - half + draw(rng, -jitter_m, jitter_m);
    if (blocked({x, y})) continue;
    const AgentId id = world.add_agent({x, y}, AgentSettings{});
    world.set_goal(id, {-x, -y});
    ++placed;
  }
  if (pillars) {
    for (const Vec2 c : centres) {
      const std::vector<Vec2> square{{c.x - 1.5F, c.y - 1.5F},
                                     {c.x + 1.5F, c.y - 1.5F},
                                     {c.x + 1.5F, c.y + 1.5F},
                                     {c.x - 1.5F, c.y + 1.5F}};
      world.add_obstacle(square);
    }
    const std::vector<Vec2> wall{wall_a, wall_b};
    world.add_obstacle(wall);
  }
  return world;
}

/// Bit patterns of every agent's position and velocity (for exact comparisons).
inline std::vector<std::uint32_t> state_bits(const World& world) {
  std::vector<std::uint32_t> bits;
  for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
    for (const Vec2 v : {world.position({i}), world.velocity({i})}) {
      bits.push_back(std::bit_cast<std::uint32_t>(v.x));
      bits.push_back(std::bit_cast<std::uint32_t>(v.y));
    }
  }
  return bits;
}

}  // namespace pdm::sim::test
