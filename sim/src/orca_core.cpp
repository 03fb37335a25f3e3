#include "orca_core.h"

#include <cmath>
#include <limits>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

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

// The agent's position relative to an edge (vertices `o1`, `o2`): s = the projection of the
// agent on the edge (0 at o1, 1 at o2) and the squared distances to both vertices and the line.
struct EdgeGeometry {
  Vec2 rel1, rel2;
  float dist_sq1, dist_sq2, radius_sq, s, dist_sq_line;
};

EdgeGeometry edge_geometry(const SelfParams& self, Vec2 rel1, Vec2 rel2, const ObstacleVertex& o1,
                           const ObstacleVertex& o2) {
  EdgeGeometry g;
  g.rel1 = rel1;
  g.rel2 = rel2;
  g.dist_sq1 = abs_sq(rel1);
  g.dist_sq2 = abs_sq(rel2);
  g.radius_sq = sqr(self.obstacle_radius_m);
  const Vec2 obstacle_vector = o2.point - o1.point;
  g.s = dot(-rel1, obstacle_vector) / abs_sq(obstacle_vector);
  g.dist_sq_line = abs_sq(-rel1 - g.s * obstacle_vector);
  return g;
}

// Already overlapping the left vertex, the right vertex or the segment: appends the half-plane
// that pushes the agent out (none when another edge handles it) and returns true.
bool collision_line(const EdgeGeometry& g, const ObstacleVertex& o1, const ObstacleVertex& o2,
                    std::vector<Line>& lines) {
  if (g.s < 0.0F && g.dist_sq1 <= g.radius_sq) {
    if (o1.convex) lines.push_back({Vec2(), normalize(Vec2(-g.rel1.y, g.rel1.x))});
    return true;
  }
  if (g.s > 1.0F && g.dist_sq2 <= g.radius_sq) {
    // Skipped when non-convex or when the next edge will handle this vertex.
    if (o2.convex && det(g.rel2, o2.unit_dir) >= 0.0F) {
      lines.push_back({Vec2(), normalize(Vec2(-g.rel2.y, g.rel2.x))});
    }
    return true;
  }
  if (g.s >= 0.0F && g.s <= 1.0F && g.dist_sq_line <= g.radius_sq) {
    lines.push_back({Vec2(), -o1.unit_dir});
    return true;
  }
  return false;
}

// The legs of the truncated velocity obstacle and the vertices they start from (one vertex
// when the edge is seen obliquely); a foreign leg is the neighbouring edge's direction.
struct Legs {
  const ObstacleVertex* obstacle1;
  const ObstacleVertex* obstacle2;
  Vec2 left_dir, right_dir;
  bool left_foreign = false, right_foreign = false;
};

// False when the edge is seen obliquely past a non-convex vertex (no half-plane).
bool legs_of(const SelfParams& self, const EdgeGeometry& g,
             std::span<const ObstacleVertex> vertices, Legs& legs) {
  const float radius = self.obstacle_radius_m;
  const ObstacleVertex*& obstacle1 = legs.obstacle1;
  const ObstacleVertex*& obstacle2 = legs.obstacle2;
  if (g.s < 0.0F && g.dist_sq_line <= g.radius_sq) {
    // Seen obliquely: the left vertex alone defines both legs.
    if (!obstacle1->convex) return false;
    obstacle2 = obstacle1;
    const float leg1 = std::sqrt(g.dist_sq1 - g.radius_sq);
    legs.left_dir = left_leg(g.rel1, leg1, radius, g.dist_sq1);
    legs.right_dir = right_leg(g.rel1, leg1, radius, g.dist_sq1);
  } else if (g.s > 1.0F && g.dist_sq_line <= g.radius_sq) {
    if (!obstacle2->convex) return false;
    obstacle1 = obstacle2;
    const float leg2 = std::sqrt(g.dist_sq2 - g.radius_sq);
    legs.left_dir = left_leg(g.rel2, leg2, radius, g.dist_sq2);
    legs.right_dir = right_leg(g.rel2, leg2, radius, g.dist_sq2);
  } else {
    if (obstacle1->convex) {
      legs.left_dir = left_leg(g.rel1, std::sqrt(g.dist_sq1 - g.radius_sq), radius, g.dist_sq1);
    } else {
      legs.left_dir = -obstacle1->unit_dir;  // leg extends the cutoff line
    }
    if (obstacle2->convex) {
      legs.right_dir = right_leg(g.rel2, std::sqrt(g.dist_sq2 - g.radius_sq), radius, g.dist_sq2);
    } else {
      legs.right_dir = obstacle1->unit_dir;
    }
  }
  // A leg pointing into the neighbouring edge is replaced by that edge ("foreign" leg).
  const ObstacleVertex& left_neighbor = vertices[obstacle1->prev];
  if (obstacle1->convex && det(legs.left_dir, -left_neighbor.unit_dir) >= 0.0F) {
    legs.left_dir = -left_neighbor.unit_dir;
    legs.left_foreign = true;
  }
  if (obstacle2->convex && det(legs.right_dir, obstacle2->unit_dir) <= 0.0F) {
    legs.right_dir = obstacle2->unit_dir;
    legs.right_foreign = true;
  }
  return true;
}

// Projects the current velocity onto the velocity obstacle's boundary (cutoff circle at either
// end, cutoff segment, or a leg) and appends that half-plane; none when the nearest boundary is
// a foreign leg.
void velocity_obstacle_line(const SelfParams& self, const Legs& legs, std::vector<Line>& lines) {
  const float radius = self.obstacle_radius_m;
  const float inv_t = self.inv_time_horizon_obst;
  const Vec2 left_cutoff = inv_t * (legs.obstacle1->point - self.position);
  const Vec2 right_cutoff = inv_t * (legs.obstacle2->point - self.position);
  const Vec2 cutoff_vec = right_cutoff - left_cutoff;
  const bool single_vertex = legs.obstacle1 == legs.obstacle2;
  const Vec2 v = self.velocity;

  const float t = single_vertex ? 0.5F : dot(v - left_cutoff, cutoff_vec) / abs_sq(cutoff_vec);
  const float t_left = dot(v - left_cutoff, legs.left_dir);
  const float t_right = dot(v - right_cutoff, legs.right_dir);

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
      t_left < 0.0F ? kInf : abs_sq(v - (left_cutoff + t_left * legs.left_dir));
  const float dist_sq_right =
      t_right < 0.0F ? kInf : abs_sq(v - (right_cutoff + t_right * legs.right_dir));

  Line line;
  if (dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right) {
    line.direction = -legs.obstacle1->unit_dir;
    line.point = left_cutoff + radius * inv_t * Vec2(-line.direction.y, line.direction.x);
  } else if (dist_sq_left <= dist_sq_right) {
    if (legs.left_foreign) return;
    line.direction = legs.left_dir;
    line.point = left_cutoff + radius * inv_t * Vec2(-line.direction.y, line.direction.x);
  } else {
    if (legs.right_foreign) return;
    line.direction = -legs.right_dir;
    line.point = right_cutoff + radius * inv_t * Vec2(-line.direction.y, line.direction.x);
  }
  lines.push_back(line);
}

// Half-plane of one obstacle edge (first vertex `v1`), RVO2's computeNewVelocity obstacle
// loop: appends nothing when the edge is covered, ignorable, or its nearest boundary is a
// foreign leg.
void obstacle_line(const SelfParams& self, std::uint32_t v1_index,
                   std::span<const ObstacleVertex> vertices, std::vector<Line>& lines) {
  const ObstacleVertex& obstacle1 = vertices[v1_index];
  const ObstacleVertex& obstacle2 = vertices[obstacle1.next];
  const Vec2 rel1 = obstacle1.point - self.position;
  const Vec2 rel2 = obstacle2.point - self.position;
  if (already_covered(self, rel1, rel2, lines)) return;
  const EdgeGeometry g = edge_geometry(self, rel1, rel2, obstacle1, obstacle2);
  if (collision_line(g, obstacle1, obstacle2, lines)) return;
  Legs legs{&obstacle1, &obstacle2, Vec2(), Vec2()};
  if (!legs_of(self, g, vertices, legs)) return;
  velocity_obstacle_line(self, legs, lines);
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

#ifdef __SSE2__
// Lane-wise select: a where mask is set, else b.
__m128 select(__m128 mask, __m128 a, __m128 b) {
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

// Four lanes of a 2-D vector.
struct Vec4x2 {
  __m128 x;
  __m128 y;
};

__m128 dot4(Vec4x2 a, Vec4x2 b) {
  return _mm_add_ps(_mm_mul_ps(a.x, b.x), _mm_mul_ps(a.y, b.y));
}
// rel_vel - s * rel_pos
Vec4x2 w_vector(Vec4x2 rel_vel, __m128 s, Vec4x2 rel_pos) {
  return {_mm_sub_ps(rel_vel.x, _mm_mul_ps(s, rel_pos.x)),
          _mm_sub_ps(rel_vel.y, _mm_mul_ps(s, rel_pos.y))};
}

// A case whose line has direction (unit.y, -unit.x) and u = scale * unit.
struct CircleCase {
  Vec4x2 unit;
  __m128 scale;
};

// Apart, nearest boundary the cutoff circle: unit w and combined_radius / tau - |w|.
CircleCase cutoff_case(Vec4x2 w, __m128 w_length_sq, __m128 radius, __m128 inv_th) {
  const __m128 w_length = _mm_sqrt_ps(w_length_sq);
  const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0F), w_length);
  return {{_mm_mul_ps(w.x, inv), _mm_mul_ps(w.y, inv)},
          _mm_sub_ps(_mm_mul_ps(radius, inv_th), w_length)};
}

// Overlapping: unit w from 1 / time step (a vanishing w separates along x by index order).
CircleCase overlap_case(Vec4x2 rel_pos, Vec4x2 rel_vel, __m128 radius, __m128 inv_dt,
                        __m128 self_first) {
  const __m128 one = _mm_set1_ps(1.0F);
  const Vec4x2 w = w_vector(rel_vel, inv_dt, rel_pos);
  const __m128 w_length = _mm_sqrt_ps(dot4(w, w));
  const __m128 inv = _mm_div_ps(one, w_length);
  const __m128 nonzero = _mm_cmpgt_ps(w_length, _mm_setzero_ps());
  const __m128 fallback_x = select(self_first, one, _mm_set1_ps(-1.0F));
  return {{select(nonzero, _mm_mul_ps(w.x, inv), fallback_x),
           select(nonzero, _mm_mul_ps(w.y, inv), _mm_setzero_ps())},
          _mm_sub_ps(_mm_mul_ps(radius, inv_dt), w_length)};
}

// Apart, nearest boundary a leg: the leg direction and u = (rel_vel . d) d - rel_vel.
void leg_case(Vec4x2 rel_pos, Vec4x2 rel_vel, Vec4x2 w, __m128 dist_sq, __m128 radius,
              __m128 radius_sq, Vec4x2& direction, Vec4x2& u) {
  const __m128 sign = _mm_set1_ps(-0.0F);
  const __m128 leg = _mm_sqrt_ps(_mm_sub_ps(dist_sq, radius_sq));
  const __m128 inv_dist_sq = _mm_div_ps(_mm_set1_ps(1.0F), dist_sq);
  const __m128 left = _mm_cmpgt_ps(
      _mm_sub_ps(_mm_mul_ps(rel_pos.x, w.y), _mm_mul_ps(rel_pos.y, w.x)), _mm_setzero_ps());
  const __m128 left_x = _mm_sub_ps(_mm_mul_ps(rel_pos.x, leg), _mm_mul_ps(rel_pos.y, radius));
  const __m128 left_y = _mm_add_ps(_mm_mul_ps(rel_pos.x, radius), _mm_mul_ps(rel_pos.y, leg));
  const __m128 right_x = _mm_add_ps(_mm_mul_ps(rel_pos.x, leg), _mm_mul_ps(rel_pos.y, radius));
  const __m128 right_y =
      _mm_add_ps(_mm_mul_ps(_mm_xor_ps(rel_pos.x, sign), radius), _mm_mul_ps(rel_pos.y, leg));
  direction = {select(left, _mm_mul_ps(left_x, inv_dist_sq),
                      _mm_xor_ps(_mm_mul_ps(right_x, inv_dist_sq), sign)),
               select(left, _mm_mul_ps(left_y, inv_dist_sq),
                      _mm_xor_ps(_mm_mul_ps(right_y, inv_dist_sq), sign))};
  const __m128 dot2 = dot4(rel_vel, direction);
  u = {_mm_sub_ps(_mm_mul_ps(dot2, direction.x), rel_vel.x),
       _mm_sub_ps(_mm_mul_ps(dot2, direction.y), rel_vel.y)};
}

// Lines are {point.x, point.y, direction.x, direction.y}: a 4x4 transpose writes four.
void store_lines(Vec4x2 point, Vec4x2 direction, Line* out) {
  static_assert(sizeof(Line) == 4 * sizeof(float));
  _MM_TRANSPOSE4_PS(point.x, point.y, direction.x, direction.y);
  float* dst = reinterpret_cast<float*>(out);
  _mm_storeu_ps(dst, point.x);
  _mm_storeu_ps(dst + 4, point.y);
  _mm_storeu_ps(dst + 8, direction.x);
  _mm_storeu_ps(dst + 12, direction.y);
}

// Four neighbours' lines, written to out[0..4): every lane evaluates agent_line's three cases
// and keeps its own. other = x, y, vx, vy and radius of the four neighbours.
void agent_lines4(const SelfParams& self, const __m128 other[5], __m128 self_first, Line* out) {
  const Vec4x2 velocity{_mm_set1_ps(self.velocity.x), _mm_set1_ps(self.velocity.y)};
  const Vec4x2 rel_pos{_mm_sub_ps(other[0], _mm_set1_ps(self.position.x)),
                       _mm_sub_ps(other[1], _mm_set1_ps(self.position.y))};
  const Vec4x2 rel_vel{_mm_sub_ps(velocity.x, other[2]), _mm_sub_ps(velocity.y, other[3])};
  const __m128 dist_sq = dot4(rel_pos, rel_pos);
  const __m128 radius = _mm_add_ps(_mm_set1_ps(self.radius_m), other[4]);
  const __m128 radius_sq = _mm_mul_ps(radius, radius);
  const __m128 apart = _mm_cmpgt_ps(dist_sq, radius_sq);

  const __m128 inv_th = _mm_set1_ps(self.inv_time_horizon);
  const Vec4x2 w = w_vector(rel_vel, inv_th, rel_pos);
  const __m128 w_length_sq = dot4(w, w);
  const __m128 dot1 = dot4(w, rel_pos);
  const __m128 on_cutoff =
      _mm_and_ps(_mm_cmplt_ps(dot1, _mm_setzero_ps()),
                 _mm_cmpgt_ps(_mm_mul_ps(dot1, dot1), _mm_mul_ps(radius_sq, w_length_sq)));
  const CircleCase cutoff = cutoff_case(w, w_length_sq, radius, inv_th);
  const CircleCase overlap =
      overlap_case(rel_pos, rel_vel, radius, _mm_set1_ps(self.inv_time_step), self_first);
  Vec4x2 leg_direction;
  Vec4x2 leg_u;
  leg_case(rel_pos, rel_vel, w, dist_sq, radius, radius_sq, leg_direction, leg_u);

  const Vec4x2 unit{select(apart, cutoff.unit.x, overlap.unit.x),
                    select(apart, cutoff.unit.y, overlap.unit.y)};
  const __m128 scale = select(apart, cutoff.scale, overlap.scale);
  const __m128 use_leg = _mm_andnot_ps(on_cutoff, apart);
  const Vec4x2 direction{select(use_leg, leg_direction.x, unit.y),
                         select(use_leg, leg_direction.y, _mm_xor_ps(unit.x, _mm_set1_ps(-0.0F)))};
  const Vec4x2 u{select(use_leg, leg_u.x, _mm_mul_ps(scale, unit.x)),
                 select(use_leg, leg_u.y, _mm_mul_ps(scale, unit.y))};
  const __m128 half = _mm_set1_ps(0.5F);
  const Vec4x2 point{_mm_add_ps(velocity.x, _mm_mul_ps(half, u.x)),
                     _mm_add_ps(velocity.y, _mm_mul_ps(half, u.y))};
  store_lines(point, direction, out);
}
#endif

}  // namespace

void agent_lines(const SelfParams& self, std::uint32_t self_index,
                 std::span<const AgentNeighbor> neighbors, const Vec2* positions,
                 const Vec2* velocities, const float* radii, Line* out) {
  std::size_t k = 0;
#ifdef __SSE2__
  for (; k + 4 <= neighbors.size(); k += 4) {
    alignas(16) float lanes[5][4];
    alignas(16) std::int32_t first[4];
    for (std::size_t m = 0; m < 4; ++m) {
      const std::uint32_t j = neighbors[k + m].index;
      lanes[0][m] = positions[j].x;
      lanes[1][m] = positions[j].y;
      lanes[2][m] = velocities[j].x;
      lanes[3][m] = velocities[j].y;
      lanes[4][m] = radii[j];
      first[m] = self_index < j ? -1 : 0;
    }
    const __m128 other[5] = {_mm_load_ps(lanes[0]), _mm_load_ps(lanes[1]), _mm_load_ps(lanes[2]),
                             _mm_load_ps(lanes[3]), _mm_load_ps(lanes[4])};
    const __m128 self_first =
        _mm_castsi128_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(first)));
    agent_lines4(self, other, self_first, out + k);
  }
#endif
  for (; k < neighbors.size(); ++k) {
    const std::uint32_t j = neighbors[k].index;
    out[k] = agent_line(self, positions[j], velocities[j], radii[j], self_index < j);
  }
}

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
