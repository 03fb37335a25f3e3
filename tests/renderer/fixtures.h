#pragma once
// Small scenes shared by the renderer tests and the frame-hash helper.
#include <cmath>

#include "pdm/renderer/scene.h"
#include "pdm/sim/trajectory.h"

namespace pdm::renderer::testing {

/// Agent 0 (highlighted) walks +x from (-2, 0) at 1.4 m/s; agent 1 walks +y; agent 2 stands.
/// `frames` samples at 30 Hz.
inline sim::Trajectory three_agents(int frames) {
  sim::Trajectory t;
  t.agent_count = 3;
  for (int f = 0; f < frames; ++f) {
    const float s = static_cast<float>(f) / 30.0F;
    t.times_s.push_back(f / 30.0);
    t.positions.insert(t.positions.end(),
                       {{-2.0F + 1.4F * s, 0.0F}, {2.5F, -1.0F + 1.2F * s}, {0.5F, 3.0F}});
    t.velocities.insert(t.velocities.end(), {{1.4F, 0.0F}, {0.0F, 1.2F}, {0.0F, 0.0F}});
  }
  return t;
}

inline RenderScene three_agent_scene() {
  RenderScene scene;
  scene.camera.eye_m = {0.0F, -9.0F, 6.0F};
  scene.camera.target_m = {0.0F, 0.0F, 0.5F};
  scene.camera.vertical_fov_deg = 45.0F;
  scene.ground_min_m = {-10.0F, -10.0F};
  scene.ground_max_m = {10.0F, 10.0F};
  scene.walls = {{{-6.0F, 5.0F}, {6.0F, 5.0F}}, {{4.0F, -3.0F}, {5.0F, -3.0F}, {5.0F, -1.0F}}};
  scene.agents = {
      {AgentRole::highlighted, 0, {}}, {AgentRole::crowd, 1, {}}, {AgentRole::standing, 2, {}}};
  return scene;
}

}  // namespace pdm::renderer::testing
