// The kd-tree's k-nearest-within-range query against brute force.
#include "agent_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace pdm::sim::detail {
namespace {

// Uniform float in [lo, hi) from raw 64-bit draws (portable across standard libraries).
float draw(std::mt19937_64& rng, float lo, float hi) {
  const double unit = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return lo + static_cast<float>(unit) * (hi - lo);
}

struct Query {
  std::vector<AgentNeighbor> found;
};

std::vector<AgentNeighbor> tree_query(const AgentTree& tree, std::span<const Vec2> pos,
                                      std::uint32_t self, float range, std::uint32_t k) {
  std::vector<AgentNeighbor> slots(k);
  NeighborList list{slots.data(), 0, k};
  if (k > 0) tree.query(self, pos[self], range * range, list);
  slots.resize(list.size);
  return slots;
}

// Brute force: all others strictly within range, sorted by distance, first k.
std::vector<float> brute_distances(std::span<const Vec2> pos, std::uint32_t self, float range,
                                   std::uint32_t k) {
  std::vector<float> d;
  for (std::uint32_t j = 0; j < pos.size(); ++j) {
    if (j == self) continue;
    const float dist_sq = abs_sq(pos[self] - pos[j]);
    if (dist_sq < range * range) d.push_back(dist_sq);
  }
  std::sort(d.begin(), d.end());
  if (d.size() > k) d.resize(k);
  return d;
}

TEST(AgentTree, KNearestWithinRangeEqualsBruteForceOnRandomSets) {
  std::mt19937_64 rng(20261213);
  for (int trial = 0; trial < 20; ++trial) {
    const auto n = static_cast<std::uint32_t>(1 + rng() % 600);
    const float extent = draw(rng, 5.0F, 200.0F);
    std::vector<Vec2> pos(n);
    for (Vec2& p : pos)
      p = {draw(rng, -extent, extent), draw(rng, -extent, extent)};
    AgentTree tree;
    tree.build(pos);
    for (std::uint32_t self = 0; self < n; self += 7) {
      const auto k = static_cast<std::uint32_t>(1 + rng() % 20);
      const float range = draw(rng, 1.0F, 40.0F);
      const std::vector<AgentNeighbor> got = tree_query(tree, pos, self, range, k);
      const std::vector<float> want = brute_distances(pos, self, range, k);
      ASSERT_EQ(got.size(), want.size()) << "trial " << trial << " agent " << self;
      for (std::size_t m = 0; m < got.size(); ++m) {
        EXPECT_EQ(got[m].dist_sq, want[m]);
        EXPECT_NE(got[m].index, self);
        EXPECT_EQ(got[m].dist_sq, abs_sq(pos[self] - pos[got[m].index]));
      }
    }
  }
}

TEST(AgentTree, TiesOnALatticeKeepTheKSmallestDistances) {
  // A 30 x 30 unit lattice has many exactly equal distances; the tree may pick any of the tied
  // agents for the last slot, but the distances must be the k smallest, nearest first.
  std::vector<Vec2> pos;
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 30; ++x)
      pos.push_back({static_cast<float>(x), static_cast<float>(y)});
  }
  AgentTree tree;
  tree.build(pos);
  for (std::uint32_t self = 0; self < pos.size(); self += 13) {
    for (std::uint32_t k : {1U, 4U, 5U, 10U}) {
      const std::vector<AgentNeighbor> got = tree_query(tree, pos, self, 3.0F, k);
      const std::vector<float> want = brute_distances(pos, self, 3.0F, k);
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t m = 0; m < got.size(); ++m)
        EXPECT_EQ(got[m].dist_sq, want[m]);
    }
  }
}

TEST(AgentTree, RangeIsStrictAndCoincidentAgentsAreFound) {
  // Agent at distance exactly 2 is outside a 2 m range; a coincident agent is a neighbour.
  const std::vector<Vec2> pos{{0.0F, 0.0F}, {2.0F, 0.0F}, {0.0F, 0.0F}, {1.0F, 1.0F}};
  AgentTree tree;
  tree.build(pos);
  const std::vector<AgentNeighbor> got = tree_query(tree, pos, 0, 2.0F, 10);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].index, 2U);
  EXPECT_EQ(got[1].index, 3U);
}

TEST(AgentTree, ManyCoincidentAgentsStillBuildAValidTree) {
  // All 50 agents at one point: every split is forced (one agent left); queries still work.
  const std::vector<Vec2> pos(50, Vec2(3.0F, -1.0F));
  AgentTree tree;
  tree.build(pos);
  const std::vector<AgentNeighbor> got = tree_query(tree, pos, 17, 1.0F, 10);
  EXPECT_EQ(got.size(), 10U);
  for (const AgentNeighbor& n : got)
    EXPECT_EQ(n.dist_sq, 0.0F);
}

TEST(AgentTree, OrderPersistsAndNewAgentsAreAppended) {
  std::vector<Vec2> pos;
  for (int i = 0; i < 40; ++i)
    pos.push_back({static_cast<float>(40 - i), 0.0F});
  AgentTree tree;
  tree.build(pos);
  const std::vector<std::uint32_t> first = tree.order();
  tree.build(pos);  // same positions: the in-place partition leaves the order as it was
  EXPECT_EQ(tree.order(), first);
  pos.push_back({100.0F, 0.0F});
  tree.build(pos);
  const std::vector<std::uint32_t> grown = tree.order();
  EXPECT_EQ(grown.size(), 41U);
  EXPECT_NE(std::find(grown.begin(), grown.end(), 40U), grown.end());
}

}  // namespace
}  // namespace pdm::sim::detail
