#pragma once
// The per-pedestrian filter of the estimator (estimator.cpp), stepped by the Tracker's frame loop
// (tracker.cpp): one Filter per pedestrian, a FilterEngine with the settings and the model that
// starts, steps and summarises them. Private to identify.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pdm/common/random.h"
#include "pdm/identify/estimator.h"
#include "pdm/sim/orca.h"
#include "spatial_index.h"

namespace pdm::identify::detail {

inline constexpr std::size_t kP = kMotionParameterCount;
// EAKF state: position, velocity, preferred direction, preferred speed.
inline constexpr std::size_t kPx = 0, kPy = 1, kVx = 2, kVy = 3, kDir = 4, kSpeed = 5, kKin = 6;
// Interaction parameters: neighbour distance, max neighbours, planning horizon, radius (the
// first four of the motion parameters, MotionParameters order); the fifth is the preferred speed.
inline constexpr std::size_t kTheta = 4;
inline constexpr std::size_t kNeighbourDistance = 0, kMaxNeighbours = 1, kHorizon = 2, kRadius = 3,
                             kPreferredSpeed = 4;
inline constexpr std::size_t kMaxCandidates = 40;  // the support's largest max_neighbors
inline constexpr std::size_t kSpeedHistory = 16;   // walking steps remembered (>= 1.5 s at 0.1 s)

/// The pedestrians observed at one kept frame (sorted by id), as the neighbours of the next one.
/// The pedestrians observed at one kept frame (sorted by id), as the neighbours of the next one.
struct Snapshot {
  std::vector<double> xs, ys;
  std::vector<float> vx, vy, radius;
  void clear() { xs.clear(), ys.clear(), vx.clear(), vy.clear(), radius.clear(); }
};

/// No snapshot entry (a pedestrian who was not observed at the previous kept frame).
inline constexpr std::uint32_t kNoEntry = 0xFFFFFFFFu;

/// Bits of Filter::deviates: a cell's prediction deviates from free walking by more than
/// interaction_threshold_mps (kInteracts) / held_back_threshold_mps (kHeldBack).
inline constexpr unsigned char kInteracts = 1, kHeldBack = 2;

struct Filter {
  std::int64_t id = 0;
  bool state_ready = false;  // velocity and direction set (after the second observation)
  std::vector<double> x;     // EAKF members x kKin, row-major
  // Interaction-parameter posterior on the grid (InteractionGrid): accumulated, forgotten
  // log-likelihood per cell, and the normalised posterior with its summaries.
  std::vector<double> log_lik;
  std::vector<double> post;
  std::array<double, kTheta> theta_mean{};  // posterior means (within-cell spread included)
  std::array<double, kTheta> theta_var{};
  double grid_dominance_mean = 0;  // moments of sum_k c_k P_k over the grid posterior
  double grid_dominance_var = 0;
  double p_interacting = 0;  // posterior probability that neighbours change the velocity now
  double p_held_back = 0;    // ... by more than held_back_threshold_mps
  SplitMix64 rng{0};         // the pedestrian's own stream (pedestrian_seed)
  std::array<int, kP> informative{};
  std::uint64_t orca_evaluations = 0;
  double last_x = 0, last_y = 0, last_time_s = 0;  // the last observation used
  double first_time_s = 0;
  std::size_t frames_seen = 0;
  double path_m = 0, path_time_s = 0;  // between consecutive observations used
  double p_standing = 0;               // posterior probability of the standing mode
  bool standing = false;               // the last observed step was a standing one
  // The members' preferred speeds after recent walking steps (ring of kSpeedHistory entries),
  // to undo the deceleration before a stop.
  std::vector<double> speed_history, speed_history_t;
  std::size_t speed_history_next = 0;
  // Per-step scratch.
  std::vector<Candidate> candidates;
  std::vector<sim::OrcaNeighbor> neighbours;
  std::vector<float> candidate_dist;
  std::vector<double> prev;  // members' positions before the prediction (2 each)
  std::vector<double> dz;
  std::vector<double> step_qx, step_qy;  // predicted position per (set, horizon, radius)
  std::vector<unsigned char>
      deviates;  // per (neighbour set, horizon, radius): kInteracts | kHeldBack
  std::vector<std::size_t> set_sizes;    // distinct neighbour-set sizes of this step
  std::vector<std::size_t> set_of_cell;  // per (distance cell, max-neighbour cell)
};

/// One axis of the interaction grid: cells [lo, hi] with the value ORCA is run with (the centre;
/// for max neighbours the rounded centre of an integer range), the prior mean inside the cell,
/// the prior mass of each cell (uniform prior) and the variance of the uniform prior inside it.
struct GridAxis {
  std::vector<double> lo, hi, rep, mid, mass, within_var;
  std::size_t size() const { return rep.size(); }
};

/// The deterministic grid over (neighbour distance, max neighbours, planning horizon, radius).
struct InteractionGrid {
  std::array<GridAxis, kTheta> axes;
  std::vector<double> log_prior;  // per cell
  std::size_t cells = 0;
  std::size_t index(std::size_t i, std::size_t j, std::size_t a, std::size_t b) const {
    return ((i * axes[1].size() + j) * axes[2].size() + a) * axes[3].size() + b;
  }
};

// The model (regression::Model::predict) as a linear form on study-box-clamped parameters:
// d = c0 + sum c_k P_k, then [0, 1]; for the per-frame moments over the grid posterior.
struct DominanceForm {
  double c0 = 0;
  std::array<float, kP> c{};
  std::array<float, kP> lo{}, hi{};
  explicit DominanceForm(const regression::Model& model);
};

/// One observed position.
struct Sighting {
  double time_s = 0;
  double x_m = 0;
  double y_m = 0;
};

class FilterEngine {
 public:
  /// Throws InputError for invalid settings.
  FilterEngine(regression::Model model, const EstimatorSettings& settings);

  /// A new pedestrian at its first observation.
  Filter start(std::int64_t id, const Sighting& first) const;
  /// Predicts the filter to the sighting's time among the snapshot's pedestrians (`self`: the
  /// filter's own entry, or kNoEntry) and updates it with the observed position.
  void step(Filter& f, const Sighting& seen, const Snapshot& snap, const SpatialGrid& grid,
            std::uint32_t self) const;
  /// The filter's entry in the next frame's snapshot (appended).
  void add_to_snapshot(const Filter& f, Snapshot& snap) const;
  /// Posterior mean and sd of the dominance.
  std::pair<double, double> dominance_moments(const Filter& f) const;
  PedestrianEstimate summarise(const Filter& f) const;
  const EstimatorSettings& settings() const { return s_; }

 private:
  double* kin(Filter& f, std::size_t i) const { return f.x.data() + i * kKin; }
  const double* kin(const Filter& f, std::size_t i) const { return f.x.data() + i * kKin; }
  double reflect(std::size_t k, double u) const;
  sim::AgentSettings agent_settings(const std::array<double, kTheta>& theta) const;
  void gather_neighbours(Filter& f, const Snapshot& snap, const SpatialGrid& grid,
                         std::uint32_t self) const;
  void initialise_state(Filter& f, const Sighting& seen) const;
  void build_grid();
  void summarise_grid(Filter& f) const;
  // Predicts every (neighbour set, horizon, radius) and fills f.step_log_lik / f.deviates;
  // returns whether any prediction differs from free walking.
  bool predict_grid(Filter& f, sim::Vec2 position, sim::Vec2 velocity, sim::Vec2 pref,
                    double dt_s) const;
  // Adds the step's log-likelihood (evidence) to every cell after forgetting, then
  // summarise_grid.
  // The phases of predict_grid: cells onto this step's distinct neighbour sets, one prediction
  // per (set, horizon, radius), and the posterior probability that neighbours act now.
  void map_cells_to_neighbour_sets(Filter& f) const;
  bool predict_neighbour_sets(Filter& f, sim::Vec2 position, sim::Vec2 velocity, sim::Vec2 pref,
                              double dt_s) const;
  /// f.p_interacting and f.p_held_back from the step's deviations and the grid posterior.
  void update_interaction_probabilities(Filter& f) const;
  void update_grid(Filter& f, const Sighting* seen, double dt_s, double pred_var) const;
  // Advances the ORCA model over dt_s from (position, velocity); returns the end position.
  sim::Vec2 integrate(Filter& f, const sim::AgentSettings& a, sim::Vec2 position,
                      sim::Vec2 velocity, sim::Vec2 pref, double dt_s, std::size_t within,
                      sim::Vec2* end_velocity, bool* interacted, float* deviation = nullptr) const;
  struct MeanState {
    double px = 0, py = 0, vx = 0, vy = 0, dir = 0, speed = 0;  // the members' means
  };
  MeanState mean_state(const Filter& f) const;
  // The members' motion model over dt (walk at the preferred velocity, or ORCA with
  // orca_kinematics) plus process noise; keeps their previous positions in f.prev.
  void move_members(Filter& f, double dt, double scale) const;
  // The members' predicted position variance per axis.
  double predictive_position_variance(const Filter& f) const;
  void predict_and_update(Filter& f, const Sighting& seen) const;
  /// `speed_information` in [0, 1]: how much the step may inform the preferred speed and
  /// direction (0 standing; 1 - p_interacting walking).
  void update_kinematics(Filter& f, const Sighting& seen, double speed_information) const;
  bool standing_step(Filter& f, const Sighting& seen, double dt_s, double scale) const;
  void remember_speed(Filter& f, double time_s) const;
  void restore_speed_before_stop(Filter& f, double time_s) const;
  void relax_speed(Filter& f, double dt_s) const;

  struct SpeedMoments {
    double mean = 0, var = 0;  // over the members (sample variance)
  };
  SpeedMoments speed_moments(const Filter& f) const;
  // Per-parameter mean, sd, 5 %/95 % quantiles and evidence flags.
  void summarise_parameters(const Filter& f, const SpeedMoments& speed,
                            PedestrianEstimate& e) const;
  // Dominance mean, sd and quantiles from deterministic posterior samples.
  void sample_dominance(const Filter& f, const SpeedMoments& speed, PedestrianEstimate& e) const;

  regression::Model model_;
  EstimatorSettings s_;
  DominanceForm form_;
  std::size_t mk_;
  MotionParameters prior_sd_{};
  InteractionGrid grid_;
};

}  // namespace pdm::identify::detail
