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

#ifdef __SSE2__
#include <emmintrin.h>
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

  /// build() in phases, for a caller that runs it inside an OpenMP parallel region:
  /// prepare() (one thread, outside the region) sizes the tree for `agent_count` agents;
  /// refresh_position() for every slot (any thread, disjoint slots); then partition() on one
  /// thread, which hands big subtrees to the team as OpenMP tasks. The result is the same as
  /// build()'s for any number of threads: subtrees own disjoint entry and node ranges.
  void prepare(std::size_t agent_count);
  std::size_t size() const { return entries_.size(); }
  void refresh_position(std::size_t slot, std::span<const Vec2> positions) {
    entries_[slot].position = positions[entries_[slot].index];
  }
  void partition();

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
    float box[4] = {};  ///< min x, max x, min y, max y of the node's agents (kMinX.. below)
    std::uint32_t begin = 0;
    std::uint32_t end = 0;
    std::uint32_t left = 0;
    std::uint32_t right = 0;
    float split = 0.0F;  ///< left child: coordinate < split, right child: >= split
    std::uint32_t split_axis = kNoSplit;
  };
  static constexpr int kMinX = 0;
  static constexpr int kMaxX = 1;
  static constexpr int kMinY = 2;
  static constexpr int kMaxY = 3;
  // Leaf scans read whole 4-lane blocks; the coordinate arrays carry this much padding.
  static constexpr std::uint32_t kLeafLanes = 12;
  static_assert(kLeafLanes >= kMaxLeafSize && kLeafLanes % 4 == 0);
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

  void build_recursive(std::uint32_t begin, std::uint32_t end, std::uint32_t node, int task_depth);
  void set_bounding_box(Node& node) const;
  // Reorders entries [begin, end) so those with coordinate < split come first; returns the
  // first index of the rest.
  std::uint32_t partition_entries(std::uint32_t begin, std::uint32_t end, bool vertical,
                                  float split);
  void copy_leaf(std::uint32_t begin, std::uint32_t end);

  // Squared distances from p to the boxes of a node's two children, each summed in RVO2's
  // order: max(0, min x - p.x)^2 + max(0, p.x - max x)^2 + max(0, min y - p.y)^2 +
  // max(0, p.y - max y)^2, left to right. max(0, v) is maxss(v, 0), which gives +0 for -0 and
  // for NaN, as std::max(0.0F, v) does.
  static void child_box_dist_sq(const Node& left, const Node& right, Vec2 p, float& dist_left,
                                float& dist_right) {
#ifdef __SSE2__
    // Both boxes at once, lane by lane the scalar operations: b - p, and p - b as -(b - p)
    // (exact: rounding is symmetric).
    const __m128 pp = _mm_setr_ps(p.x, p.x, p.y, p.y);
    const __m128 flip = _mm_setr_ps(0.0F, -0.0F, 0.0F, -0.0F);
    const __m128 zero = _mm_setzero_ps();
    __m128 l = _mm_max_ps(_mm_xor_ps(_mm_sub_ps(_mm_loadu_ps(left.box), pp), flip), zero);
    __m128 r = _mm_max_ps(_mm_xor_ps(_mm_sub_ps(_mm_loadu_ps(right.box), pp), flip), zero);
    l = _mm_mul_ps(l, l);
    r = _mm_mul_ps(r, r);
    const __m128 terms01 = _mm_unpacklo_ps(l, r);  // l0 r0 l1 r1
    const __m128 terms23 = _mm_unpackhi_ps(l, r);  // l2 r2 l3 r3
    __m128 sum = _mm_add_ps(terms01, _mm_movehl_ps(terms01, terms01));
    sum = _mm_add_ps(sum, terms23);
    sum = _mm_add_ps(sum, _mm_movehl_ps(terms23, terms23));
    dist_left = _mm_cvtss_f32(sum);
    dist_right = _mm_cvtss_f32(_mm_shuffle_ps(sum, sum, 1));
#else
    dist_left = box_dist_sq(left, p);
    dist_right = box_dist_sq(right, p);
#endif
  }

  static float positive_part(float v) {
    return v > 0.0F ? v : 0.0F;
  }
  static float box_dist_sq(const Node& n, Vec2 p) {
    return sqr(positive_part(n.box[kMinX] - p.x)) + sqr(positive_part(p.x - n.box[kMaxX])) +
           sqr(positive_part(n.box[kMinY] - p.y)) + sqr(positive_part(p.y - n.box[kMaxY]));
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
        float dist_sq_left;
        float dist_sq_right;
        child_box_dist_sq(nodes_[node->left], nodes_[node->right], p, dist_sq_left, dist_sq_right);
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

  // Distances of the whole leaf first, then the insertions in tree order, only for the agents
  // within the range at the leaf's start (the range only shrinks while inserting).
  void scan_leaf(const Node& node, std::uint32_t self, Vec2 p, float& range_sq,
                 NeighborList& list) const {
    const std::uint32_t count = node.end - node.begin;
    const float* xs = xs_.data() + node.begin;
    const float* ys = ys_.data() + node.begin;
    const std::uint32_t* ids = ids_.data() + node.begin;
    float dist_sq[kLeafLanes];
    std::uint32_t candidates = leaf_candidates(xs, ys, ids, self, p, range_sq, dist_sq);
    candidates &= (1U << count) - 1U;
    float range = range_sq;
    while (candidates != 0) {
      const auto k = static_cast<std::uint32_t>(__builtin_ctz(candidates));
      candidates &= candidates - 1U;
      if (dist_sq[k] < range) list.insert_in_range(ids[k], dist_sq[k], range);
    }
    range_sq = range;
  }

  // dist_sq[k] = dx * dx + dy * dy (dx = p.x - x, as RVO2) for kLeafLanes entries; returns the
  // bit mask of entries strictly within range_sq that are not `self`.
  static std::uint32_t leaf_candidates(const float* xs, const float* ys, const std::uint32_t* ids,
                                       std::uint32_t self, Vec2 p, float range_sq, float* dist_sq) {
    std::uint32_t mask = 0;
#ifdef __SSE2__
    const __m128 px = _mm_set1_ps(p.x);
    const __m128 py = _mm_set1_ps(p.y);
    const __m128 range = _mm_set1_ps(range_sq);
    const __m128i self_id = _mm_set1_epi32(static_cast<int>(self));
    for (std::uint32_t b = 0; b < kLeafLanes; b += 4) {
      const __m128 dx = _mm_sub_ps(px, _mm_loadu_ps(xs + b));
      const __m128 dy = _mm_sub_ps(py, _mm_loadu_ps(ys + b));
      const __m128 d = _mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy));
      _mm_storeu_ps(dist_sq + b, d);
      const __m128i is_self =
          _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ids + b)), self_id);
      const __m128 keep = _mm_andnot_ps(_mm_castsi128_ps(is_self), _mm_cmplt_ps(d, range));
      mask |= static_cast<std::uint32_t>(_mm_movemask_ps(keep)) << b;
    }
#else
    for (std::uint32_t k = 0; k < kLeafLanes; ++k) {
      const float dx = p.x - xs[k];
      const float dy = p.y - ys[k];
      dist_sq[k] = dx * dx + dy * dy;
      if (dist_sq[k] < range_sq && ids[k] != self) mask |= 1U << k;
    }
#endif
    return mask;
  }

  std::vector<Entry> entries_;  // persistent order, partitioned in place
  std::vector<Node> nodes_;
  // Entries' coordinates and ids in tree order, copied after each build for the leaf scans,
  // with kLeafLanes entries of padding (NaN coordinates: never within range).
  std::vector<float> xs_;
  std::vector<float> ys_;
  std::vector<std::uint32_t> ids_;
};

}  // namespace pdm::sim::detail
