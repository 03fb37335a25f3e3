#pragma once
// Complementary robot parameters (paper, "Socially-Aware Robot Navigation"; docs/navigation.md §1):
//   d_des = mean_i (1 - d_i)                       (optionally weighted, the paper's future work)
//   P_des = argmin c_robot(P)  s.t.  D · x(P) = d_des,  P inside the parameter box,
// with c_robot(P) = sum_k w_k (x_k - x0_k)^2 in normalised units x = (P - default) / half_range.
// The problem is a QP with one equality and box bounds; it is solved exactly by a breakpoint
// search over the Lagrange multiplier (see docs/navigation.md).
#include <optional>
#include <span>
#include <string>

#include "pdm/common/motion_parameters.h"
#include "pdm/regression/model.h"

namespace pdm::navigation {

/// A PDM model's pooled linear form d = intercept + D · x restated in the normalisation of the
/// paper's parameter table (kMotionParameters), in which the robot's cost is defined: a model
/// file with its own defaults m and half ranges h gives D'_k = D_k g_k / h_k and
/// b' = b + sum_k D_k (t_k - m_k) / h_k (t, g: the table's defaults and half ranges). For a model
/// with the table's normalisation (the paper's, every `pdm fit` model; equal to 1e-12 relative,
/// the rounding of the table's half ranges) D' = D and b' = b exactly. The model itself is
/// evaluated with regression::Model::predict; this restatement is what the QP below needs.
/// Throws pdm::InputError naming the model when a coefficient, default or half range is not
/// finite or a half range is not > 0.
regression::ModelCoefficients table_coefficients(const regression::Model& model);

/// Optional weighting of pedestrians when forming d_des (the paper weights all equally).
struct DesiredDominanceWeighting {
  double distance_scale_m = 0.0;  ///< > 0: weight exp(-distance / scale); 0: distance ignored
  double field_of_view_rad =
      0.0;  ///< > 0: pedestrians outside +-fov/2 of the heading get `outside_weight`
  double outside_weight =
      0.25;  ///< weight factor for pedestrians outside the field of view, in [0, 1]
};

struct ObservedPedestrian {
  double dominance = 0.0;    ///< PDM dominance; clamped to [0, 1] before use
  double distance_m = 0.0;   ///< distance from the robot
  double bearing_rad = 0.0;  ///< angle between the robot's heading and the pedestrian, in [-pi, pi]
};

/// d_des = sum_i w_i (1 - clamp(d_i, 0, 1)) / sum_i w_i; w_i = 1 without weighting.
/// Returns nullopt when there are no pedestrians (or all weights are zero).
std::optional<double> desired_dominance(std::span<const ObservedPedestrian> pedestrians,
                                        const DesiredDominanceWeighting& weighting = {});

/// The robot: its nominal parameters, the cost weights and its mechanical limits.
struct RobotProfile {
  MotionParameters nominal = default_motion_parameters();  ///< P0, the robot's preferred settings
  MotionParameters weights{1.0, 1.0, 1.0, 1.0, 1.0};       ///< w_k > 0 on normalised units
  MotionParameters lower = {kMotionParameters[0].min, kMotionParameters[1].min,
                            kMotionParameters[2].min, kMotionParameters[3].min,
                            kMotionParameters[4].min};  ///< hard lower limits (physical units)
  MotionParameters upper = {kMotionParameters[0].max, kMotionParameters[1].max,
                            kMotionParameters[2].max, kMotionParameters[3].max,
                            kMotionParameters[4].max};  ///< hard upper limits (physical units)
  bool integer_max_neighbors = true;  ///< round Max Neighbors and re-solve the other four
};

/// Throws pdm::InputError naming the field when weights are not > 0, limits are not finite, a
/// limit box is empty, or it does not meet the paper's parameter table.
void validate(const RobotProfile& robot);

struct ComplementarySolution {
  MotionParameters parameters{};     ///< P_des, physical units, inside the limits
  MotionParameters normalized{};     ///< x(P_des)
  double requested_dominance = 0.0;  ///< d_des as asked
  double achieved_dominance = 0.0;   ///< D · x(P_des) (+ intercept)
  bool reachable = true;       ///< false: d_des outside [min, max] reachable inside the limits
  double reachable_min = 0.0;  ///< smallest dominance the limits allow
  double reachable_max = 0.0;  ///< largest dominance the limits allow
  double cost = 0.0;           ///< sum_k w_k (x_k - x0_k)^2
  double multiplier = 0.0;     ///< Lagrange multiplier of the equality
  std::string note;            ///< one line when unreachable or rounding changed things
};

/// Solves the complementary-parameter QP exactly. When d_des cannot be reached inside the
/// limits, returns the cost-optimal point at the nearest reachable dominance, reachable=false.
/// `model`: regression::paper_model(), regression::load_model("model.json"), ...
ComplementarySolution solve_complementary(const regression::Model& model, const RobotProfile& robot,
                                          double desired_dominance);

}  // namespace pdm::navigation
