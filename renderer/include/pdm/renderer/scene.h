#pragma once
// What the renderer draws, independent of the scenario library. Coordinates are the simulation's:
// x, y on the ground (metres), z up (metres).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pdm/sim/vector2.h"

namespace pdm::renderer {

enum class AgentRole : std::uint8_t {
  crowd,        ///< walks; varied non-red clothes
  standing,     ///< holds position (idle pose, keeps its heading)
  highlighted,  ///< the agent whose parameters vary: red shirt over a yellow disk of fixed size
};

struct RenderAgent {
  AgentRole role = AgentRole::crowd;
  int colour_index = 0;  ///< picks shirt/trousers/skin colours deterministically
  /// Facing before the agent first moves, radians from +x towards +y (default: first motion
  /// direction, or +x when it never moves).
  std::optional<float> initial_heading_rad;
};

struct Camera {
  std::array<float, 3> eye_m{0.0F, -21.0F, 11.0F};  ///< x, y, z (z = height)
  std::array<float, 3> target_m{0.0F, 0.0F, 0.0F};
  float vertical_fov_deg = 45.0F;
};

struct RenderScene {
  std::vector<std::vector<sim::Vec2>> walls;  ///< obstacle polygons (2 points = a thin wall)
  float wall_height_m = 1.0F;
  sim::Vec2 ground_min_m{-20.0F, -20.0F};
  sim::Vec2 ground_max_m{20.0F, 20.0F};
  Camera camera;
  std::vector<RenderAgent> agents;  ///< one per trajectory agent, same order
};

struct RenderSettings {
  int width = 960;  ///< pixels per half (reference | question)
  int height = 540;
  int msaa_samples = 4;  ///< 1 = no anti-aliasing; at most 4 on llvmpipe
  int fps = 30;
  int crf = 20;                     ///< x264 constant rate factor
  std::string preset = "veryfast";  ///< x264 preset
  int encoder_threads = 1;          ///< fixed so the MP4 bytes do not depend on the machine
  std::filesystem::path character;  ///< empty = the project's default character
};

}  // namespace pdm::renderer
