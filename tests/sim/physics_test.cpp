// Box2D layer: ORCA drives the bodies, walls stop them.
#include "pdm/sim/physics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pdm/sim/world.h"
#include "sim_test_util.h"

namespace pdm::sim {
namespace {

// 30 agents are sent straight through x = 2, where only the physics layer has a wall (ORCA does
// not know it), at 2 m/s and at 8 m/s (2 m per step, 8 body radii): none may cross.
void push_at_wall(float max_speed_mps) {
  World world(WorldSettings{0.25F, 1});
  AgentSettings s;
  s.radius_m = 0.3F;
  s.max_speed_mps = max_speed_mps;
  s.pref_speed_mps = max_speed_mps;
  for (int i = 0; i < 30; ++i) {
    const float y = -7.5F + 0.5F * static_cast<float>(i);
    const AgentId id = world.add_agent({-3.0F + 0.1F * static_cast<float>(i % 3), y}, s);
    world.set_goal(id, {20.0F, y});
  }
  PhysicsLayer physics(world, PhysicsSettings{0.25F});
  const std::vector<Vec2> wall{{2.0F, -20.0F}, {2.0F, 20.0F}};
  physics.add_wall(wall);
  float max_x = -1e9F;
  for (int step = 0; step < 200; ++step) {
    physics.step();
    for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
      max_x = std::max(max_x, world.position({i}).x);
      ASSERT_LT(world.position({i}).x, 2.0F - 0.25F + 0.02F)
          << "agent " << i << " crossed at step " << step << " (max speed " << max_speed_mps << ")";
    }
  }
  EXPECT_GT(max_x, 1.6F);  // they really were pressed against it
  EXPECT_EQ(world.step_count(), 200);
}

TEST(PhysicsLayer, AgentsPushedAtAWallNeverCross) {
  push_at_wall(2.0F);
  push_at_wall(8.0F);
}

TEST(PhysicsLayer, ConvexBlockAndConcaveOutlineHoldAgentsOut) {
  World world;
  AgentSettings s;
  s.radius_m = 0.3F;
  s.max_speed_mps = 3.0F;
  s.pref_speed_mps = 3.0F;
  for (int i = 0; i < 10; ++i) {
    const AgentId id = world.add_agent({-6.0F, -2.0F + 0.4F * static_cast<float>(i)}, s);
    world.set_goal(id, {5.0F, 0.0F});  // centre of the block
  }
  PhysicsLayer physics(world);
  const std::vector<Vec2> block{{4.0F, -1.0F}, {6.0F, -1.0F}, {6.0F, 1.0F}, {4.0F, 1.0F}};
  physics.add_wall(block);
  // A concave U around x in [-1, 1] open to the left: agents walk into its pocket and stop.
  const std::vector<Vec2> u_shape{{-1.0F, -3.0F}, {1.0F, -3.0F}, {1.0F, 3.0F},  {-1.0F, 3.0F},
                                  {-1.0F, 2.5F},  {0.5F, 2.5F},  {0.5F, -2.5F}, {-1.0F, -2.5F}};
  physics.add_wall(u_shape);
  for (int step = 0; step < 150; ++step) {
    physics.step();
    for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
      const Vec2 p = world.position({i});
      ASSERT_FALSE(p.x > 3.75F && p.x < 6.25F && std::fabs(p.y) < 1.25F) << "inside block";
      ASSERT_LT(p.x, 0.5F - 0.25F + 0.02F) << "through the U's back wall, agent " << i;
    }
  }
}

TEST(PhysicsLayer, IsDeterministic) {
  auto run = [] {
    World world = test::grid_world(64, 2, false, 1.5F, 0.3F);
    for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
      AgentSettings s = world.settings({i});
      s.radius_m = 0.4F;
      world.set_agent_settings({i}, s);
    }
    PhysicsLayer physics(world);
    const std::vector<Vec2> wall{{-2.0F, -2.0F}, {2.0F, 2.0F}};
    physics.add_wall(wall);
    for (int i = 0; i < 60; ++i)
      physics.step();
    return test::state_bits(world);
  };
  EXPECT_EQ(run(), run());
}

TEST(PhysicsLayer, RejectsBadInput) {
  World world;
  EXPECT_THROW(PhysicsLayer(world, PhysicsSettings{0.0F}), std::invalid_argument);
  PhysicsLayer physics(world);
  const std::vector<Vec2> one{{0.0F, 0.0F}};
  EXPECT_THROW(physics.add_wall(one), std::invalid_argument);
}

}  // namespace
}  // namespace pdm::sim
