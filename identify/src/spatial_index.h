#pragma once
// A per-frame uniform grid over the pedestrians' positions, for neighbour candidates. Built from
// a snapshot in index order and queried by radius; results are sorted by distance (ties by index),
// so they do not depend on how the grid stores its cells.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pdm::identify::detail {

struct Candidate {
  float dist_sq = 0;
  std::uint32_t index = 0;
};

class SpatialGrid {
 public:
  explicit SpatialGrid(double cell_m = 6.0) : cell_m_(cell_m) {}

  void build(const std::vector<double>& xs, const std::vector<double>& ys) {
    xs_ = &xs;
    ys_ = &ys;
    entries_.clear();
    for (std::uint32_t i = 0; i < xs.size(); ++i)
      entries_.push_back({key(cell(xs[i]), cell(ys[i])), i});
    std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
      return a.key != b.key ? a.key < b.key : a.index < b.index;
    });
  }

  /// The up to `max_count` nearest entries strictly within `radius_m` of (x, y), nearest first,
  /// excluding `self`.
  void query(double x, double y, double radius_m, std::uint32_t self, std::size_t max_count,
             std::vector<Candidate>& out) const {
    out.clear();
    const double r_sq = radius_m * radius_m;
    const std::int64_t cx0 = cell(x - radius_m), cx1 = cell(x + radius_m);
    const std::int64_t cy0 = cell(y - radius_m), cy1 = cell(y + radius_m);
    for (std::int64_t cx = cx0; cx <= cx1; ++cx) {
      for (std::int64_t cy = cy0; cy <= cy1; ++cy) {
        const std::uint64_t k = key(cx, cy);
        auto it = std::lower_bound(entries_.begin(), entries_.end(), k,
                                   [](const Entry& e, std::uint64_t v) { return e.key < v; });
        for (; it != entries_.end() && it->key == k; ++it) {
          if (it->index == self) continue;
          const double dx = (*xs_)[it->index] - x, dy = (*ys_)[it->index] - y;
          const double d_sq = dx * dx + dy * dy;
          if (d_sq < r_sq) out.push_back({static_cast<float>(d_sq), it->index});
        }
      }
    }
    auto closer = [](const Candidate& a, const Candidate& b) {
      return a.dist_sq != b.dist_sq ? a.dist_sq < b.dist_sq : a.index < b.index;
    };
    if (out.size() > max_count) {
      std::nth_element(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(max_count), out.end(),
                       closer);
      out.resize(max_count);
    }
    std::sort(out.begin(), out.end(), closer);
  }

 private:
  struct Entry {
    std::uint64_t key;
    std::uint32_t index;
  };
  std::int64_t cell(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_m_)); }
  static std::uint64_t key(std::int64_t cx, std::int64_t cy) {
    // Offsets keep realistic coordinates (|v| < 2^31 cells) in one ordered key.
    return (static_cast<std::uint64_t>(cx + (std::int64_t{1} << 31)) << 32) |
           static_cast<std::uint64_t>(cy + (std::int64_t{1} << 31));
  }

  double cell_m_;
  const std::vector<double>* xs_ = nullptr;
  const std::vector<double>* ys_ = nullptr;
  std::vector<Entry> entries_;
};

}  // namespace pdm::identify::detail
