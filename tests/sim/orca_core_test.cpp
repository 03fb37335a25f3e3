// Half-plane construction and the linear programs on cases computed by hand.
#include "orca_core.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace pdm::sim::detail {
namespace {

SelfParams head_on_agent(float time_horizon_s) {
  SelfParams self;
  self.position = {0.0F, 0.0F};
  self.velocity = {1.0F, 0.0F};
  self.radius_m = 1.0F;
  self.obstacle_radius_m = 1.0F;
  self.max_speed_mps = 2.0F;
  self.inv_time_horizon = 1.0F / time_horizon_s;
  self.inv_time_horizon_obst = 1.0F / time_horizon_s;
  self.inv_time_step = 1.0F / 0.25F;
  return self;
}

// A at the origin moving +x at 1 m/s, B at (10, 0) moving -x at 1 m/s, both radius 1.
// With tau = 2 s the collision (at t = 4 s) lies beyond the horizon: the relative velocity
// (2, 0) is nearest to the cutoff disc (centre (5, 0), radius 1) at (4, 0), so u = (2, 0),
// the line passes through v + u/2 = (2, 0) with direction (0, 1): A may keep any vx <= 2.
TEST(OrcaLine, HeadOnBeyondHorizonProjectsOnCutoffCircle) {
  const Line line = agent_line(head_on_agent(2.0F), {10.0F, 0.0F}, {-1.0F, 0.0F}, 1.0F);
  EXPECT_FLOAT_EQ(line.point.x, 2.0F);
  EXPECT_FLOAT_EQ(line.point.y, 0.0F);
  EXPECT_FLOAT_EQ(line.direction.x, 0.0F);
  EXPECT_FLOAT_EQ(line.direction.y, 1.0F);
}

// Same pair with tau = 10 s: the relative velocity lies inside the cone and exactly on its axis
// (det = 0 picks the right leg). The right leg of a disc of radius 2 at distance 10 has direction
// (sqrt(0.96), -0.2); the line direction is its negation. Projecting rel_vel = (2, 0) onto the leg
// gives u = (2*0.96 - 2, -0.4*sqrt(0.96)), so the line point is (1 - 0.04, -0.2*sqrt(0.96)).
TEST(OrcaLine, HeadOnWithinHorizonProjectsOnRightLeg) {
  const Line line = agent_line(head_on_agent(10.0F), {10.0F, 0.0F}, {-1.0F, 0.0F}, 1.0F);
  const double root = std::sqrt(0.96);
  EXPECT_NEAR(line.direction.x, -root, 1e-6);
  EXPECT_NEAR(line.direction.y, 0.2, 1e-6);
  EXPECT_NEAR(line.point.x, 0.96, 1e-6);
  EXPECT_NEAR(line.point.y, -0.2 * root, 1e-6);
  // The current velocity (1, 0) is not permitted (it is right of the line)...
  EXPECT_GT(det(line.direction, line.point - Vec2(1.0F, 0.0F)), 0.0F);
  // ...and B's mirror-image line makes the pair share the change half and half.
  SelfParams b = head_on_agent(10.0F);
  b.position = {10.0F, 0.0F};
  b.velocity = {-1.0F, 0.0F};
  const Line mirror = agent_line(b, {0.0F, 0.0F}, {1.0F, 0.0F}, 1.0F);
  EXPECT_NEAR(mirror.point.x, -0.96, 1e-6);
  EXPECT_NEAR(mirror.point.y, 0.2 * root, 1e-6);
}

// Overlapping agents use the time step: centres 1 m apart, radii 1 each, at rest. w = -(1/dt)*p
// = (-4, 0) for B at (1, 0); u = (2*4 - 4) * (-1, 0) = (-4, 0); the line point is (-2, 0) with
// direction (0, 1): A must move away at >= 2 m/s this step to be half of the separation.
TEST(OrcaLine, OverlapResolvesWithinOneStep) {
  SelfParams self = head_on_agent(10.0F);
  self.velocity = {0.0F, 0.0F};
  const Line line = agent_line(self, {1.0F, 0.0F}, {0.0F, 0.0F}, 1.0F);
  EXPECT_FLOAT_EQ(line.point.x, -2.0F);
  EXPECT_FLOAT_EQ(line.point.y, 0.0F);
  EXPECT_FLOAT_EQ(line.direction.x, 0.0F);
  EXPECT_FLOAT_EQ(line.direction.y, 1.0F);
}

// Lines: x <= 0 is {point (0,0), direction (0,1)}; y <= 0 is {(0,0), (-1,0)}.
const Line kXNonPositive{{0.0F, 0.0F}, {0.0F, 1.0F}};
const Line kYNonPositive{{0.0F, 0.0F}, {-1.0F, 0.0F}};

TEST(LinearProgram, NoLinesClipsPreferenceToSpeedDisc) {
  Vec2 result;
  EXPECT_EQ(linear_program2({}, 1.0F, {3.0F, 4.0F}, false, result), 0U);
  EXPECT_FLOAT_EQ(result.x, 0.6F);
  EXPECT_FLOAT_EQ(result.y, 0.8F);
}

TEST(LinearProgram, OneLineProjectsPreferenceOntoIt) {
  const std::vector<Line> lines{kXNonPositive};
  Vec2 result;
  EXPECT_EQ(linear_program2(lines, 2.0F, {1.0F, 0.5F}, false, result), 1U);
  EXPECT_FLOAT_EQ(result.x, 0.0F);
  EXPECT_FLOAT_EQ(result.y, 0.5F);
}

TEST(LinearProgram, TwoLinesOptimumAtTheirCorner) {
  const std::vector<Line> lines{kXNonPositive, kYNonPositive};
  Vec2 result;
  EXPECT_EQ(linear_program2(lines, 2.0F, {1.0F, 1.0F}, false, result), 2U);
  EXPECT_FLOAT_EQ(result.x, 0.0F);
  EXPECT_FLOAT_EQ(result.y, 0.0F);
}

TEST(LinearProgram, ChordOfSpeedDiscLimitsTheLine) {
  // x <= 1.2 with max speed 2 and preference (3, 3): on the line x = 1.2 the disc allows
  // |y| <= 1.6, so the optimum is (1.2, 1.6).
  const std::vector<Line> lines{{{1.2F, 0.0F}, {0.0F, 1.0F}}};
  Vec2 result;
  EXPECT_EQ(linear_program2(lines, 2.0F, {3.0F, 3.0F}, false, result), 1U);
  EXPECT_NEAR(result.x, 1.2, 1e-6);
  EXPECT_NEAR(result.y, 1.6, 1e-6);
}

// x <= -1 and x >= 1 cannot both hold. linear_program2 fails at line 1 (parallel and excluded);
// the fallback minimises the larger penetration: the bisector x <= 0 of the two lines, pushed
// as far as possible towards the inside of line 1 (+x) within the speed disc, lands on x = 0.
// With the direction-mode tie (opt . direction = 0 takes the left extreme) that is (0, -2).
TEST(LinearProgram, InfeasibleFallbackSplitsPenetrationEvenly) {
  const std::vector<Line> lines{{{-1.0F, 0.0F}, {0.0F, 1.0F}}, {{1.0F, 0.0F}, {0.0F, -1.0F}}};
  Vec2 result;
  const std::size_t fail = linear_program2(lines, 2.0F, {0.0F, 0.5F}, false, result);
  ASSERT_EQ(fail, 1U);
  EXPECT_EQ(result, Vec2(-1.0F, 0.5F));  // the best point for line 0 alone is kept
  std::vector<Line> scratch;
  linear_program3(lines, 0, fail, 2.0F, result, scratch);
  EXPECT_EQ(result, Vec2(0.0F, -2.0F));
  // Both constraints are now violated by exactly 1 m/s.
  EXPECT_FLOAT_EQ(det(lines[0].direction, lines[0].point - result), 1.0F);
  EXPECT_FLOAT_EQ(det(lines[1].direction, lines[1].point - result), 1.0F);
}

TEST(LinearProgram, FallbackKeepsObstacleLinesHard) {
  // Obstacle line x <= -1 (hard) and agent line x >= 1: the agent line gives way entirely.
  const std::vector<Line> lines{{{-1.0F, 0.0F}, {0.0F, 1.0F}}, {{1.0F, 0.0F}, {0.0F, -1.0F}}};
  Vec2 result;
  std::vector<Line> scratch;
  result = solve_velocity(lines, 1, 2.0F, {0.0F, 0.5F}, scratch);
  EXPECT_LE(result.x, -1.0F + 1e-6F);
  EXPECT_LE(abs(result), 2.0F + 1e-6F);
}

TEST(ObstacleLine, WallAheadForbidsWalkingInto) {
  // Segment wall from (2, 5) down to (2, -5) (blocked side on its left, +x), agent at the origin
  // moving +x at 1 m/s, radius 0.5, tau_obst 2: the cutoff line is x <= (2 - 0.5) / 2 = 0.75.
  ObstacleTree tree;
  const std::vector<Vec2> wall{{2.0F, 5.0F}, {2.0F, -5.0F}};
  tree.add_polygon(wall);
  tree.build();
  SelfParams self = head_on_agent(2.0F);
  self.radius_m = self.obstacle_radius_m = 0.5F;
  std::vector<ObstacleNeighbor> near;
  tree.query(self.position, sqr(2.0F * 2.0F + 0.5F), near);
  ASSERT_EQ(near.size(), 1U);  // only the edge whose outer side faces the agent
  std::vector<Line> lines;
  add_obstacle_lines(self, near, tree.vertices(), lines);
  ASSERT_EQ(lines.size(), 1U);
  EXPECT_FLOAT_EQ(lines[0].point.x, 0.75F);
  EXPECT_FLOAT_EQ(lines[0].direction.x, 0.0F);
  EXPECT_FLOAT_EQ(lines[0].direction.y, 1.0F);
}

}  // namespace
}  // namespace pdm::sim::detail
