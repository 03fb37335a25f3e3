#include "obstacle_tree.h"

#include <algorithm>
#include <cstddef>
#include <utility>

namespace pdm::sim::detail {

void ObstacleTree::add_polygon(std::span<const Vec2> polygon) {
  const std::size_t n = polygon.size();
  const auto first = static_cast<std::uint32_t>(vertices_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t next = (i == n - 1 ? 0 : i + 1);
    const std::size_t prev = (i == 0 ? n - 1 : i - 1);
    ObstacleVertex v;
    v.point = polygon[i];
    v.prev = first + static_cast<std::uint32_t>(prev);
    v.next = first + static_cast<std::uint32_t>(next);
    v.unit_dir = normalize(polygon[next] - polygon[i]);
    // Collinear vertices count as convex (the ">= 0" in RVO2); a segment's ends are convex.
    v.convex = n == 2 || left_of(polygon[prev], polygon[i], polygon[next]) >= 0.0F;
    vertices_.push_back(v);
  }
  dirty_ = true;
}

void ObstacleTree::build() {
  nodes_.clear();
  std::vector<std::uint32_t> all(vertices_.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = static_cast<std::uint32_t>(i);
  root_ = build_recursive(all);
  dirty_ = false;
}

namespace {

// RVO2 compares (max side, min side) pairs lexicographically.
std::pair<std::size_t, std::size_t> balance(std::size_t left, std::size_t right) {
  return {std::max(left, right), std::min(left, right)};
}

struct Split {
  std::size_t edge = 0;  ///< index into the edge list of the splitting edge
  std::size_t left = 0, right = 0;
};

// The edge whose line splits the others most evenly (RVO2's order: the first best one).
Split best_split(std::span<const ObstacleVertex> vertices,
                 const std::vector<std::uint32_t>& edges) {
  Split best{0, edges.size(), edges.size()};
  for (std::size_t i = 0; i < edges.size(); ++i) {
    std::size_t left_size = 0;
    std::size_t right_size = 0;
    const Vec2 i1 = vertices[edges[i]].point;
    const Vec2 i2 = vertices[vertices[edges[i]].next].point;
    for (std::size_t j = 0; j < edges.size(); ++j) {
      if (i == j) continue;
      const float j1_left = left_of(i1, i2, vertices[edges[j]].point);
      const float j2_left = left_of(i1, i2, vertices[vertices[edges[j]].next].point);
      if (j1_left >= -kEpsilon && j2_left >= -kEpsilon) {
        ++left_size;
      } else if (j1_left <= kEpsilon && j2_left <= kEpsilon) {
        ++right_size;
      } else {
        ++left_size;
        ++right_size;
      }
      // Early exit: this candidate can no longer beat the best one.
      if (balance(left_size, right_size) >= balance(best.left, best.right)) break;
    }
    if (balance(left_size, right_size) < balance(best.left, best.right))
      best = {i, left_size, right_size};
  }
  return best;
}

}  // namespace

// Sorts the edges other than the split's to its left and right; an edge across the splitting
// line is cut at the crossing point into a new vertex, one part on each side.
void ObstacleTree::split_edges(const std::vector<std::uint32_t>& edges, std::size_t split,
                               std::vector<std::uint32_t>& left_edges,
                               std::vector<std::uint32_t>& right_edges) {
  const std::uint32_t split_vertex = edges[split];
  const Vec2 i1 = vertices_[split_vertex].point;
  const Vec2 i2 = vertices_[vertices_[split_vertex].next].point;
  for (std::size_t j = 0; j < edges.size(); ++j) {
    if (j == split) continue;
    const std::uint32_t j1_index = edges[j];
    const std::uint32_t j2_index = vertices_[j1_index].next;
    const Vec2 j1 = vertices_[j1_index].point;
    const Vec2 j2 = vertices_[j2_index].point;
    const float j1_left = left_of(i1, i2, j1);
    const float j2_left = left_of(i1, i2, j2);
    if (j1_left >= -kEpsilon && j2_left >= -kEpsilon) {
      left_edges.push_back(j1_index);
    } else if (j1_left <= kEpsilon && j2_left <= kEpsilon) {
      right_edges.push_back(j1_index);
    } else {
      const float t = det(i2 - i1, j1 - i1) / det(i2 - i1, j1 - j2);
      ObstacleVertex cut;
      cut.point = j1 + t * (j2 - j1);
      cut.prev = j1_index;
      cut.next = j2_index;
      cut.convex = true;
      cut.unit_dir = vertices_[j1_index].unit_dir;
      const auto cut_index = static_cast<std::uint32_t>(vertices_.size());
      vertices_.push_back(cut);
      vertices_[j1_index].next = cut_index;
      vertices_[j2_index].prev = cut_index;
      if (j1_left > 0.0F) {
        left_edges.push_back(j1_index);
        right_edges.push_back(cut_index);
      } else {
        right_edges.push_back(j1_index);
        left_edges.push_back(cut_index);
      }
    }
  }
}

std::int32_t ObstacleTree::build_recursive(const std::vector<std::uint32_t>& edges) {
  if (edges.empty()) return -1;
  const Split split = best_split(vertices_, edges);
  std::vector<std::uint32_t> left_edges;
  std::vector<std::uint32_t> right_edges;
  left_edges.reserve(split.left);
  right_edges.reserve(split.right);
  split_edges(edges, split.edge, left_edges, right_edges);

  const auto node = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back(Node{edges[split.edge], -1, -1});
  const std::int32_t left = build_recursive(left_edges);
  const std::int32_t right = build_recursive(right_edges);
  nodes_[static_cast<std::size_t>(node)].left = left;
  nodes_[static_cast<std::size_t>(node)].right = right;
  return node;
}

void ObstacleTree::query(Vec2 position, float range_sq, std::vector<ObstacleNeighbor>& out) const {
  query_recursive(root_, position, range_sq, out);
}

void ObstacleTree::query_recursive(std::int32_t node_index, Vec2 position, float range_sq,
                                   std::vector<ObstacleNeighbor>& out) const {
  if (node_index < 0) return;
  const Node& node = nodes_[static_cast<std::size_t>(node_index)];
  const ObstacleVertex& v1 = vertices_[node.vertex];
  const Vec2 p1 = v1.point;
  const Vec2 p2 = vertices_[v1.next].point;
  const float agent_left = left_of(p1, p2, position);
  // Near side first, so nearer edges are found first.
  query_recursive(agent_left >= 0.0F ? node.left : node.right, position, range_sq, out);

  const float dist_sq_line = sqr(agent_left) / abs_sq(p2 - p1);
  if (dist_sq_line < range_sq) {
    if (agent_left < 0.0F) {
      // Only edges whose outer (right) side the agent is on can block it.
      const float dist_sq = dist_sq_point_segment(p1, p2, position);
      if (dist_sq < range_sq) {
        out.push_back({dist_sq, node.vertex});
        std::size_t i = out.size() - 1;
        while (i != 0 && dist_sq < out[i - 1].dist_sq) {
          out[i] = out[i - 1];
          --i;
        }
        out[i] = {dist_sq, node.vertex};
      }
    }
    query_recursive(agent_left >= 0.0F ? node.right : node.left, position, range_sq, out);
  }
}

}  // namespace pdm::sim::detail
