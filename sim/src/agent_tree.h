#pragma once
// The agent kd-tree, built and searched exactly as RVO2's KdTree: a persistent agent order that is
// re-partitioned in place every step (so ties between equal distances resolve the same way as in
// the reference), leaves of at most 10 agents, midpoint split of the longer box side, and a query
// that visits the nearer child first. Positions are copied into tree order so leaf scans read
// contiguous memory.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#ifdef __SSE__
#include <xmmintrin.h>
#endif

#include "geometry.h"
#include "pdm/sim/vector2.h"

namespace pdm::sim::detail {

/// One entry of a k-nearest list.
struct AgentNeighbor {
  float dist_sq = 0.0F;  ///< [m^2]
  std::uint32_t index = 0;
};

/// RVO2's insertAgentNeighbor over a caller-owned buffer of `capacity` (> 0) slots.
struct NeighborList {
  AgentNeighbor* data = nullptr;
  std::uint32_t size = 0;
  std::uint32_t capacity = 0;

  /// Inserts when strictly closer than the range; shrinks the range once the list is full.
  void insert(std::uint32_t index, float dist_sq, float& range_sq) {
    if (dist_sq < range_sq) insert_in_range(index, dist_sq, range_sq);
  }
  /// insert() for a candidate already known to be within the range.
  void insert_in_range(std::uint32_t index, float dist_sq, float& range_sq) {
    if (size < capacity) ++size;
    std::uint32_t i = size - 1;
    while (i != 0 && dist_sq < data[i - 1].dist_sq) {
      data[i] = data[i - 1];
      --i;
    }
    data[i] = {dist_sq, index};
    if (size == capacity) range_sq = data[size - 1].dist_sq;
  }
};

class AgentTree {
 public:
  static constexpr std::uint32_t kMaxLeafSize = 10;

  /// Appends agents new since the last build, refreshes positions, re-partitions in place.
  void build(std::span<const Vec2> positions);

  /// The k nearest agents (k = list.capacity) within sqrt(range_sq) of agent `self`.
  void query(std::uint32_t self, Vec2 position, float range_sq, NeighborList& list) const {
    if (!entries_.empty())
      query_recursive(start_node(position, range_sq), self, position, range_sq, list);
  }

  /// Agent indices in the tree's current (persistent) order.
  std::vector<std::uint32_t> order() const;

 private:
  struct Entry {
    Vec2 position;
    std::uint32_t index = 0;
  };
  struct Node {
    std::uint32_t begin = 0;
    std::uint32_t end = 0;
    std::uint32_t left = 0;
    std::uint32_t right = 0;
    float min_x = 0.0F;
    float max_x = 0.0F;
    float min_y = 0.0F;
    float max_y = 0.0F;
    float split = 0.0F;  ///< left child: coordinate < split, right child: >= split
    std::uint32_t split_axis = kNoSplit;
  };
  // Node::split_axis: x, y, or none (a leaf, or a split that forced one agent left).
  static constexpr std::uint32_t kSplitX = 0;
  static constexpr std::uint32_t kSplitY = 1;
  static constexpr std::uint32_t kNoSplit = 2;

  // The deepest node, on the path to `p`, whose subtree holds every agent strictly within
  // sqrt(range_sq) of p. An agent across a split plane is at least (p - split)^2 away, and that
  // bound holds in float too (rounding is monotonic), so when it reaches the range the other
  // side cannot contribute. The subtree's own walk then visits the in-range agents in the same
  // order as a walk from the root would (the recursion visits a subtree contiguously), so the
  // result is the same, without the box tests of the levels above.
  std::uint32_t start_node(Vec2 p, float range_sq) const {
    std::uint32_t index = 0;
    for (;;) {
      const Node& node = nodes_[index];
      if (node.split_axis == kNoSplit) return index;
      const float c = node.split_axis == kSplitX ? p.x : p.y;
      const float gap = c - node.split;
      if (!(gap * gap >= range_sq)) return index;
      index = c < node.split ? node.left : node.right;
    }
  }

  void build_recursive(std::uint32_t begin, std::uint32_t end, std::uint32_t node);

  // std::max(0.0F, v) without a branch (a maxss): the same value for every v, including -0.
  static float positive_part(float v) {
#ifdef __SSE__
    return _mm_cvtss_f32(_mm_max_ss(_mm_set_ss(v), _mm_setzero_ps()));
#else
    return v > 0.0F ? v : 0.0F;
#endif
  }

  // Squared distance from p to the node's box, summed in RVO2's order.
  static float box_dist_sq(const Node& n, Vec2 p) {
    return sqr(positive_part(n.min_x - p.x)) + sqr(positive_part(p.x - n.max_x)) +
           sqr(positive_part(n.min_y - p.y)) + sqr(positive_part(p.y - n.max_y));
  }

  // Depth-first, nearer child first; the farther child is kept on a stack with its box distance
  // and visited only if that is still below the range once the nearer subtree is done - the
  // same visiting order and pruning as RVO2's recursion. Deep (degenerate) trees fall back to
  // recursion when the fixed stack is full.
  void query_recursive(std::uint32_t node_index, std::uint32_t self, Vec2 p, float& range_sq,
                       NeighborList& list) const {
    constexpr int kStackSize = 48;
    std::uint32_t stack_node[kStackSize];
    float stack_dist[kStackSize];
    int top = 0;
    for (;;) {
      const Node* node = &nodes_[node_index];
      bool descend = true;
      while (node->end - node->begin > kMaxLeafSize) {
        const float dist_sq_left = box_dist_sq(nodes_[node->left], p);
        const float dist_sq_right = box_dist_sq(nodes_[node->right], p);
        const bool left_first = dist_sq_left < dist_sq_right;
        const std::uint32_t first = left_first ? node->left : node->right;
        const std::uint32_t second = left_first ? node->right : node->left;
        const float first_dist = left_first ? dist_sq_left : dist_sq_right;
        const float second_dist = left_first ? dist_sq_right : dist_sq_left;
        if (!(first_dist < range_sq)) {
          descend = false;
          break;
        }
        if (top == kStackSize) {
          query_recursive(first, self, p, range_sq, list);
          if (second_dist < range_sq) query_recursive(second, self, p, range_sq, list);
          descend = false;
          break;
        }
        stack_node[top] = second;
        stack_dist[top] = second_dist;
        ++top;
        node = &nodes_[first];
      }
      if (descend) scan_leaf(*node, self, p, range_sq, list);
      // Resume with the innermost pending farther child that is still in range.
      for (;;) {
        if (top == 0) return;
        --top;
        if (stack_dist[top] < range_sq) break;
      }
      node_index = stack_node[top];
    }
  }

  // Distances first (a loop the compiler vectorises: same operations, same bits), then the
  // insertions in tree order with the range held in a register.
  void scan_leaf(const Node& node, std::uint32_t self, Vec2 p, float& range_sq,
                 NeighborList& list) const {
    const std::uint32_t count = node.end - node.begin;
    const float* xs = xs_.data() + node.begin;
    const float* ys = ys_.data() + node.begin;
    const std::uint32_t* ids = ids_.data() + node.begin;
    float dist_sq[kMaxLeafSize];
    for (std::uint32_t k = 0; k < count; ++k) {
      const float dx = p.x - xs[k];
      const float dy = p.y - ys[k];
      dist_sq[k] = dx * dx + dy * dy;
    }
    float range = range_sq;
    for (std::uint32_t k = 0; k < count; ++k) {
      if (dist_sq[k] < range && ids[k] != self) list.insert_in_range(ids[k], dist_sq[k], range);
    }
    range_sq = range;
  }

  std::vector<Entry> entries_;  // persistent order, partitioned in place
  std::vector<Node> nodes_;
  // Entries' coordinates and ids in tree order, copied after each build for the leaf scans.
  std::vector<float> xs_;
  std::vector<float> ys_;
  std::vector<std::uint32_t> ids_;
};

}  // namespace pdm::sim::detail
