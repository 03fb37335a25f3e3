#pragma once
// Offscreen rendering of one half-frame (OSMesa, llvmpipe): ground with a subtle 1 m checker,
// walls extruded from the obstacle polygons, one directional light, and every agent as an
// animated character. Animation state (position, smoothed heading, walk phase) is planned for
// the whole video first, so any frame can be drawn on its own and results are deterministic.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "pdm/renderer/character.h"
#include "pdm/renderer/scene.h"
#include "pdm/sim/trajectory.h"

namespace pdm::renderer {

/// An RGBA8 image with rows stored bottom-up (OpenGL order).
struct Image {
  int width = 0;                   ///< pixels per row
  int height = 0;                  ///< rows
  std::vector<std::uint8_t> rgba;  ///< 4 bytes per pixel, row by row from the bottom
  /// Pixel at column x, row y counted from the TOP (screen convention).
  std::array<std::uint8_t, 4> pixel(int x, int y_from_top) const;
};

/// Where each agent is drawn and how it is posed at one video frame.
struct AgentFrame {
  sim::Vec2 position_m;
  float heading_rad = 0.0F;  ///< facing, from +x towards +y
  PoseState pose;
};

/// Animation planned for every video frame (frame f is at time f / fps).
struct AnimationPlan {
  int fps = 30;
  std::size_t agent_count = 0;
  std::vector<AgentFrame> frames;  ///< [frame * agent_count + agent]
  std::size_t frame_count() const { return agent_count == 0 ? 0 : frames.size() / agent_count; }
  const AgentFrame& at(std::size_t frame, std::size_t agent) const {
    return frames[frame * agent_count + agent];
  }
};

/// Plans the animation: positions interpolated between trajectory samples, heading from the
/// exponentially smoothed velocity (time constant 0.3 s; kept while standing), walk phase
/// advanced by speed / stride (no foot sliding), walk/idle blend from the smoothed speed
/// (idle below 0.05 m/s, full walk above 0.35 m/s). Frames cover [0, last trajectory time].
/// Throws InputError when the trajectory and the scene disagree on the agent count.
AnimationPlan plan_animation(const RenderScene& scene, const sim::Trajectory& trajectory,
                             const Character& character, int fps);

class Renderer {
 public:
  /// Creates the OSMesa context (core profile) for settings.width x settings.height.
  /// `character` must outlive the renderer.
  Renderer(const RenderSettings& settings, const Character& character);
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  ~Renderer();

  /// Draws `frame` of `plan` in `scene` into `out` (resized as needed).
  void render(const RenderScene& scene, const AnimationPlan& plan, std::size_t frame, Image& out);
  /// By default the static scene (ground, walls) is drawn once and each frame redraws only the
  /// screen rectangle the agents cover; `true` draws every frame whole (same pixels; for tests
  /// and benchmarks).
  void set_full_redraw(bool on);
  /// GL_VERSION and GL_RENDERER of the context, for logs.
  std::string gl_description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Fixed drawn size of the highlighted agent's disk, metres (independent of its ORCA radius).
inline constexpr float kHighlightDiskRadiusM = 0.45F;

}  // namespace pdm::renderer
