#pragma once
// The yardstick "as good as these data allow" for the dominance of one walker: the brute-force
// posterior over a grid of the whole study box of the four interaction parameters, given
// everything but them exactly (the noise-free states of every agent at the simulator's step,
// their true radii, the walker's true goal and preferred speed). Each interval between two
// observations of the walker is rolled out with ORCA from its exact state among the others'
// exact states, and the Gaussian likelihood of the observed position scores every cell. Used by
// the validation families (tests/identify/families_test.cpp) and usable by any simulation that
// knows the truth (e.g. the navigation experiments' oracle estimator).
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "pdm/regression/model.h"

namespace pdm::identify {

/// Exact states of every agent of a simulation at a fixed step.
struct ExactCrowd {
  double step_s = 0.1;                                        ///< time between two recorded states
  std::vector<std::vector<std::array<double, 2>>> positions;  ///< [agent][step], metres
  std::vector<double> radius_m;                               ///< true radius per agent
  double max_speed_mps = 2.5;                                 ///< ORCA speed cap
};

/// The observed positions of the walker at times that are multiples of ExactCrowd::step_s
/// (time 0 = step 0), with their measurement noise.
struct OracleObservations {
  std::vector<double> times_s;
  std::vector<std::array<double, 2>> positions;
  double sigma_m = 0.05;
};

/// Posterior-mean dominance of `agent` under `model` (its preferred speed fixed at the truth),
/// once per observation set; all sets must have the same times (the roll-outs are shared).
/// Intervals that end past the recorded states are not used. Throws InputError for an agent out
/// of range, sets of different times, or sigma_m <= 0.
std::vector<double> oracle_dominance(const regression::Model& model, const ExactCrowd& crowd,
                                     std::size_t agent, std::array<double, 2> goal,
                                     double preferred_speed_mps,
                                     std::span<const OracleObservations> observation_sets);

}  // namespace pdm::identify
