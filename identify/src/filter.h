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
// Particle: neighbour distance, max neighbours, planning horizon, radius.
inline constexpr std::size_t kTheta = 4;
inline constexpr std::size_t kMaxCandidates = 40;  // the support's largest max_neighbors
inline constexpr std::size_t kSpeedHistory = 16;   // walking steps remembered (>= 1.5 s at 0.1 s)

// SplitMix64: a counter-style generator (pdm::mix64 is its output function); draws are built
// from raw 64-bit integers.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    const std::uint64_t z = state_;
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix64(z);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal();

 private:
  std::uint64_t state_;
};

/// The pedestrians observed at one kept frame (sorted by id), as the neighbours of the next one.
struct Snapshot {
  std::vector<double> xs, ys;
  std::vector<float> vx, vy, radius;
  void clear() { xs.clear(), ys.clear(), vx.clear(), vy.clear(), radius.clear(); }
};

/// No snapshot entry (a pedestrian who was not observed at the previous kept frame).
inline constexpr std::uint32_t kNoEntry = 0xFFFFFFFFu;

struct Filter {
  std::int64_t id = 0;
  bool state_ready = false;   // velocity and direction set (after the second observation)
  std::vector<double> x;      // EAKF members x kKin, row-major
  std::vector<double> theta;  // particles x kTheta, row-major (parameter units)
  std::vector<double> log_w;  // per particle
  std::vector<double> w;      // normalised weights
  std::vector<float> p;       // kP x particles (SoA): particle parameters + paired speed
  Rng rng{0};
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
  std::vector<double> particle_x, particle_y;
  std::vector<double> prev;  // members' positions before the prediction (2 each)
  std::vector<double> dz;
};

// Linear form of the model on study-box-clamped parameters: d = c0 + sum c_k P_k, then [0, 1].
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
  double* par(Filter& f, std::size_t j) const { return f.theta.data() + j * kTheta; }
  double reflect(std::size_t k, double u) const;
  sim::AgentSettings agent_settings(const double* theta) const;
  std::array<double, kTheta> theta_mean(const Filter& f) const;
  void gather_neighbours(Filter& f, const Snapshot& snap, const SpatialGrid& grid,
                         std::uint32_t self) const;
  void initialise_state(Filter& f, const Sighting& seen) const;
  void refresh_parameters(Filter& f) const;
  // Advances the ORCA model over dt_s from (position, velocity); returns the end position.
  sim::Vec2 integrate(Filter& f, const sim::AgentSettings& a, sim::Vec2 position,
                      sim::Vec2 velocity, sim::Vec2 pref, double dt_s, std::size_t within,
                      sim::Vec2* end_velocity, bool* interacted, float* deviation = nullptr) const;
  void predict_and_update(Filter& f, const Sighting& seen) const;
  void update_kinematics(Filter& f, const Sighting& seen, bool standing) const;
  bool standing_step(Filter& f, const Sighting& seen, double dt_s, double scale) const;
  void remember_speed(Filter& f, double time_s) const;
  void restore_speed_before_stop(Filter& f, double time_s) const;
  void weigh_and_resample(Filter& f, const Sighting& seen, double dt_s, double pred_var) const;
  void relax_speed(Filter& f, double dt_s) const;

  regression::Model model_;
  EstimatorSettings s_;
  DominanceForm form_;
  std::size_t mk_, mp_;
  MotionParameters prior_sd_{};
};

}  // namespace pdm::identify::detail
