#include "pdm/navigation/complementary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/text.h"

namespace pdm::navigation {
namespace {

constexpr std::size_t kMaxNeighborsIndex = 1;

struct Box {
  MotionParameters lo{};
  MotionParameters hi{};
};

double dot(const MotionParameters& a, const MotionParameters& b) {
  double s = 0.0;
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    s += a[k] * b[k];
  return s;
}

double cost_of(const MotionParameters& x, const MotionParameters& x0, const MotionParameters& w) {
  double c = 0.0;
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    c += w[k] * (x[k] - x0[k]) * (x[k] - x0[k]);
  return c;
}

// Physical limits intersected with the paper's table, in normalised units.
Box normalized_box(const RobotProfile& robot) {
  Box box;
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const auto& info = kMotionParameters[k];
    const double lo = std::max(robot.lower[k], info.min);
    const double hi = std::min(robot.upper[k], info.max);
    box.lo[k] = (lo - info.default_value) / info.half_range();
    box.hi[k] = (hi - info.default_value) / info.half_range();
  }
  return box;
}

struct RelaxedResult {
  MotionParameters x{};
  double multiplier = 0.0;
  bool reachable = true;
  double reach_min = 0.0;
  double reach_max = 0.0;
};

MotionParameters x_of_lambda(double lambda, const MotionParameters& d, const MotionParameters& x0,
                             const MotionParameters& w, const Box& box) {
  MotionParameters x{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    x[k] = std::clamp(x0[k] - lambda * d[k] / w[k], box.lo[k], box.hi[k]);
  return x;
}

// min sum w (x - x0)^2 s.t. d·x = target, lo <= x <= hi. The KKT point is x(lambda) =
// clamp(x0 - lambda d / w); g(lambda) = d·x(lambda) is piecewise linear and non-increasing, with
// breakpoints where a component meets a bound, so the root is found exactly on one segment.
RelaxedResult solve_relaxed(const MotionParameters& d, const MotionParameters& x0,
                            const MotionParameters& w, const Box& box, double target) {
  RelaxedResult r;
  MotionParameters x_max{};
  MotionParameters x_min{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const double fixed = std::clamp(x0[k], box.lo[k], box.hi[k]);
    x_max[k] = d[k] > 0 ? box.hi[k] : d[k] < 0 ? box.lo[k] : fixed;
    x_min[k] = d[k] > 0 ? box.lo[k] : d[k] < 0 ? box.hi[k] : fixed;
  }
  r.reach_max = dot(d, x_max);
  r.reach_min = dot(d, x_min);
  if (target >= r.reach_max || target <= r.reach_min) {
    const bool high = target >= r.reach_max;
    r.x = high ? x_max : x_min;
    const double edge = high ? r.reach_max : r.reach_min;
    // Within rounding of an edge counts as reached (the edge point satisfies it).
    r.reachable = std::abs(target - edge) <= 1e-12 * (1.0 + std::abs(target));
    r.multiplier =
        high ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    if (r.reach_max == r.reach_min) r.multiplier = 0.0;
    return r;
  }

  std::vector<double> breaks;
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    if (d[k] == 0.0) continue;
    breaks.push_back((x0[k] - box.lo[k]) * w[k] / d[k]);
    breaks.push_back((x0[k] - box.hi[k]) * w[k] / d[k]);
  }
  std::sort(breaks.begin(), breaks.end());
  // g(breaks.front()) = reach_max and g(breaks.back()) = reach_min, so a bracketing pair exists.
  std::size_t seg = 0;
  while (seg + 1 < breaks.size() && dot(d, x_of_lambda(breaks[seg + 1], d, x0, w, box)) > target)
    ++seg;
  const double lambda_mid =
      seg + 1 < breaks.size() ? 0.5 * (breaks[seg] + breaks[seg + 1]) : breaks[seg];
  // On the segment the free set is fixed; solve the linear equation for lambda on it directly.
  double free_curvature = 0.0;
  double rest = 0.0;
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const double v = x0[k] - lambda_mid * d[k] / w[k];
    if (d[k] != 0.0 && v > box.lo[k] && v < box.hi[k]) {
      free_curvature += d[k] * d[k] / w[k];
      rest += d[k] * x0[k];
    } else {
      rest += d[k] * std::clamp(v, box.lo[k], box.hi[k]);
    }
  }
  r.multiplier = free_curvature > 0.0 ? (rest - target) / free_curvature : breaks[seg];
  r.x = x_of_lambda(r.multiplier, d, x0, w, box);
  return r;
}

bool same_up_to_rounding(double a, double b) {
  return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b));
}

std::string fmt3(double v) {
  return format_fixed(v, 3);
}

}  // namespace

regression::ModelCoefficients table_coefficients(const regression::Model& model) {
  regression::ModelCoefficients t;
  t.intercept = model.coefficients.intercept;
  if (!std::isfinite(t.intercept))
    throw InputError(model.source, 0, "intercept", "expected a finite number");
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const auto& info = kMotionParameters[k];
    const double d = model.coefficients.d[k];
    const double m = model.defaults[k];
    const double h = model.half_ranges[k];
    const std::string key(info.key);
    if (!std::isfinite(d)) throw InputError(model.source, 0, "coefficients." + key, "not finite");
    if (!std::isfinite(m) || !std::isfinite(h) || h <= 0.0)
      throw InputError(model.source, 0, "normalisation." + key,
                       "expected a finite default and a half range > 0");
    const double g = info.half_range();
    // The table's normalisation (to the rounding of its half ranges, e.g. (2.2 - 1.2) / 2 is not
    // exactly the 0.5 a model file holds): the coefficients are used as they are.
    if (same_up_to_rounding(m, info.default_value) && same_up_to_rounding(h, g)) {
      t.d[k] = d;
      continue;
    }
    t.d[k] = d * g / h;
    t.intercept += d * (info.default_value - m) / h;
  }
  return t;
}

std::optional<double> desired_dominance(std::span<const ObservedPedestrian> pedestrians,
                                        const DesiredDominanceWeighting& weighting) {
  double sum_w = 0.0;
  double sum = 0.0;
  for (const auto& p : pedestrians) {
    double w = 1.0;
    if (weighting.distance_scale_m > 0.0) w *= std::exp(-p.distance_m / weighting.distance_scale_m);
    if (weighting.field_of_view_rad > 0.0 &&
        std::abs(p.bearing_rad) > 0.5 * weighting.field_of_view_rad)
      w *= weighting.outside_weight;
    sum_w += w;
    sum += w * (1.0 - std::clamp(p.dominance, 0.0, 1.0));
  }
  if (sum_w <= 0.0) return std::nullopt;
  return sum / sum_w;
}

void validate(const RobotProfile& robot) {
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const auto& info = kMotionParameters[k];
    const std::string key(info.key);
    if (!std::isfinite(robot.weights[k]) || robot.weights[k] <= 0.0)
      throw InputError("", 0, "weights." + key,
                       "expected a finite number > 0, got " + format_double(robot.weights[k]));
    if (!std::isfinite(robot.nominal[k]))
      throw InputError("", 0, "nominal." + key, "expected a finite number");
    if (!std::isfinite(robot.lower[k]) || !std::isfinite(robot.upper[k]))
      throw InputError("", 0, "limits." + key, "expected finite limits");
    const double lo = std::max(robot.lower[k], info.min);
    const double hi = std::min(robot.upper[k], info.max);
    if (lo > hi)
      throw InputError("", 0, "limits." + key,
                       "limits [" + format_double(robot.lower[k]) + ", " +
                           format_double(robot.upper[k]) + "] do not meet the parameter range [" +
                           format_double(info.min) + ", " + format_double(info.max) + "]");
    if (k == kMaxNeighborsIndex && robot.integer_max_neighbors && std::ceil(lo) > std::floor(hi))
      throw InputError("", 0, "limits." + key, "no integer inside the limits");
  }
}

namespace {

/// The complementary-parameter QP of one call, in normalised units.
struct Problem {
  regression::ModelCoefficients model;  ///< restated in the table's normalisation
  MotionParameters x0{};                ///< the robot's nominal parameters
  MotionParameters weights{};
  Box box;
  double desired = 0.0;  ///< d_des
  double target = 0.0;   ///< d_des - intercept, what D · x must reach
};

ComplementarySolution finish(const Problem& p, const RelaxedResult& r, const Box& used) {
  ComplementarySolution s;
  s.normalized = r.x;
  s.parameters = denormalize_motion_parameters(r.x);
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    // Keep the physical value inside its limits despite the round trip through x.
    const double lo =
        kMotionParameters[k].default_value + used.lo[k] * kMotionParameters[k].half_range();
    const double hi =
        kMotionParameters[k].default_value + used.hi[k] * kMotionParameters[k].half_range();
    s.parameters[k] = std::clamp(s.parameters[k], std::min(lo, hi), std::max(lo, hi));
  }
  s.requested_dominance = p.desired;
  s.achieved_dominance = p.model.intercept + dot(p.model.d, r.x);
  s.reachable = r.reachable;
  s.cost = cost_of(r.x, p.x0, p.weights);
  s.multiplier = r.multiplier;
  return s;
}

// Reachable beats unreachable; then the cheaper reachable one, or the one nearer d_des.
bool better(const ComplementarySolution& s, const ComplementarySolution& chosen, double desired) {
  const double gap = std::abs(s.achieved_dominance - desired);
  const double best_gap = std::abs(chosen.achieved_dominance - desired);
  return s.reachable != chosen.reachable ? s.reachable
         : s.reachable                   ? s.cost < chosen.cost
         : gap != best_gap               ? gap < best_gap
                                         : s.cost < chosen.cost;
}

// Max Neighbors is an integer: every admissible integer (at most 40) is tried with the other
// four solved exactly; the cheapest one that reaches d_des wins (nearest reach otherwise).
ComplementarySolution solve_integer_neighbors(const Problem& p, const RobotProfile& robot) {
  const auto& info = kMotionParameters[kMaxNeighborsIndex];
  const double lo = std::max(robot.lower[kMaxNeighborsIndex], info.min);
  const double hi = std::min(robot.upper[kMaxNeighborsIndex], info.max);
  std::optional<ComplementarySolution> chosen;
  double reach_min = std::numeric_limits<double>::infinity();
  double reach_max = -std::numeric_limits<double>::infinity();
  for (double n = std::ceil(lo); n <= std::floor(hi); n += 1.0) {
    Box fixed = p.box;
    fixed.lo[kMaxNeighborsIndex] = fixed.hi[kMaxNeighborsIndex] =
        (n - info.default_value) / info.half_range();
    const RelaxedResult r = solve_relaxed(p.model.d, p.x0, p.weights, fixed, p.target);
    reach_min = std::min(reach_min, r.reach_min);
    reach_max = std::max(reach_max, r.reach_max);
    ComplementarySolution s = finish(p, r, fixed);
    s.parameters[kMaxNeighborsIndex] = n;
    if (!chosen || better(s, *chosen, p.desired)) chosen = s;
  }
  ComplementarySolution best = *chosen;
  best.reachable_min = reach_min + p.model.intercept;
  best.reachable_max = reach_max + p.model.intercept;
  return best;
}

}  // namespace

ComplementarySolution solve_complementary(const regression::Model& pdm_model,
                                          const RobotProfile& robot, double desired) {
  Problem p;
  p.model = table_coefficients(pdm_model);
  validate(robot);
  if (!std::isfinite(desired)) throw InputError("", 0, "d_des", "expected a finite dominance");
  p.x0 = normalize_motion_parameters(robot.nominal);
  p.weights = robot.weights;
  p.box = normalized_box(robot);
  p.desired = desired;
  p.target = desired - p.model.intercept;

  ComplementarySolution best;
  if (robot.integer_max_neighbors) {
    best = solve_integer_neighbors(p, robot);
  } else {
    const RelaxedResult relaxed = solve_relaxed(p.model.d, p.x0, p.weights, p.box, p.target);
    best = finish(p, relaxed, p.box);
    best.reachable_min = relaxed.reach_min + p.model.intercept;
    best.reachable_max = relaxed.reach_max + p.model.intercept;
  }
  if (!best.reachable)
    best.note = "d_des " + fmt3(desired) + " is outside the reachable range [" +
                fmt3(best.reachable_min) + ", " + fmt3(best.reachable_max) +
                "] inside the robot's limits; using " + fmt3(best.achieved_dominance);
  return best;
}

}  // namespace pdm::navigation
