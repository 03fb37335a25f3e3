// World: validation, stepping contract, determinism, and behaviour on Circle and a pass-by.
#include "pdm/sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "pdm/sim/trajectory.h"
#include "sim_test_util.h"

namespace pdm::sim {
namespace {

std::string add_agent_error(AgentSettings s) {
  World world;
  try {
    world.add_agent({0.0F, 0.0F}, s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(World, AddAgentRejectsInvalidSettingsNamingTheField) {
  AgentSettings s;
  s.radius_m = -1.0F;
  EXPECT_NE(add_agent_error(s).find("radius_m"), std::string::npos);
  s = {};
  s.neighbor_dist_m = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(add_agent_error(s).find("neighbor_dist_m"), std::string::npos);
  s = {};
  s.max_neighbors = -1;
  EXPECT_NE(add_agent_error(s).find("max_neighbors"), std::string::npos);
  s = {};
  s.time_horizon_s = 0.0F;
  EXPECT_NE(add_agent_error(s).find("time_horizon_s"), std::string::npos);
  s = {};
  s.time_horizon_obst_s = std::numeric_limits<float>::infinity();
  EXPECT_NE(add_agent_error(s).find("time_horizon_obst_s"), std::string::npos);
  s = {};
  s.max_speed_mps = -0.1F;
  EXPECT_NE(add_agent_error(s).find("max_speed_mps"), std::string::npos);
  s = {};
  s.pref_speed_mps = -2.0F;
  EXPECT_NE(add_agent_error(s).find("pref_speed_mps"), std::string::npos);
  s = {};
  s.obstacle_radius_m = 0.0F;
  EXPECT_NE(add_agent_error(s).find("obstacle_radius_m"), std::string::npos);
  EXPECT_EQ(add_agent_error(AgentSettings{}), "");
}

TEST(World, RejectsBadWorldSettingsAndObstacles) {
  EXPECT_THROW(World(WorldSettings{0.0F, 1}), std::invalid_argument);
  EXPECT_THROW(World(WorldSettings{0.25F, 0}), std::invalid_argument);
  World world;
  const std::vector<Vec2> one{{0.0F, 0.0F}};
  EXPECT_THROW(world.add_obstacle(one), std::invalid_argument);
  const std::vector<Vec2> repeated{{0.0F, 0.0F}, {1.0F, 0.0F}, {1.0F, 0.0F}};
  EXPECT_THROW(world.add_obstacle(repeated), std::invalid_argument);
  EXPECT_THROW(world.set_threads(0), std::invalid_argument);
  EXPECT_THROW(world.position(AgentId{3}), std::out_of_range);
}

TEST(World, FreeWalkMovesAtPreferredSpeedAndSettlesOnTheGoal) {
  World world;
  const AgentId a = world.add_agent({0.0F, 0.0F}, AgentSettings{});
  world.set_goal(a, {10.0F, 0.0F});
  for (int i = 0; i < 36; ++i)
    world.step();
  // 36 steps of 0.25 s at exactly 1 m/s (all values are binary fractions).
  EXPECT_EQ(world.position(a), Vec2(9.0F, 0.0F));
  EXPECT_EQ(world.velocity(a), Vec2(1.0F, 0.0F));
  EXPECT_DOUBLE_EQ(world.time_s(), 9.0);
  EXPECT_EQ(world.step_count(), 36);
  // Within 1 m the preferred velocity is the raw offset: the gap shrinks by 1/4 per step.
  for (int i = 0; i < 60; ++i)
    world.step();
  EXPECT_NEAR(world.position(a).x, 10.0F, 1e-4F);
  EXPECT_EQ(world.position(a).y, 0.0F);
}

TEST(World, StepIsSynchronous) {
  // Two agents; computing new velocities must not move anyone, and the result of step() equals
  // compute + apply.
  World a;
  World b;
  for (World* w : {&a, &b}) {
    const AgentId p = w->add_agent({0.0F, 0.0F}, AgentSettings{});
    const AgentId q = w->add_agent({6.0F, 0.1F}, AgentSettings{});
    w->set_goal(p, {12.0F, 0.0F});
    w->set_goal(q, {-6.0F, 0.0F});
  }
  a.compute_new_velocities();
  EXPECT_EQ(a.position({0}), Vec2(0.0F, 0.0F));
  EXPECT_EQ(a.velocity({1}), Vec2(0.0F, 0.0F));
  const Vec2 nv = a.new_velocity({0});
  a.apply_new_velocities();
  EXPECT_EQ(a.velocity({0}), nv);
  b.step();
  EXPECT_EQ(test::state_bits(a), test::state_bits(b));
  EXPECT_EQ(a.neighbors({0}), std::vector<AgentId>{AgentId{1}});
}

TEST(World, CoincidentAgentsSeparateInsteadOfTurningNaN) {
  World world;
  const AgentId a = world.add_agent({1.0F, 2.0F}, AgentSettings{});
  const AgentId b = world.add_agent({1.0F, 2.0F}, AgentSettings{});
  for (int i = 0; i < 20; ++i)
    world.step();
  for (const AgentId id : {a, b}) {
    EXPECT_TRUE(std::isfinite(world.position(id).x) && std::isfinite(world.position(id).y));
  }
  EXPECT_GT(abs(world.position(a) - world.position(b)), 2.9F);  // pushed apart to ~2 radii
}

TEST(Trajectory, RecordsEveryAgentPerFrame) {
  World world;
  const AgentId a = world.add_agent({0.0F, 0.0F}, AgentSettings{});
  const AgentId b = world.add_agent({0.0F, 10.0F}, AgentSettings{});
  world.set_pref_velocity(a, {1.0F, 0.0F});
  world.set_pref_velocity(b, {0.0F, -1.0F});
  Trajectory trajectory;
  trajectory.record(world);
  for (int i = 0; i < 4; ++i) {
    world.step();
    trajectory.record(world);
  }
  ASSERT_EQ(trajectory.frame_count(), 5U);
  EXPECT_EQ(trajectory.agent_count, 2U);
  EXPECT_DOUBLE_EQ(trajectory.times_s.back(), 1.0);
  EXPECT_EQ(trajectory.position(0, 1), Vec2(0.0F, 10.0F));
  EXPECT_EQ(trajectory.position(4, 0), world.position(a));
  EXPECT_EQ(trajectory.velocity(4, 1), world.velocity(b));
}

TEST(World, MaxNeighborsZeroIgnoresOtherAgents) {
  World world;
  AgentSettings blind;
  blind.max_neighbors = 0;
  const AgentId a = world.add_agent({0.0F, 0.0F}, blind);
  world.add_agent({2.0F, 0.0F}, AgentSettings{});
  world.set_pref_velocity(a, {1.0F, 0.0F});
  world.step();
  EXPECT_EQ(world.velocity(a), Vec2(1.0F, 0.0F));
  EXPECT_TRUE(world.neighbors(a).empty());
}

TEST(World, TwoRunsAreBitIdenticalWithObstacles) {
  World first = test::grid_world(300, 7, true);
  World second = test::grid_world(300, 7, true);
  for (int i = 0; i < 80; ++i) {
    first.step();
    second.step();
  }
  EXPECT_EQ(test::state_bits(first), test::state_bits(second));
}

TEST(World, OneAndTwoThreadsAreBitIdentical) {
  World serial = test::grid_world(300, 11, true);
  World parallel = test::grid_world(300, 11, true);
  parallel.set_threads(2);
  for (int i = 0; i < 80; ++i) {
    serial.step();
    parallel.step();
    ASSERT_EQ(test::state_bits(serial), test::state_bits(parallel)) << "step " << i;
  }
  // The scene really interacts: agents have neighbours and moved off their straight lines.
  EXPECT_FALSE(serial.neighbors({150}).empty());
}

TEST(World, ShiftingTheOriginChangesTrajectoriesOnlyByRounding) {
  // Same scene 1000 m / -500 m away: float32 rounding differs (ulp(1000) = 6e-5 m) and ORCA
  // amplifies it, but after 40 interacting steps the shifted-back positions stay within 2 cm
  // (measured: 5.4 mm on this scene).
  const Vec2 shift(1000.0F, -500.0F);
  World near_origin = test::grid_world(100, 21, false, 5.0F, 0.5F);
  World far_away(WorldSettings{0.25F, 1});
  for (std::uint32_t i = 0; i < near_origin.agent_count(); ++i) {
    const AgentId id = far_away.add_agent(near_origin.position({i}) + shift, AgentSettings{});
    far_away.set_goal(id, *near_origin.goal({i}) + shift);
  }
  float worst = 0.0F;
  for (int step = 0; step < 40; ++step) {
    near_origin.step();
    far_away.step();
    for (std::uint32_t i = 0; i < near_origin.agent_count(); ++i) {
      worst = std::max(worst, abs(far_away.position({i}) - shift - near_origin.position({i})));
    }
  }
  EXPECT_LT(worst, 2e-2F);
  EXPECT_GT(worst, 0.0F);  // the rounding really differs, so the check has teeth
}

TEST(World, AgentsNeverEnterObstacles) {
  World world = test::grid_world(300, 3, true);
  for (int step = 0; step < 120; ++step) {
    world.step();
    for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
      const Vec2 p = world.position({i});
      for (float cx : {-12.0F, 12.0F}) {
        for (float cy : {-12.0F, 12.0F}) {
          const bool inside = std::fabs(p.x - cx) < 1.5F && std::fabs(p.y - cy) < 1.5F;
          ASSERT_FALSE(inside) << "agent " << i << " inside a pillar at step " << step;
        }
      }
    }
  }
}

// Circle (RVO2's example): before the ring closes into a jam (around step 285), nobody overlaps
// and everybody makes steady progress towards the antipode.
TEST(World, CircleKeepsClearanceAndProgressesBeforeTheJam) {
  World world = test::circle_world();
  const std::size_t n = world.agent_count();
  std::vector<float> start_dist(n);
  for (std::uint32_t i = 0; i < n; ++i)
    start_dist[i] = abs(world.position({i}) - *world.goal({i}));
  double previous_mean = 1e300;
  float min_gap = std::numeric_limits<float>::infinity();
  for (int step = 0; step < 120; ++step) {
    world.step();
    double mean = 0.0;
    for (std::uint32_t i = 0; i < n; ++i) {
      mean += abs(world.position({i}) - *world.goal({i}));
      for (std::uint32_t j = i + 1; j < n; ++j) {
        min_gap = std::min(min_gap, abs(world.position({i}) - world.position({j})));
      }
    }
    mean /= static_cast<double>(n);
    ASSERT_LT(mean, previous_mean) << "step " << step;
    previous_mean = mean;
  }
  EXPECT_GE(min_gap, 3.0F - 1e-3F);  // combined radius 2 * 1.5 m
  for (std::uint32_t i = 0; i < n; ++i) {
    const float progress = start_dist[i] - abs(world.position({i}) - *world.goal({i}));
    EXPECT_GT(progress, 29.0F) << "agent " << i;  // 30 s at up to 1 m/s
    EXPECT_LE(abs(world.velocity({i})), 2.0F + 1e-5F);
  }
}

// A walker passes a standing group (two rows of three). With a 1 s planning horizon it reacts
// late and stays closer to its straight line than with a 24 s horizon, which starts evading from
// far away.
struct PassBy {
  double mean_offset_m = 0.0;  // mean |y - y0| over the walk
  float onset_x_m = 0.0F;      // x where |y - y0| first exceeds 5 cm
  bool passed = false;
};

PassBy pass_group(float time_horizon_s) {
  World world(WorldSettings{0.1F, 1});
  AgentSettings standing;
  standing.radius_m = 0.3F;
  standing.max_speed_mps = 0.0F;
  standing.pref_speed_mps = 0.0F;
  for (const Vec2 p : {Vec2(0.0F, 0.0F), Vec2(0.6F, 0.0F), Vec2(1.2F, 0.0F), Vec2(0.0F, -0.6F),
                       Vec2(0.6F, -0.6F), Vec2(1.2F, -0.6F)}) {
    world.add_agent(p, standing);
  }
  AgentSettings walker;
  walker.radius_m = 0.3F;
  walker.time_horizon_s = time_horizon_s;
  walker.max_speed_mps = 1.5F;
  walker.pref_speed_mps = 1.3F;
  constexpr float kY0 = 0.3F;
  const AgentId w = world.add_agent({-15.0F, kY0}, walker);
  world.set_goal(w, {15.0F, kY0});
  PassBy out;
  out.onset_x_m = 15.0F;
  double sum = 0.0;
  int steps = 0;
  for (; steps < 1000 && world.position(w).x < 14.0F; ++steps) {
    world.step();
    const float offset = std::fabs(world.position(w).y - kY0);
    sum += offset;
    if (offset > 0.05F) out.onset_x_m = std::min(out.onset_x_m, world.position(w).x);
  }
  out.passed = world.position(w).x >= 14.0F;
  out.mean_offset_m = sum / steps;
  return out;
}

TEST(World, ShortPlanningHorizonWalksAMoreDirectPath) {
  const PassBy short_horizon = pass_group(1.0F);
  const PassBy long_horizon = pass_group(24.0F);
  ASSERT_TRUE(short_horizon.passed);
  ASSERT_TRUE(long_horizon.passed);
  EXPECT_LT(short_horizon.mean_offset_m, long_horizon.mean_offset_m);
  EXPECT_GT(short_horizon.onset_x_m, long_horizon.onset_x_m);  // starts evading later
  RecordProperty("mean_offset_tau1_m", std::to_string(short_horizon.mean_offset_m));
  RecordProperty("mean_offset_tau24_m", std::to_string(long_horizon.mean_offset_m));
}

TEST(World, ObstacleRadiusLetsALargeAgentThroughANarrowDoor) {
  // A wall at y = 0 with a 1.6 m gap; an agent of ORCA radius 1 (personal space 2 m wide) only
  // fits through when its obstacle radius is smaller than half the gap.
  auto passes = [](std::optional<float> obstacle_radius) {
    World world;
    const std::vector<Vec2> left{{-10.0F, 0.0F}, {-0.8F, 0.0F}};
    const std::vector<Vec2> right{{0.8F, 0.0F}, {10.0F, 0.0F}};
    world.add_obstacle(left);
    world.add_obstacle(right);
    AgentSettings s;
    s.radius_m = 1.0F;
    s.obstacle_radius_m = obstacle_radius;
    const AgentId a = world.add_agent({0.0F, -5.0F}, s);
    world.set_goal(a, {0.0F, 5.0F});
    for (int i = 0; i < 200; ++i)
      world.step();
    return world.position(a).y > 0.0F;
  };
  EXPECT_FALSE(passes(std::nullopt));
  EXPECT_TRUE(passes(0.3F));
}

}  // namespace
}  // namespace pdm::sim
