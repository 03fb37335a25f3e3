#pragma once
// Synthetic crowds with known parameters, for validating the estimator: ORCA agents with varied
// parameters cross a square from its four sides, their positions are recorded at the annotation
// rate of real data (2.5 fps by default) and perturbed with Gaussian measurement noise.
#include <array>
#include <cstdint>
#include <vector>

#include "pdm/common/motion_parameters.h"
#include "pdm/identify/tracks.h"

namespace pdm::identify {

/// The validation scene families (docs/identify.md, "Validation").
enum class SceneFamily {
  four_flows,        ///< four flows crossing a square from its sides
  crossing_jam,      ///< two perpendicular flows, dense enough to jam where they cross
  corridor,          ///< a bidirectional band (no walls) at 1-2 people per m^2
  entering_leaving,  ///< four flows, recorded only inside a view square (tracks start and end)
  standing_groups    ///< four flows around groups of people standing at their goal
};

struct SyntheticCrowdSettings {
  SceneFamily family = SceneFamily::four_flows;
  int agents = 40;          ///< split evenly over the four sides
  double side_m = 20.0;     ///< the square the four flows cross
  double stagger_m = 10.0;  ///< start depth behind each side, uniform in [0, stagger_m]
  double duration_s = 30.0;
  double sim_dt_s = 0.1;       ///< simulator step
  int record_every = 4;        ///< record every n-th step (0.4 s = 2.5 fps with the defaults)
  double noise_m = 0.05;       ///< sigma of the Gaussian noise added to recorded positions
  float max_speed_mps = 2.5F;  ///< scenario setting shared by all agents
  std::uint64_t seed = 1;      ///< parameters, start positions and noise
};

struct SyntheticCrowd {
  TrackSet tracks;                      ///< noisy, subsampled; track id = agent index
  std::vector<MotionParameters> truth;  ///< per agent (= per track), in the study box
  /// Per agent: simulated time (s) during which its ORCA velocity differed from its (speed-capped)
  /// preferred velocity by more than 0.1 m/s, i.e. it was avoiding someone.
  std::vector<double> interaction_s;
  /// Per agent: simulated time walking unobstructed (velocity within 0.1 m/s of the preferred),
  /// counted only inside the view for entering_leaving.
  std::vector<double> free_walking_s;
  std::vector<bool> standing;                ///< per agent: stands at its goal (standing_groups)
  std::vector<std::array<double, 2>> goals;  ///< per agent: its goal (x, y) in metres
};

/// Parameters drawn uniformly from the study box (Max Neighbors rounded); deterministic per seed.
SyntheticCrowd simulate_synthetic_crowd(const SyntheticCrowdSettings& settings);

}  // namespace pdm::identify
