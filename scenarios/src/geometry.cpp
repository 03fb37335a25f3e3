#include "geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pdm::scenarios::detail {
namespace {

double cross(Point o, Point a, Point b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

int sign(double v) {
  return (v > 0.0) - (v < 0.0);
}

bool on_segment(Point a, Point b, Point p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

}  // namespace

double signed_area2(std::span<const sim::Vec2> polygon) {
  double area2 = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Point a = to_point(polygon[i]);
    const Point b = to_point(polygon[(i + 1) % polygon.size()]);
    area2 += a.x * b.y - a.y * b.x;
  }
  return area2;
}

bool segments_intersect(Point a, Point b, Point c, Point d) {
  const int d1 = sign(cross(c, d, a));
  const int d2 = sign(cross(c, d, b));
  const int d3 = sign(cross(a, b, c));
  const int d4 = sign(cross(a, b, d));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && on_segment(c, d, a)) || (d2 == 0 && on_segment(c, d, b)) ||
         (d3 == 0 && on_segment(a, b, c)) || (d4 == 0 && on_segment(a, b, d));
}

double point_segment_distance(Point p, Point a, Point b) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double length2 = dx * dx + dy * dy;
  double t = 0.0;
  if (length2 > 0.0) t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / length2, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

bool point_in_polygon(Point p, std::span<const sim::Vec2> polygon) {
  if (polygon.size() < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Point a = to_point(polygon[i]);
    const Point b = to_point(polygon[j]);
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
      inside = !inside;
  }
  return inside;
}

double distance_to_obstacle(Point p, std::span<const sim::Vec2> vertices) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t edges = vertices.size() == 2 ? 1 : vertices.size();
  for (std::size_t i = 0; i < edges; ++i)
    best = std::min(best, point_segment_distance(p, to_point(vertices[i]),
                                                 to_point(vertices[(i + 1) % vertices.size()])));
  return best;
}

}  // namespace pdm::scenarios::detail
