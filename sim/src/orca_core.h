#pragma once
// ORCA building blocks with RVO2's float32 arithmetic: half-plane ("line") construction for agents
// and obstacle edges, and the incremental linear programs. Every expression keeps the reference
// library's evaluation order (docs/simulator.md); reordering a sum changes the bits.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "agent_tree.h"
#include "geometry.h"
#include "obstacle_tree.h"
#include "pdm/sim/vector2.h"

namespace pdm::sim::detail {

/// A directed line; the permitted half-plane is on its left.
struct Line {
  Vec2 point;
  Vec2 direction;  ///< unit length
};

/// What one agent needs to build its half-planes, with the reciprocals RVO2 precomputes.
struct SelfParams {
  Vec2 position;
  Vec2 velocity;
  Vec2 pref_velocity;
  float radius_m = 0.0F;           ///< against agents
  float obstacle_radius_m = 0.0F;  ///< against obstacles (RVO2: the same radius)
  float max_speed_mps = 0.0F;
  float inv_time_horizon = 0.0F;       ///< 1 / timeHorizon [1/s]
  float inv_time_horizon_obst = 0.0F;  ///< 1 / timeHorizonObst [1/s]
  float inv_time_step = 0.0F;          ///< 1 / dt [1/s]
};

/// ORCA half-plane induced by one neighbouring agent (reciprocity 1/2). `self_first` (self has
/// the lower index) only breaks the symmetry of the degenerate coincident case.
inline Line agent_line(const SelfParams& self, Vec2 other_position, Vec2 other_velocity,
                       float other_radius_m, bool self_first = true) {
  const Vec2 rel_pos = other_position - self.position;
  const Vec2 rel_vel = self.velocity - other_velocity;
  const float dist_sq = abs_sq(rel_pos);
  const float combined_radius = self.radius_m + other_radius_m;
  const float combined_radius_sq = sqr(combined_radius);

  Line line;
  Vec2 u;
  if (dist_sq > combined_radius_sq) {
    // Vector from the cutoff centre to the relative velocity.
    const Vec2 w = rel_vel - self.inv_time_horizon * rel_pos;
    const float w_length_sq = abs_sq(w);
    const float dot1 = dot(w, rel_pos);
    if (dot1 < 0.0F && sqr(dot1) > combined_radius_sq * w_length_sq) {
      // Nearest boundary is the cutoff circle.
      const float w_length = std::sqrt(w_length_sq);
      const Vec2 unit_w = w / w_length;
      line.direction = Vec2(unit_w.y, -unit_w.x);
      u = (combined_radius * self.inv_time_horizon - w_length) * unit_w;
    } else {
      const float leg = std::sqrt(dist_sq - combined_radius_sq);
      if (det(rel_pos, w) > 0.0F) {
        line.direction = Vec2(rel_pos.x * leg - rel_pos.y * combined_radius,
                              rel_pos.x * combined_radius + rel_pos.y * leg) /
                         dist_sq;
      } else {
        line.direction = -Vec2(rel_pos.x * leg + rel_pos.y * combined_radius,
                               -rel_pos.x * combined_radius + rel_pos.y * leg) /
                         dist_sq;
      }
      const float dot2 = dot(rel_vel, line.direction);
      u = dot2 * line.direction - rel_vel;
    }
  } else {
    // Already overlapping: resolve within one time step instead of the horizon.
    const Vec2 w = rel_vel - self.inv_time_step * rel_pos;
    const float w_length = abs(w);
    // RVO2 divides by zero here (NaN for ever after) when w vanishes, e.g. two agents at the
    // same point with the same velocity. We separate them along x instead, the lower index
    // moving towards +x; every other case keeps RVO2's bits.
    const Vec2 unit_w = w_length > 0.0F ? w / w_length : Vec2(self_first ? 1.0F : -1.0F, 0.0F);
    line.direction = Vec2(unit_w.y, -unit_w.x);
    u = (combined_radius * self.inv_time_step - w_length) * unit_w;
  }
  line.point = self.velocity + 0.5F * u;
  return line;
}

/// agent_line for each of `neighbors` (agent indices into the state arrays), into out[0..n):
/// out[k] = agent_line(self, positions[j], velocities[j], radii[j], self_index < j) for
/// j = neighbors[k].index, bit for bit. With SSE2 four neighbours share one pass: every lane
/// evaluates all three cases with the scalar code's operations and keeps its own case.
void agent_lines(const SelfParams& self, std::uint32_t self_index,
                 std::span<const AgentNeighbor> neighbors, const Vec2* positions,
                 const Vec2* velocities, const float* radii, Line* out);

/// Appends the obstacle half-planes for `edges` (first vertex of each edge, nearest first).
void add_obstacle_lines(const SelfParams& self, std::span<const ObstacleNeighbor> edges,
                        std::span<const ObstacleVertex> vertices, std::vector<Line>& lines);

/// linearProgram2: the point closest to `opt` (or furthest along `opt` when `direction_opt`)
/// within the disc of `radius` and left of every line. Returns the index of the first line at
/// which the program is infeasible, or lines.size() on success; `result` holds the best point.
std::size_t linear_program2(std::span<const Line> lines, float radius, Vec2 opt, bool direction_opt,
                            Vec2& result);

/// linearProgram3: the fallback when linear_program2 failed at `begin_line`. Obstacle lines
/// (the first `num_obstacle_lines`) stay hard; penetration into agent lines is minimised.
void linear_program3(std::span<const Line> lines, std::size_t num_obstacle_lines,
                     std::size_t begin_line, float radius, Vec2& result,
                     std::vector<Line>& proj_scratch);

/// Both programs as RVO2's Agent::computeNewVelocity runs them.
inline Vec2 solve_velocity(std::span<const Line> lines, std::size_t num_obstacle_lines,
                           float max_speed_mps, Vec2 pref_velocity,
                           std::vector<Line>& proj_scratch) {
  Vec2 result;
  const std::size_t fail = linear_program2(lines, max_speed_mps, pref_velocity, false, result);
  if (fail < lines.size()) {
    linear_program3(lines, num_obstacle_lines, fail, max_speed_mps, result, proj_scratch);
  }
  return result;
}

}  // namespace pdm::sim::detail
