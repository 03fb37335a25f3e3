#pragma once
// Clothing colours. The highlighted agent wears red; everyone else gets a deterministic pick
// (from the agent's colour index) of shirts that are never red, orange, pink or yellow, so the
// red shirt and the yellow disk stay unique in the frame.
#include <array>
#include <cstdint>

#include "pdm/renderer/character.h"
#include "pdm/renderer/scene.h"

namespace pdm::renderer {

using Rgb = std::array<float, 3>;

inline constexpr Rgb kHighlightShirt{0.86F, 0.07F, 0.05F};
inline constexpr Rgb kHighlightDiskColour{0.98F, 0.84F, 0.08F};

struct AgentColours {
  Rgb shirt, trousers, skin;
};

// The three tables as swatch rows (kept compact by hand; clang-format would give one per line).
// clang-format off
inline constexpr std::array<Rgb, 12> kShirts{{
    {0.20F, 0.38F, 0.70F}, {0.16F, 0.52F, 0.42F}, {0.42F, 0.44F, 0.47F}, {0.85F, 0.86F, 0.84F},
    {0.12F, 0.18F, 0.36F}, {0.36F, 0.50F, 0.22F}, {0.44F, 0.62F, 0.78F}, {0.22F, 0.22F, 0.24F},
    {0.30F, 0.60F, 0.62F}, {0.38F, 0.32F, 0.58F}, {0.58F, 0.66F, 0.52F}, {0.14F, 0.34F, 0.30F}}};
inline constexpr std::array<Rgb, 6> kTrousers{{
    {0.16F, 0.18F, 0.24F}, {0.26F, 0.28F, 0.32F}, {0.12F, 0.12F, 0.13F},
    {0.22F, 0.30F, 0.45F}, {0.34F, 0.31F, 0.26F}, {0.40F, 0.42F, 0.44F}}};
inline constexpr std::array<Rgb, 5> kSkins{{
    {0.86F, 0.68F, 0.56F}, {0.74F, 0.56F, 0.42F}, {0.56F, 0.40F, 0.30F}, {0.40F, 0.28F, 0.20F},
    {0.90F, 0.74F, 0.62F}}};
// clang-format on

inline AgentColours agent_colours(const RenderAgent& agent) {
  // Different strides through the tables so combinations vary with the index.
  const auto i =
      static_cast<std::uint32_t>(agent.colour_index < 0 ? -agent.colour_index : agent.colour_index);
  AgentColours c{kShirts[i % kShirts.size()], kTrousers[(i * 5 + 1) % kTrousers.size()],
                 kSkins[(i * 3 + 2) % kSkins.size()]};
  if (agent.role == AgentRole::highlighted) c.shirt = kHighlightShirt;
  return c;
}

inline const Rgb& region_colour(const AgentColours& c, Region region, const Rgb& base) {
  switch (region) {
    case Region::shirt:
      return c.shirt;
    case Region::trousers:
      return c.trousers;
    case Region::skin:
      return c.skin;
    case Region::material:
      break;
  }
  return base;
}

}  // namespace pdm::renderer
