// Obstacle BSP construction: edge splitting and neighbour queries.
#include "obstacle_tree.h"

#include <gtest/gtest.h>

#include <vector>

#include "pdm/sim/world.h"

namespace pdm::sim::detail {
namespace {

// Two segments crossing at the origin. Worked by hand with RVO2's rule: the first edge,
// (-1,0)->(1,0), splits the other 3 edges into (3 left, 2 right) - both directed edges of the
// vertical segment straddle it - and no other edge does better, so it becomes the root and the
// two vertical edges are cut at (0,0): 4 vertices become 6. No further splits happen below.
TEST(ObstacleTree, CrossingSegmentsSplitTwoEdges) {
  ObstacleTree tree;
  const std::vector<Vec2> horizontal{{-1.0F, 0.0F}, {1.0F, 0.0F}};
  const std::vector<Vec2> vertical{{0.0F, -1.0F}, {0.0F, 1.0F}};
  tree.add_polygon(horizontal);
  tree.add_polygon(vertical);
  ASSERT_EQ(tree.vertices().size(), 4U);
  tree.build();
  const auto v = tree.vertices();
  ASSERT_EQ(v.size(), 6U);
  EXPECT_EQ(v[4].point, Vec2(0.0F, 0.0F));
  EXPECT_EQ(v[5].point, Vec2(0.0F, 0.0F));
  // The rings are rewired through the new vertices: (0,-1) -> cut -> (0,1) -> cut -> (0,-1).
  EXPECT_EQ(v[2].next, 4U);
  EXPECT_EQ(v[4].next, 3U);
  EXPECT_EQ(v[3].next, 5U);
  EXPECT_EQ(v[5].next, 2U);
  EXPECT_TRUE(v[4].convex);
  EXPECT_EQ(v[4].unit_dir, v[2].unit_dir);
  // Rebuilding over the split list adds nothing: the pieces no longer straddle.
  tree.build();
  EXPECT_EQ(tree.vertices().size(), 6U);
}

// A unit square and a segment beside it: the square's left edge (x = 0) separates the segment
// from the square's other edges (3 : 2), nothing straddles, so nothing is split.
TEST(ObstacleTree, SquareAndSegmentNeedNoSplit) {
  ObstacleTree tree;
  const std::vector<Vec2> segment{{-5.0F, 0.5F}, {-4.0F, 0.5F}};
  const std::vector<Vec2> square{{0.0F, 0.0F}, {1.0F, 0.0F}, {1.0F, 1.0F}, {0.0F, 1.0F}};
  tree.add_polygon(segment);
  tree.add_polygon(square);
  tree.build();
  EXPECT_EQ(tree.vertices().size(), 6U);
  for (std::size_t i = 2; i < 6; ++i)
    EXPECT_TRUE(tree.vertices()[i].convex);
}

TEST(ObstacleTree, ConvexityPerVertex) {
  // An L-shaped (concave) CCW hexagon: the inner corner (1, 1) is the only non-convex vertex.
  ObstacleTree tree;
  const std::vector<Vec2> l_shape{{0.0F, 0.0F}, {2.0F, 0.0F}, {2.0F, 1.0F},
                                  {1.0F, 1.0F}, {1.0F, 2.0F}, {0.0F, 2.0F}};
  tree.add_polygon(l_shape);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(tree.vertices()[i].convex, i != 3) << i;
}

TEST(ObstacleTree, QueryFindsVisibleEdgesNearestFirst) {
  ObstacleTree tree;
  const std::vector<Vec2> square{{0.0F, 0.0F}, {1.0F, 0.0F}, {1.0F, 1.0F}, {0.0F, 1.0F}};
  tree.add_polygon(square);
  tree.build();
  std::vector<ObstacleNeighbor> out;
  // From (3, 0.5) only the right edge (vertex 1) has the agent on its outer side.
  tree.query({3.0F, 0.5F}, 2.5F * 2.5F, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].vertex, 1U);
  EXPECT_FLOAT_EQ(out[0].dist_sq, 4.0F);
  // The same edge is out of a 2 m range (distance exactly 2: strict).
  out.clear();
  tree.query({3.0F, 0.5F}, 4.0F, out);
  EXPECT_TRUE(out.empty());
  // From (3, -2) the bottom and right edges both face the agent, both nearest at corner (1, 0).
  out.clear();
  tree.query({3.0F, -2.0F}, 100.0F, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_FLOAT_EQ(out[0].dist_sq, 8.0F);
  EXPECT_FLOAT_EQ(out[1].dist_sq, 8.0F);
  EXPECT_NE(out[0].vertex, out[1].vertex);
  EXPECT_LE(out[0].vertex, 1U);
  EXPECT_LE(out[1].vertex, 1U);
}

TEST(ObstacleTree, WorldCountsSplitVertices) {
  World world;
  const std::vector<Vec2> horizontal{{-1.0F, 0.0F}, {1.0F, 0.0F}};
  const std::vector<Vec2> vertical{{0.0F, -1.0F}, {0.0F, 1.0F}};
  world.add_obstacle(horizontal);
  world.add_obstacle(vertical);
  EXPECT_EQ(world.obstacle_vertex_count(), 6U);
}

}  // namespace
}  // namespace pdm::sim::detail
