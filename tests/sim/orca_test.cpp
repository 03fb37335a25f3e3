// The single-agent entry point agrees with World and ignores candidate order (without ties).
#include "pdm/sim/orca.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <random>
#include <vector>

#include "sim_test_util.h"

namespace pdm::sim {
namespace {

std::vector<OrcaNeighbor> candidates_for(const World& world, std::uint32_t self) {
  std::vector<OrcaNeighbor> out;
  for (std::uint32_t j = 0; j < world.agent_count(); ++j) {
    if (j != self)
      out.push_back({world.position({j}), world.velocity({j}), world.settings({j}).radius_m});
  }
  return out;
}

TEST(ComputeOrcaVelocity, EqualsWorldNewVelocityBitForBit) {
  World world = test::grid_world(200, 5, false);
  for (int i = 0; i < 30; ++i)
    world.step();  // give everyone a velocity
  world.compute_new_velocities();
  int differing = 0;
  for (std::uint32_t i = 0; i < world.agent_count(); ++i) {
    const OrcaAgent self{world.position({i}), world.velocity({i}), world.pref_velocity({i}),
                         world.settings({i})};
    const Vec2 v = compute_orca_velocity(self, candidates_for(world, i), world.time_step_s());
    if (std::bit_cast<std::uint64_t>(v) != std::bit_cast<std::uint64_t>(world.new_velocity({i}))) {
      ++differing;
    }
  }
  EXPECT_EQ(differing, 0);
}

TEST(ComputeOrcaVelocity, CandidateOrderDoesNotMatterWithoutTies) {
  World world = test::grid_world(120, 9, false);
  for (int i = 0; i < 20; ++i)
    world.step();
  std::mt19937_64 rng(42);
  for (std::uint32_t i = 0; i < world.agent_count(); i += 5) {
    AgentSettings s = world.settings({i});
    s.max_neighbors = 4;  // truncation must pick the same 4 nearest
    const OrcaAgent self{world.position({i}), world.velocity({i}), world.pref_velocity({i}), s};
    std::vector<OrcaNeighbor> c = candidates_for(world, i);
    const Vec2 a = compute_orca_velocity(self, c, 0.25F);
    std::shuffle(c.begin(), c.end(), rng);
    const Vec2 b = compute_orca_velocity(self, c, 0.25F);
    EXPECT_EQ(a, b) << "agent " << i;
  }
}

TEST(ComputeOrcaVelocity, NoCandidatesGivesPreferredVelocityWithinMaxSpeed) {
  OrcaAgent self;
  self.pref_velocity = {3.0F, 4.0F};
  self.settings.max_speed_mps = 2.0F;
  const Vec2 v = compute_orca_velocity(self, {}, 0.25F);
  EXPECT_FLOAT_EQ(v.x, 1.2F);
  EXPECT_FLOAT_EQ(v.y, 1.6F);
}

TEST(ComputeOrcaVelocity, HeadOnAgentsDodge) {
  OrcaAgent self;
  self.velocity = {1.0F, 0.0F};
  self.pref_velocity = {1.0F, 0.0F};
  self.settings.radius_m = 0.4F;
  const OrcaNeighbor other{{5.0F, 0.01F}, {-1.0F, 0.0F}, 0.4F};
  const Vec2 v = compute_orca_velocity(self, std::span(&other, 1), 0.25F);
  EXPECT_LT(v.y, 0.0F);  // sidesteps away from the other's offset
  EXPECT_LT(v.x, 1.0F);  // and gives up some forward speed
}

}  // namespace
}  // namespace pdm::sim
