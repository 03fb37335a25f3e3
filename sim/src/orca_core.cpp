#include "orca_core.h"

#include <cmath>
#include <limits>

namespace pdm::sim::detail {
namespace {

// Leg direction of the disc of `radius` around `rel` (left when sign > 0, right otherwise),
// divided by |rel|^2 through the reciprocal as RVO2 does.
Vec2 left_leg(Vec2 rel, float leg, float radius, float dist_sq) {
  return Vec2(rel.x * leg - rel.y * radius, rel.x * radius + rel.y * leg) / dist_sq;
}
Vec2 right_leg(Vec2 rel, float leg, float radius, float dist_sq) {
  return Vec2(rel.x * leg + rel.y * radius, -rel.x * radius + rel.y * leg) / dist_sq;
}

bool already_covered(const SelfParams& self, Vec2 rel1, Vec2 rel2, std::span<const Line> lines) {
  const float inv_t = self.inv_time_horizon_obst;
  const float r = self.obstacle_radius_m;
  for (const Line& line : lines) {
    if (det(inv_t * rel1 - line.point, line.direction) - inv_t * r >= -kEpsilon &&
        det(inv_t * rel2 - line.point, line.direction) - inv_t * r >= -kEpsilon) {
      return true;
    }
  }
  return false;
}

// Half-plane of one obstacle edge (first vertex `v1`); appends nothing when the edge is
// covered, ignorable, or its nearest boundary is a foreign leg.
void obstacle_line(const SelfParams& self, std::uint32_t v1_index,
                   std::span<const ObstacleVertex> vertices, std::vector<Line>& lines) {
  const ObstacleVertex* obstacle1 = &vertices[v1_index];
  const ObstacleVertex* obstacle2 = &vertices[obstacle1->next];
  const Vec2 rel1 = obstacle1->point - self.position;
  const Vec2 rel2 = obstacle2->point - self.position;
  if (already_covered(self, rel1, rel2, lines)) return;

  const float radius = self.obstacle_radius_m;
  const float inv_t = self.inv_time_horizon_obst;
  const float dist_sq1 = abs_sq(rel1);
  const float dist_sq2 = abs_sq(rel2);
  const float radius_sq = sqr(radius);
  const Vec2 obstacle_vector = obstacle2->point - obstacle1->point;
  const float s = dot(-rel1, obstacle_vector) / abs_sq(obstacle_vector);
  const float dist_sq_line = abs_sq(-rel1 - s * obstacle_vector);

  // Already overlapping the left vertex, the right vertex or the segment.
  if (s < 0.0F && dist_sq1 <= radius_sq) {
    if (obstacle1->convex) lines.push_back({Vec2(), normalize(Vec2(-rel1.y, rel1.x))});
    return;
  }
  if (s > 1.0F && dist_sq2 <= radius_sq) {
    // Skipped when non-convex or when the next edge will handle this vertex.
    if (obstacle2->convex && det(rel2, obstacle2->unit_dir) >= 0.0F) {
      lines.push_back({Vec2(), normalize(Vec2(-rel2.y, rel2.x))});
    }
    return;
  }
  if (s >= 0.0F && s <= 1.0F && dist_sq_line <= radius_sq) {
    lines.push_back({Vec2(), -obstacle1->unit_dir});
    return;
  }

  // No collision: legs of the truncated velocity obstacle.
  Vec2 left_leg_dir;
  Vec2 right_leg_dir;
  if (s < 0.0F && dist_sq_line <= radius_sq) {
    // Seen obliquely: the left vertex alone defines both legs.
    if (!obstacle1->convex) return;
    obstacle2 = obstacle1;
    const float leg1 = std::sqrt(dist_sq1 - radius_sq);
    left_leg_dir = left_leg(rel1, leg1, radius, dist_sq1);
    right_leg_dir = right_leg(rel1, leg1, radius, dist_sq1);
  } else if (s > 1.0F && dist_sq_line <= radius_sq) {
    if (!obstacle2->convex) return;
    obstacle1 = obstacle2;
    const float leg2 = std::sqrt(dist_sq2 - radius_sq);
    left_leg_dir = left_leg(rel2, leg2, radius, dist_sq2);
    right_leg_dir = right_leg(rel2, leg2, radius, dist_sq2);
  } else {
    if (obstacle1->convex) {
      left_leg_dir = left_leg(rel1, std::sqrt(dist_sq1 - radius_sq), radius, dist_sq1);
    } else {
      left_leg_dir = -obstacle1->unit_dir;  // leg extends the cutoff line
    }
    if (obstacle2->convex) {
      right_leg_dir = right_leg(rel2, std::sqrt(dist_sq2 - radius_sq), radius, dist_sq2);
    } else {
      right_leg_dir = obstacle1->unit_dir;
    }
  }

  // A leg pointing into the neighbouring edge is replaced by that edge ("foreign" leg).
  const ObstacleVertex& left_neighbor = vertices[obstacle1->prev];
  bool left_foreign = false;
  bool right_foreign = false;
  if (obstacle1->convex && det(left_leg_dir, -left_neighbor.unit_dir) >= 0.0F) {
    left_leg_dir = -left_neighbor.unit_dir;
    left_foreign = true;
  }
  if (obstacle2->convex && det(right_leg_dir, obstacle2->unit_dir) <= 0.0F) {
    right_leg_dir = obstacle2->unit_dir;
    right_foreign = true;
  }

  const Vec2 left_cutoff = inv_t * (obstacle1->point - self.position);
  const Vec2 right_cutoff = inv_t * (obstacle2->point - self.position);
  const Vec2 cutoff_vec = right_cutoff - left_cutoff;
  const bool single_vertex = obstacle1 == obstacle2;
  const Vec2 v = self.velocity;

  // Project the current velocity onto the velocity obstacle's boundary.
  const float t = single_vertex ? 0.5F : dot(v - left_cutoff, cutoff_vec) / abs_sq(cutoff_vec);
  const float t_left = dot(v - left_cutoff, left_leg_dir);
  const float t_right = dot(v - right_cutoff, right_leg_dir);

  if ((t < 0.0F && t_left < 0.0F) || (single_vertex && t_left < 0.0F && t_right < 0.0F)) {
    const Vec2 unit_w = normalize(v - left_cutoff);
    lines.push_back({left_cutoff + radius * inv_t * unit_w, Vec2(unit_w.y, -unit_w.x)});
    return;
  }
  if (t > 1.0F && t_right < 0.0F) {
    const Vec2 unit_w = normalize(v - right_cutoff);
    lines.push_back({right_cutoff + radius * inv_t * unit_w, Vec2(unit_w.y, -unit_w.x)});
    return;
  }

  constexpr float kInf = std::numeric_limits<float>::infinity();
  const float dist_sq_cutoff =
      (t < 0.0F || t > 1.0F || single_vertex) ? kInf : abs_sq(v - (left_cutoff + t * cutoff_vec));
  const float dist_sq_left =
      t_left < 0.0F ? kInf : abs_sq(v - (left_cutoff + t_left * left_leg_dir));
  const float dist_sq_right =
      t_right < 0.0F ? kInf : abs_sq(v - (right_cutoff + t_right * right_leg_dir));

  Line line;
  if (dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right) {
    line.direction = -obstacle1->unit_dir;
    line.point = left_cutoff + radius * inv_t * Vec2(-line.direction.y, line.direction.x);
  } else if (dist_sq_left <= dist_sq_right) {
    if (left_foreign) return;
    line.direction = left_leg_dir;
    line.point = left_cutoff + radius * inv_t * Vec2(-line.direction.y, line.direction.x);
  } else {
    if (right_foreign) return;
    line.direction = -right_leg_dir;
    line.point = right_cutoff + radius * inv_t * Vec2(-line.direction.y, line.direction.x);
  }
  lines.push_back(line);
}

// linearProgram1: optimum on line `line_no` subject to the disc and lines [0, line_no).
bool linear_program1(std::span<const Line> lines, std::size_t line_no, float radius, Vec2 opt,
                     bool direction_opt, Vec2& result) {
  const Line& line = lines[line_no];
  const float dot_product = dot(line.point, line.direction);
  const float discriminant = sqr(dot_product) + sqr(radius) - abs_sq(line.point);
  if (discriminant < 0.0F) return false;  // the speed disc excludes the whole line

  const float sqrt_discriminant = std::sqrt(discriminant);
  float t_left = -dot_product - sqrt_discriminant;
  float t_right = -dot_product + sqrt_discriminant;
  for (std::size_t i = 0; i < line_no; ++i) {
    const float denominator = det(line.direction, lines[i].direction);
    const float numerator = det(lines[i].direction, line.point - lines[i].point);
    if (std::fabs(denominator) <= kEpsilon) {
      // (Almost) parallel: either line i excludes this one entirely or it adds nothing.
      if (numerator < 0.0F) return false;
      continue;
    }
    const float t = numerator / denominator;
    if (denominator >= 0.0F) {
      t_right = std::min(t_right, t);
    } else {
      t_left = std::max(t_left, t);
    }
    if (t_left > t_right) return false;
  }

  if (direction_opt) {
    result = dot(opt, line.direction) > 0.0F ? line.point + t_right * line.direction
                                             : line.point + t_left * line.direction;
  } else {
    const float t = dot(line.direction, opt - line.point);
    if (t < t_left) {
      result = line.point + t_left * line.direction;
    } else if (t > t_right) {
      result = line.point + t_right * line.direction;
    } else {
      result = line.point + t * line.direction;
    }
  }
  return true;
}

}  // namespace

void add_obstacle_lines(const SelfParams& self, std::span<const ObstacleNeighbor> edges,
                        std::span<const ObstacleVertex> vertices, std::vector<Line>& lines) {
  for (const ObstacleNeighbor& edge : edges)
    obstacle_line(self, edge.vertex, vertices, lines);
}

std::size_t linear_program2(std::span<const Line> lines, float radius, Vec2 opt, bool direction_opt,
                            Vec2& result) {
  if (direction_opt) {
    result = opt * radius;  // opt has unit length here
  } else if (abs_sq(opt) > sqr(radius)) {
    result = normalize(opt) * radius;
  } else {
    result = opt;
  }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (det(lines[i].direction, lines[i].point - result) > 0.0F) {
      const Vec2 previous = result;
      if (!linear_program1(lines, i, radius, opt, direction_opt, result)) {
        result = previous;
        return i;
      }
    }
  }
  return lines.size();
}

void linear_program3(std::span<const Line> lines, std::size_t num_obstacle_lines,
                     std::size_t begin_line, float radius, Vec2& result,
                     std::vector<Line>& proj_lines) {
  float distance = 0.0F;
  for (std::size_t i = begin_line; i < lines.size(); ++i) {
    if (det(lines[i].direction, lines[i].point - result) <= distance) continue;
    // Result violates line i by more than the current best penetration.
    proj_lines.assign(lines.begin(),
                      lines.begin() + static_cast<std::ptrdiff_t>(num_obstacle_lines));
    for (std::size_t j = num_obstacle_lines; j < i; ++j) {
      Line line;
      const float determinant = det(lines[i].direction, lines[j].direction);
      if (std::fabs(determinant) <= kEpsilon) {
        if (dot(lines[i].direction, lines[j].direction) > 0.0F) continue;  // same direction
        line.point = 0.5F * (lines[i].point + lines[j].point);
      } else {
        line.point = lines[i].point +
                     (det(lines[j].direction, lines[i].point - lines[j].point) / determinant) *
                         lines[i].direction;
      }
      line.direction = normalize(lines[j].direction - lines[i].direction);
      proj_lines.push_back(line);
    }
    const Vec2 previous = result;
    const Vec2 inward(-lines[i].direction.y, lines[i].direction.x);
    if (linear_program2(proj_lines, radius, inward, true, result) < proj_lines.size()) {
      // Only floating-point error can get here; keep the previous result.
      result = previous;
    }
    distance = det(lines[i].direction, lines[i].point - result);
  }
}

}  // namespace pdm::sim::detail
