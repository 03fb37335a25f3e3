#pragma once
// Online Bayesian estimation of the five motion parameters of every observed pedestrian, and
// their dominance under a PDM model (docs/identify.md explains the method and its settings).
//
// Method (per pedestrian; docs/identify.md): a split filter.
//  * Kinematics and preferred speed: an ensemble adjustment Kalman filter (serial EAKF, no
//    perturbed observations) over [position, velocity, preferred direction, preferred speed].
//    Its members walk at their preferred velocity (a random-walk direction); the walking speed
//    identifies the preferred speed, as far as the walker is not held back by neighbours (the
//    gains into the preferred velocity are scaled by 1 - P(interacting)).
//  * Interaction parameters (neighbour distance, max neighbours, planning horizon, radius): a
//    deterministic grid posterior over the study box. Neighbour distance and max neighbours act
//    through the neighbour set only, so each step predicts every distinct neighbour set once per
//    (horizon, radius) cell from the EAKF's mean state; a tempered Student-t likelihood of the
//    observed position (an explicit model-error term) is added to each cell, forgotten with time
//    constant window_s. Evidence only counts at steps where some prediction deviates from free
//    walking, so a pedestrian who met nobody keeps the prior.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pdm/common/motion_parameters.h"
#include "pdm/identify/tracks.h"
#include "pdm/regression/model.h"

namespace pdm {
class Progress;
}

namespace pdm::identify {

/// Where the filter looks for each parameter (in the order of pdm/common/motion_parameters.h).
/// Wider than the study box so that real pedestrians (slower than the study's 1.2 m/s minimum, say)
/// are representable; dominance is computed from values clamped to the study box, and estimates
/// outside it are flagged.
struct ParameterSupport {
  MotionParameters min{2.0, 1.0, 0.5, 0.15, 0.3};
  MotionParameters max{32.0, 40.0, 26.0, 2.2, 2.6};
};

/// The prior of the parameters: uniform over this box (inside the support). Default: the study's
/// box for the four interaction parameters — the domain on which the PDM model was fitted and the
/// population its stimuli were drawn from; those parameters are seldom identified, so for many
/// pedestrians the dominance is the prior's — and the support's range for the preferred speed,
/// which a few seconds of walking identify (real walkers are often slower than 1.2 m/s).
struct ParameterPrior {
  MotionParameters min{3.0, 1.0, 1.0, 0.3, 0.3};
  MotionParameters max{30.0, 40.0, 24.0, 2.0, 2.6};
};

struct EstimatorSettings {
  int kinematic_members = 12;  ///< EAKF members per pedestrian
  /// Cells of the deterministic interaction-parameter grid per axis (equal prior mass each;
  /// max neighbours uses fixed integer ranges 1, 2, 3-4, 5-7, 8-12, 13-20, 21-30, 31-40).
  int neighbour_distance_cells = 5;
  int horizon_cells = 10;
  int radius_cells = 5;
  /// Student-t degrees of freedom of the position likelihood (heavy tails: a step the model
  /// cannot explain costs each cell at most logarithmically; 0 = Gaussian).
  double model_error_dof = 4.0;
  /// Power of each step's likelihood (tempering, in (0, 1]): ORCA's errors on real or noisy
  /// tracks are correlated from step to step, so a step carries less than one independent
  /// step's evidence.
  double evidence_weight = 0.07;
  double measurement_noise_m = 0.1;   ///< sigma of the observed positions
  double velocity_noise_mps = 0.12;   ///< process noise on velocity per annotation step
  double position_noise_m = 0.02;     ///< process noise on position per annotation step
  double direction_noise_rad = 0.08;  ///< random walk of the preferred direction per step
  double window_s = 20.0;             ///< evidence memory (forgetting time constant)
  double model_error_m = 0.2;  ///< scale of the ORCA-vs-walker prediction error per 0.4 s step
  double interaction_threshold_mps = 0.1;  ///< ORCA deviation that counts as "interacting"
  /// The preferred speed and direction learn from a step as far as the walker is probably not
  /// held back by more than this: the posterior probability of an ORCA deviation above it
  /// scales the Kalman gain down (m/s; a smaller deviation is within the model error).
  double held_back_threshold_mps = 0.75;
  /// While neighbours probably change the walker's velocity (p_interacting, at
  /// interaction_threshold_mps), the preferred-speed spread relaxes toward the prior's with
  /// this time constant besides window_s: the speed interval stays wide until free walking is
  /// seen (s; 0 = only window_s).
  double held_spread_s = 4.0;
  float max_speed_mps = 2.5F;     ///< ORCA speed cap (a scenario setting, not estimated)
  double model_step_s = 0.4;      ///< longest ORCA step; longer intervals are sub-stepped
  double identified_ratio = 0.7;  ///< posterior/prior sd below this (with evidence) = identified
  int min_informative_steps = 3;  ///< steps with evidence needed before "identified"
  std::uint64_t seed = 1;         ///< per pedestrian stream = hash(seed, id)
  int threads = 1;                ///< results do not depend on it
  ParameterSupport support;
  ParameterPrior prior;
  /// Walking/standing switching model: a pedestrian who stands still (arrived at a goal,
  /// waiting) is tracked with zero velocity, and those steps inform neither the preferred speed
  /// and direction nor the interaction parameters. false: always the walker.
  bool standing_mode = true;
  /// On a walking -> standing change the preferred speed is taken back to its value this long
  /// before the first standing step (undoes the slow-down before a stop; 0 = not at all).
  double stop_lookback_s = 1.5;
  double mode_change_s = 10.0;  ///< mean time between walking/standing changes (switch prior)
  /// false (default): the EAKF members walk at their preferred velocity and the grid alone
  /// carries the ORCA interactions; true: the members also move with ORCA among the neighbours
  /// (posterior-mean settings) when the grid says that neighbours change the velocity.
  bool orca_kinematics = false;
};

/// What the data said about one parameter.
enum class Identifiability {
  none,       ///< no step where the parameter could act (posterior = prior)
  weak,       ///< some evidence, but the spread stayed close to the prior's
  identified  ///< spread clearly below the prior's
};
std::string_view identifiability_name(Identifiability value);

struct ParameterEstimate {
  double mean = 0;      ///< posterior mean (parameter units)
  double sd = 0;        ///< posterior standard deviation
  double low = 0;       ///< 5 % posterior quantile
  double high = 0;      ///< 95 % posterior quantile
  double prior_sd = 0;  ///< the prior's standard deviation, for comparison
  int informative_steps = 0;
  Identifiability identifiability = Identifiability::none;
  bool outside_study_box = false;  ///< mean outside the study's [min, max]
};

struct PedestrianEstimate {
  std::int64_t id = 0;
  std::size_t frames_seen = 0;
  double first_time_s = 0;
  double last_time_s = 0;
  std::array<ParameterEstimate, kMotionParameterCount> parameters;
  double dominance = 0;  ///< posterior mean of clamp01(model(clamp_to_study_box(P)))
  double dominance_sd = 0;
  double dominance_low = 0;   ///< 5 % posterior quantile
  double dominance_high = 0;  ///< 95 % posterior quantile
  double mean_speed_mps = 0;  ///< observed, from consecutive positions
};

/// Dominance of one pedestrian at one annotated frame (after that frame's update).
struct FrameDominance {
  std::size_t frame_index = 0;
  std::int64_t id = 0;
  double x_m = 0;
  double y_m = 0;
  double dominance = 0;
  double dominance_sd = 0;
};

/// Wall-clock costs, in the paper's timing-table layout (not written to compared outputs).
struct IdentifyTiming {
  std::size_t pedestrians = 0;
  std::size_t frames = 0;
  double motion_model_s_per_frame = 0;  ///< estimation (ORCA predict + update), mean per frame
  double dominance_s_per_frame = 0;     ///< dominance for all active pedestrians, mean per frame
  std::uint64_t orca_evaluations = 0;
  int threads = 1;
};

struct IdentifyResult {
  std::vector<PedestrianEstimate> pedestrians;  ///< sorted by id
  std::vector<FrameDominance> frames;           ///< sorted by frame, then id
  IdentifyTiming timing;
};

/// Runs the estimator over all tracks: a loop over a Tracker (tracker.h) fed frame by frame, so
/// input denser than kAnnotationStepS is thinned to it; FrameDominance::frame_index indexes
/// tracks.frames. Deterministic for given inputs and settings.seed, independent of
/// settings.threads. Throws InputError for invalid settings or a malformed TrackSet (frame index
/// out of range, times not increasing, non-finite positions, an id twice in a frame).
IdentifyResult identify_tracks(const TrackSet& tracks, const regression::Model& model,
                               const EstimatorSettings& settings, Progress* progress = nullptr);

/// Dominance of parameter values under `model`: values clamped to the study box, d clamped to
/// [0, 1] (the quantity the estimator reports for each ensemble member).
double dominance_of(const regression::Model& model, const MotionParameters& parameters);

}  // namespace pdm::identify
