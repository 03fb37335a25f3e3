// The C++ side of the Python simulator test: RVO2's Blocks example (../shared/data/rvo2/
// blocks.scenario.md, with its specified LCG nudge) run with pdm::sim::World for STEPS steps,
// printed as the reference CSV is (step,agent,x,y,vx,vy with %.9g). tests/python/test_world.py
// runs the same through pdmkit.World and compares the text.
//   sim_reference STEPS
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "pdm/sim/world.h"

namespace {

using pdm::sim::Vec2;

struct Lcg {
  std::uint32_t state = 12345;
  float next() {
    state = state * 1664525U + 1013904223U;
    return static_cast<float>(state >> 8) * 0x1p-24F;
  }
};

void print(const pdm::sim::World& world, long step) {
  for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
    const Vec2 p = world.position({i}), v = world.velocity({i});
    std::printf("%ld,%u,%.9g,%.9g,%.9g,%.9g\n", step, i, p.x, p.y, v.x, v.y);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 100;
  pdm::sim::World world(pdm::sim::WorldSettings{0.25F, 1});
  pdm::sim::AgentSettings a;
  a.neighbor_dist_m = 15, a.max_neighbors = 10, a.time_horizon_s = 5, a.time_horizon_obst_s = 5;
  a.radius_m = 2, a.max_speed_mps = 2;
  std::vector<Vec2> goals;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const float u = 55.0F + 10.0F * static_cast<float>(i),
                  w = 55.0F + 10.0F * static_cast<float>(j);
      for (const auto& [start, goal] :
           {std::pair{Vec2{u, w}, Vec2{-75, -75}}, std::pair{Vec2{-u, w}, Vec2{75, -75}},
            std::pair{Vec2{u, -w}, Vec2{-75, 75}}, std::pair{Vec2{-u, -w}, Vec2{75, 75}}}) {
        world.add_agent(start, a);
        goals.push_back(goal);
      }
    }
  const std::vector<std::vector<Vec2>> blocks{{{-10, 40}, {-40, 40}, {-40, 10}, {-10, 10}},
                                              {{10, 40}, {10, 10}, {40, 10}, {40, 40}},
                                              {{10, -40}, {40, -40}, {40, -10}, {10, -10}},
                                              {{-10, -40}, {-10, -10}, {-40, -10}, {-40, -40}}};
  for (const auto& b : blocks)
    world.add_obstacle(b);
  Lcg lcg;
  std::printf("step,agent,x,y,vx,vy\n");
  print(world, 0);
  for (long step = 1; step <= steps; ++step) {
    for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
      Vec2 d = goals[i] - world.position({i});
      const float s = d.x * d.x + d.y * d.y;
      if (s > 1.0F) {
        const float inv = 1.0F / std::sqrt(s);
        d = Vec2{d.x * inv, d.y * inv};
      }
      const float u1 = lcg.next(), u2 = lcg.next();
      d = Vec2{d.x + (u1 - 0.5F) * 0.0002F, d.y + (u2 - 0.5F) * 0.0002F};
      world.set_pref_velocity({i}, d);
    }
    world.step();
    print(world, step);
  }
  return 0;
}
