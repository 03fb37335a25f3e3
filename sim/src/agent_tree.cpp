#include "agent_tree.h"

#include <limits>
#include <utility>

namespace pdm::sim::detail {

namespace {

// Subtrees at least this big, down to this depth, become OpenMP tasks in partition().
constexpr std::uint32_t kTaskMinAgents = 1024;
constexpr int kTaskDepth = 3;

}  // namespace

void AgentTree::build(std::span<const Vec2> positions) {
  prepare(positions.size());
  for (std::size_t slot = 0; slot < entries_.size(); ++slot)
    refresh_position(slot, positions);
  partition();
}

void AgentTree::prepare(std::size_t agent_count) {
  if (entries_.size() < agent_count) {
    for (std::size_t i = entries_.size(); i < agent_count; ++i) {
      entries_.push_back({Vec2(), static_cast<std::uint32_t>(i)});
    }
    nodes_.resize(2 * entries_.size() - 1);
  }
  const std::size_t padded = entries_.size() + kLeafLanes;
  if (xs_.size() != padded) {
    xs_.assign(padded, std::numeric_limits<float>::quiet_NaN());
    ys_.assign(padded, std::numeric_limits<float>::quiet_NaN());
    ids_.assign(padded, 0);
  }
}

void AgentTree::partition() {
  if (!entries_.empty()) {
    build_recursive(0, static_cast<std::uint32_t>(entries_.size()), 0, kTaskDepth);
  }
}

// The leaf's entries into the coordinate arrays the queries scan.
void AgentTree::copy_leaf(std::uint32_t begin, std::uint32_t end) {
  for (std::uint32_t i = begin; i < end; ++i) {
    xs_[i] = entries_[i].position.x;
    ys_[i] = entries_[i].position.y;
    ids_[i] = entries_[i].index;
  }
}

std::vector<std::uint32_t> AgentTree::order() const {
  std::vector<std::uint32_t> out;
  out.reserve(entries_.size());
  for (const Entry& e : entries_)
    out.push_back(e.index);
  return out;
}

// The box of the node's agents [node.begin, node.end).
void AgentTree::set_bounding_box(Node& node) const {
  float min_x = entries_[node.begin].position.x;
  float max_x = min_x;
  float min_y = entries_[node.begin].position.y;
  float max_y = min_y;
  for (std::uint32_t i = node.begin + 1; i < node.end; ++i) {
    const Vec2 p = entries_[i].position;
    max_x = std::max(max_x, p.x);
    min_x = std::min(min_x, p.x);
    max_y = std::max(max_y, p.y);
    min_y = std::min(min_y, p.y);
  }
  node.box[kMinX] = min_x;
  node.box[kMaxX] = max_x;
  node.box[kMinY] = min_y;
  node.box[kMaxY] = max_y;
}

std::uint32_t AgentTree::partition_entries(std::uint32_t begin, std::uint32_t end, bool vertical,
                                           float split) {
  const auto coord = [vertical](const Entry& e) { return vertical ? e.position.x : e.position.y; };
  std::uint32_t left = begin;
  std::uint32_t right = end;
  while (left < right) {
    while (left < right && coord(entries_[left]) < split)
      ++left;
    while (right > left && coord(entries_[right - 1]) >= split)
      --right;
    if (left < right) {
      std::swap(entries_[left], entries_[right - 1]);
      ++left;
      --right;
    }
  }
  return left;
}

void AgentTree::build_recursive(std::uint32_t begin, std::uint32_t end, std::uint32_t node_index,
                                int task_depth) {
  Node& node = nodes_[node_index];
  node.begin = begin;
  node.end = end;
  set_bounding_box(node);
  node.split_axis = kNoSplit;
  if (end - begin <= kMaxLeafSize) {
    copy_leaf(begin, end);
    return;
  }

  // Split across the longer side (x only when strictly wider) at the box midpoint.
  const float width = node.box[kMaxX] - node.box[kMinX];
  const float height = node.box[kMaxY] - node.box[kMinY];
  const bool vertical = width > height;
  const float split = vertical ? 0.5F * (node.box[kMaxX] + node.box[kMinX])
                               : 0.5F * (node.box[kMaxY] + node.box[kMinY]);
  std::uint32_t left = partition_entries(begin, end, vertical, split);
  node.split = split;
  node.split_axis = vertical ? kSplitX : kSplitY;
  if (left == begin) {
    // Everything on one side (coincident points): force one agent left.
    ++left;
    node.split_axis = kNoSplit;  // the split value no longer separates the children
  }
  node.left = node_index + 1;
  node.right = node_index + 2 * (left - begin);
  const std::uint32_t left_child = node.left;
  const std::uint32_t right_child = node.right;
  if (task_depth > 0 && end - begin >= kTaskMinAgents) {
#pragma omp task default(shared) firstprivate(begin, left, left_child, task_depth)
    build_recursive(begin, left, left_child, task_depth - 1);
    build_recursive(left, end, right_child, task_depth - 1);
#pragma omp taskwait
  } else {
    build_recursive(begin, left, left_child, 0);
    build_recursive(left, end, right_child, 0);
  }
}

}  // namespace pdm::sim::detail
