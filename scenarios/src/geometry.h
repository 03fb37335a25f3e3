#pragma once
// Plane geometry for validating obstacles and measuring runs. Computed in double so that the
// checks do not depend on float rounding of the simulator's own arithmetic.
#include <span>

#include "pdm/sim/vector2.h"

namespace pdm::scenarios::detail {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

inline Point to_point(sim::Vec2 v) {
  return {v.x, v.y};
}

/// Twice the signed area; > 0 for counter-clockwise vertex order.
double signed_area2(std::span<const sim::Vec2> polygon);

/// True when closed segments ab and cd share at least one point.
bool segments_intersect(Point a, Point b, Point c, Point d);

/// Distance from p to the closed segment ab, m.
double point_segment_distance(Point p, Point a, Point b);

/// True when p lies strictly inside the polygon (even-odd rule); segments have no inside.
bool point_in_polygon(Point p, std::span<const sim::Vec2> polygon);

/// Distance from p to the boundary of an obstacle (polygon edges, or the segment), m.
double distance_to_obstacle(Point p, std::span<const sim::Vec2> vertices);

}  // namespace pdm::scenarios::detail
