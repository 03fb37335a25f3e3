// The simulator part of the C API (pdm_c.h, "the ORCA crowd simulator").
#include <string>
#include <vector>

#include "handles.h"

using pdm::capi::guarded;
using pdm::capi::require;

namespace {

pdm::sim::AgentId agent_of(const pdm_world* world, uint32_t agent) {
  if (agent >= world->world.agent_count())
    throw pdm::capi::CapiError(PDM_ERROR_NOT_FOUND,
                               "agent " + std::to_string(agent) + " does not exist (" +
                                   std::to_string(world->world.agent_count()) + " agents)");
  return pdm::sim::AgentId{agent};
}

}  // namespace

extern "C" {

void pdm_agent_settings_default(pdm_agent_settings* settings) {
  if (settings == nullptr) return;
  const pdm::sim::AgentSettings s;
  *settings = {s.neighbor_dist_m, s.max_neighbors, s.time_horizon_s, s.time_horizon_obst_s,
               s.radius_m,        s.max_speed_mps, s.pref_speed_mps};
}

pdm_status pdm_world_create(float time_step_s, int threads, pdm_world** world) {
  return guarded([&] {
    require(world != nullptr, "pdm_world_create: NULL argument");
    *world = nullptr;
    *world = new pdm_world{pdm::sim::World(pdm::sim::WorldSettings{time_step_s, threads})};
  });
}

void pdm_world_free(pdm_world* world) {
  delete world;
}

pdm_status pdm_world_add_agent(pdm_world* world, const pdm_agent_settings* settings, float x_m,
                               float y_m, uint32_t* agent) {
  return guarded([&] {
    require(world != nullptr && settings != nullptr && agent != nullptr,
            "pdm_world_add_agent: NULL argument");
    pdm::sim::AgentSettings s;
    s.neighbor_dist_m = settings->neighbor_dist_m;
    s.max_neighbors = settings->max_neighbors;
    s.time_horizon_s = settings->time_horizon_s;
    s.time_horizon_obst_s = settings->time_horizon_obst_s;
    s.radius_m = settings->radius_m;
    s.max_speed_mps = settings->max_speed_mps;
    s.pref_speed_mps = settings->pref_speed_mps;
    *agent = world->world.add_agent({x_m, y_m}, s).index;
  });
}

pdm_status pdm_world_add_obstacle(pdm_world* world, const float* xy_m, size_t vertices) {
  return guarded([&] {
    require(world != nullptr && xy_m != nullptr, "pdm_world_add_obstacle: NULL argument");
    std::vector<pdm::sim::Vec2> v;
    for (size_t i = 0; i < vertices; ++i)
      v.push_back({xy_m[2 * i], xy_m[2 * i + 1]});
    world->world.add_obstacle(v);
  });
}

pdm_status pdm_world_set_goal(pdm_world* world, uint32_t agent, float x_m, float y_m) {
  return guarded([&] {
    require(world != nullptr, "pdm_world_set_goal: NULL world");
    world->world.set_goal(agent_of(world, agent), {x_m, y_m});
  });
}

pdm_status pdm_world_set_pref_velocity(pdm_world* world, uint32_t agent, float vx_mps,
                                       float vy_mps) {
  return guarded([&] {
    require(world != nullptr, "pdm_world_set_pref_velocity: NULL world");
    const auto id = agent_of(world, agent);
    world->world.clear_goal(id);
    world->world.set_pref_velocity(id, {vx_mps, vy_mps});
  });
}

pdm_status pdm_world_step(pdm_world* world, int steps) {
  return guarded([&] {
    require(world != nullptr, "pdm_world_step: NULL world");
    require(steps >= 0, "pdm_world_step: steps must be >= 0");
    for (int i = 0; i < steps; ++i)
      world->world.step();
  });
}

pdm_status pdm_world_agent_count(const pdm_world* world, size_t* count) {
  return guarded([&] {
    require(world != nullptr && count != nullptr, "pdm_world_agent_count: NULL argument");
    *count = world->world.agent_count();
  });
}

pdm_status pdm_world_position(const pdm_world* world, uint32_t agent, float* x_m, float* y_m) {
  return guarded([&] {
    require(world != nullptr && x_m != nullptr && y_m != nullptr,
            "pdm_world_position: NULL argument");
    const auto p = world->world.position(agent_of(world, agent));
    *x_m = p.x;
    *y_m = p.y;
  });
}

pdm_status pdm_world_velocity(const pdm_world* world, uint32_t agent, float* vx_mps,
                              float* vy_mps) {
  return guarded([&] {
    require(world != nullptr && vx_mps != nullptr && vy_mps != nullptr,
            "pdm_world_velocity: NULL argument");
    const auto v = world->world.velocity(agent_of(world, agent));
    *vx_mps = v.x;
    *vy_mps = v.y;
  });
}

pdm_status pdm_world_time(const pdm_world* world, double* time_s) {
  return guarded([&] {
    require(world != nullptr && time_s != nullptr, "pdm_world_time: NULL argument");
    *time_s = world->world.time_s();
  });
}

}  // extern "C"
