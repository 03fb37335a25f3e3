#pragma once
// Polygon obstacles and the obstacle BSP tree, built exactly as RVO2 builds it: at each level the
// edge whose supporting line splits the rest most evenly, with straddling edges split in two (the
// new vertex joins the ring, so the vertex count grows).
#include <cstdint>
#include <span>
#include <vector>

#include "geometry.h"
#include "pdm/sim/vector2.h"

namespace pdm::sim::detail {

/// One obstacle vertex; the edge "this -> next" belongs to it.
struct ObstacleVertex {
  Vec2 point;
  Vec2 unit_dir;  ///< unit direction of the edge to the next vertex
  std::uint32_t prev = 0;
  std::uint32_t next = 0;
  bool convex = true;
};

/// An edge within an agent's obstacle range, identified by its first vertex.
struct ObstacleNeighbor {
  float dist_sq = 0.0F;  ///< squared point-to-segment distance [m^2]
  std::uint32_t vertex = 0;
};

class ObstacleTree {
 public:
  /// Appends a polygon (CCW) or, with two vertices, a double-sided segment. Needs >= 2 vertices.
  void add_polygon(std::span<const Vec2> polygon);
  /// Rebuilds the BSP over the current vertex list (which may grow by edge splits).
  void build();
  bool needs_build() const { return dirty_; }

  /// Appends every visible edge within sqrt(range_sq) of `position` to `out`, sorted by
  /// distance (equal distances keep discovery order), as RVO2's queryObstacleTreeRecursive.
  void query(Vec2 position, float range_sq, std::vector<ObstacleNeighbor>& out) const;

  std::span<const ObstacleVertex> vertices() const { return vertices_; }
  bool empty() const { return vertices_.empty(); }

 private:
  struct Node {
    std::uint32_t vertex = 0;
    std::int32_t left = -1;
    std::int32_t right = -1;
  };
  std::int32_t build_recursive(const std::vector<std::uint32_t>& edges);
  void split_edges(const std::vector<std::uint32_t>& edges, std::size_t split,
                   std::vector<std::uint32_t>& left_edges, std::vector<std::uint32_t>& right_edges);
  void query_recursive(std::int32_t node, Vec2 position, float range_sq,
                       std::vector<ObstacleNeighbor>& out) const;

  std::vector<ObstacleVertex> vertices_;
  std::vector<Node> nodes_;
  std::int32_t root_ = -1;
  bool dirty_ = false;
};

}  // namespace pdm::sim::detail
