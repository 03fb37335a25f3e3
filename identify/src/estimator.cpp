#include "pdm/identify/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "pdm/common/error.h"
#include "pdm/common/progress.h"
#include "pdm/common/random.h"
#include "pdm/sim/orca.h"
#include "spatial_index.h"

namespace pdm::identify {
namespace {

constexpr std::size_t kP = kMotionParameterCount;
// EAKF state: position, velocity, preferred direction, preferred speed.
constexpr std::size_t kPx = 0, kPy = 1, kVx = 2, kVy = 3, kDir = 4, kSpeed = 5, kKin = 6;
// Particle: neighbour distance, max neighbours, planning horizon, radius.
constexpr std::size_t kTheta = 4;
constexpr std::size_t kMaxCandidates = 40;  // the support's largest max_neighbors
constexpr std::size_t kSpeedHistory = 16;   // walking steps remembered (>= 1.5 s at 0.1 s)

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
  double normal() {
    // Box-Muller; u1 in (0, 1].
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

std::uint64_t stream_seed(std::uint64_t seed, std::int64_t id) {
  Rng mix(seed ^ (static_cast<std::uint64_t>(id) * 0xD1B54A32D192ED03ULL));
  mix.next();
  return mix.next();
}

// Linear form of the model on study-box-clamped parameters: d = c0 + sum c_k P_k, then [0, 1].
struct DominanceForm {
  double c0 = 0;
  std::array<float, kP> c{};
  std::array<float, kP> lo{}, hi{};

  explicit DominanceForm(const regression::Model& model) {
    c0 = model.coefficients.intercept;
    for (std::size_t k = 0; k < kP; ++k) {
      const double hr = model.half_ranges[k];
      c[k] = static_cast<float>(model.coefficients.d[k] / hr);
      c0 -= model.coefficients.d[k] * model.defaults[k] / hr;
      lo[k] = static_cast<float>(kMotionParameters[k].min);
      hi[k] = static_cast<float>(kMotionParameters[k].max);
    }
  }
};

struct Snapshot {
  std::vector<double> xs, ys;
  std::vector<float> vx, vy, radius;
  std::vector<std::uint32_t> track;          // snapshot entry -> track index
  std::vector<std::int64_t> entry_of_track;  // track index -> entry or -1
};

struct Filter {
  std::size_t track = 0;
  std::size_t next_point = 0;  // next unconsumed point of the track
  bool state_ready = false;    // velocity and direction set (after the second observation)
  std::vector<double> x;       // EAKF members x kKin, row-major
  std::vector<double> theta;   // particles x kTheta, row-major (parameter units)
  std::vector<double> log_w;   // per particle
  std::vector<double> w;       // normalised weights
  std::vector<float> p;        // kP x particles (SoA): particle parameters + paired speed
  Rng rng{0};
  std::array<int, kP> informative{};
  std::uint64_t orca_evaluations = 0;
  double last_x = 0, last_y = 0;
  double p_standing = 0;  // posterior probability of the standing mode
  bool standing = false;  // the last observed step was a standing one
  // The members' preferred speeds after recent walking steps (ring of kSpeedHistory entries),
  // to undo the deceleration before a stop (see step_track).
  std::vector<double> speed_history, speed_history_t;
  std::size_t speed_history_next = 0;
  // Per-step scratch.
  std::vector<detail::Candidate> candidates;
  std::vector<sim::OrcaNeighbor> neighbours;
  std::vector<float> candidate_dist;
  std::vector<double> particle_x, particle_y;
  std::vector<double> prev;  // members' positions before the prediction (2 each)
};

void normalise_weights(Filter& f);

class Estimator {
 public:
  Estimator(const TrackSet& tracks, const regression::Model& model, const EstimatorSettings& s)
      : tracks_(tracks),
        model_(model),
        s_(s),
        form_(model),
        mk_(static_cast<std::size_t>(s.kinematic_members)),
        mp_(static_cast<std::size_t>(s.parameter_particles)) {
    for (std::size_t k = 0; k < kP; ++k)
      prior_sd_[k] = (s.prior.max[k] - s.prior.min[k]) / std::sqrt(12.0);
  }

  IdentifyResult run(Progress* progress);

 private:
  double* kin(Filter& f, std::size_t i) const { return f.x.data() + i * kKin; }
  const double* kin(const Filter& f, std::size_t i) const { return f.x.data() + i * kKin; }
  double* par(Filter& f, std::size_t j) const { return f.theta.data() + j * kTheta; }
  double reflect(std::size_t k, double u) const {
    const double lo = s_.support.min[k], hi = s_.support.max[k];
    if (u < lo) u = 2 * lo - u;
    if (u > hi) u = 2 * hi - u;
    return std::clamp(u, lo, hi);
  }
  sim::AgentSettings agent_settings(const double* theta) const {
    sim::AgentSettings a;
    a.neighbor_dist_m = static_cast<float>(theta[0]);
    a.max_neighbors =
        std::clamp(static_cast<int>(std::lround(theta[1])), 1, static_cast<int>(kMaxCandidates));
    a.time_horizon_s = static_cast<float>(theta[2]);
    a.radius_m = static_cast<float>(theta[3]);
    a.max_speed_mps = s_.max_speed_mps;
    return a;
  }
  std::array<double, kTheta> theta_mean(const Filter& f) const {
    std::array<double, kTheta> m{};
    for (std::size_t j = 0; j < mp_; ++j)
      for (std::size_t k = 0; k < kTheta; ++k)
        m[k] += f.w[j] * f.theta[j * kTheta + k];
    return m;
  }
  void start(Filter& f, const TrackPoint& point);
  void initialise_state(Filter& f, const TrackPoint& point, double dt_s);
  void refresh_parameters(Filter& f) const;
  // Advances the ORCA model over dt_s from (position, velocity); returns the end position.
  sim::Vec2 integrate(Filter& f, const sim::AgentSettings& a, sim::Vec2 position,
                      sim::Vec2 velocity, sim::Vec2 pref, double dt_s, std::size_t within,
                      sim::Vec2* end_velocity, bool* interacted, float* deviation = nullptr);
  void step_track(Filter& f, std::size_t frame);
  void update_kinematics(Filter& f, const TrackPoint& point, bool standing);
  bool standing_step(Filter& f, const TrackPoint& point, double dt_s, double scale) const;
  void remember_speed(Filter& f, double time_s) const;
  void restore_speed_before_stop(Filter& f, double time_s) const;
  void weigh_and_resample(Filter& f, const TrackPoint& point, double dt_s, double pred_var);
  void relax_speed(Filter& f, double dt_s) const;
  std::pair<double, double> dominance_moments(const Filter& f) const;
  PedestrianEstimate summarise(const Filter& f) const;

  const TrackSet& tracks_;
  const regression::Model& model_;
  const EstimatorSettings& s_;
  DominanceForm form_;
  std::size_t mk_, mp_;
  MotionParameters prior_sd_{};
  std::vector<Filter> filters_;
};

void Estimator::start(Filter& f, const TrackPoint& point) {
  f.x.assign(mk_ * kKin, 0.0);
  f.theta.assign(mp_ * kTheta, 0.0);
  f.log_w.assign(mp_, 0.0);
  f.w.assign(mp_, 1.0 / static_cast<double>(mp_));
  f.p.assign(kP * mp_, 0.0F);
  f.rng = Rng(stream_seed(s_.seed, tracks_.tracks[f.track].id));
  // Latin-hypercube draws of the uniform prior over the support: one stratum per member,
  // shuffled per parameter, jittered inside the stratum.
  auto stratified = [&](std::size_t count, std::size_t k, auto&& store) {
    std::vector<std::size_t> order(count);
    std::iota(order.begin(), order.end(), 0);
    for (std::size_t i = count - 1; i > 0; --i)
      std::swap(order[i], order[static_cast<std::size_t>(f.rng.next() % (i + 1))]);
    for (std::size_t i = 0; i < count; ++i) {
      const double q = (static_cast<double>(order[i]) + 0.05 + 0.9 * f.rng.uniform()) /
                       static_cast<double>(count);
      store(i, s_.prior.min[k] + (s_.prior.max[k] - s_.prior.min[k]) * q);
    }
  };
  for (std::size_t k = 0; k < kTheta; ++k)
    stratified(mp_, k, [&](std::size_t j, double v) { par(f, j)[k] = v; });
  stratified(mk_, 4, [&](std::size_t i, double v) { kin(f, i)[kSpeed] = v; });
  for (std::size_t i = 0; i < mk_; ++i) {
    kin(f, i)[kPx] = point.x_m;
    kin(f, i)[kPy] = point.y_m;
  }
  f.last_x = point.x_m;
  f.last_y = point.y_m;
  refresh_parameters(f);
}

void Estimator::initialise_state(Filter& f, const TrackPoint& point, double dt_s) {
  const double vx = (point.x_m - f.last_x) / dt_s, vy = (point.y_m - f.last_y) / dt_s;
  const double sz = s_.measurement_noise_m;
  const double sv = std::sqrt(2.0) * sz / dt_s;
  const double dir = std::atan2(vy, vx);
  for (std::size_t i = 0; i < mk_; ++i) {
    double* x = kin(f, i);
    x[kPx] = point.x_m + sz * f.rng.normal();
    x[kPy] = point.y_m + sz * f.rng.normal();
    x[kVx] = vx + sv * f.rng.normal();
    x[kVy] = vy + sv * f.rng.normal();
    x[kDir] = dir + 0.15 * f.rng.normal();
  }
  f.state_ready = true;
  f.last_x = point.x_m;
  f.last_y = point.y_m;
}

void Estimator::refresh_parameters(Filter& f) const {
  // Particle j is paired with EAKF member j mod mk for its preferred speed.
  for (std::size_t j = 0; j < mp_; ++j) {
    for (std::size_t k = 0; k < kTheta; ++k)
      f.p[k * mp_ + j] = static_cast<float>(f.theta[j * kTheta + k]);
    f.p[4 * mp_ + j] = static_cast<float>(f.x[(j % mk_) * kKin + kSpeed]);
  }
}

sim::Vec2 Estimator::integrate(Filter& f, const sim::AgentSettings& a, sim::Vec2 position,
                               sim::Vec2 velocity, sim::Vec2 pref, double dt_s, std::size_t within,
                               sim::Vec2* end_velocity, bool* interacted, float* deviation) {
  const int substeps = std::max(1, static_cast<int>(std::ceil(dt_s / s_.model_step_s - 1e-9)));
  const float h = static_cast<float>(dt_s / substeps);
  sim::OrcaAgent agent;
  agent.settings = a;
  agent.pref_velocity = pref;
  sim::Vec2 free = pref;
  if (sim::abs_sq(free) > a.max_speed_mps * a.max_speed_mps)
    free = sim::normalize(free) * a.max_speed_mps;
  std::vector<sim::OrcaNeighbor> moved;
  for (int step = 0; step < substeps; ++step) {
    agent.position = position;
    agent.velocity = velocity;
    std::span<const sim::OrcaNeighbor> view(f.neighbours.data(), within);
    if (step > 0) {
      // Neighbours move on at their snapshot velocities during a sub-stepped interval.
      moved.assign(view.begin(), view.end());
      for (auto& n : moved)
        n.position += n.velocity * (h * static_cast<float>(step));
      view = moved;
    }
    velocity = sim::compute_orca_velocity(agent, view, h);
    ++f.orca_evaluations;
    const float dev_sq = sim::abs_sq(velocity - free);
    if (dev_sq > 1e-6F) *interacted = true;
    if (deviation) *deviation = std::max(*deviation, std::sqrt(dev_sq));
    position += velocity * h;
  }
  *end_velocity = velocity;
  return position;
}

void Estimator::step_track(Filter& f, std::size_t frame) {
  const Track& track = tracks_.tracks[f.track];
  const double dt = tracks_.times_s[frame] - tracks_.times_s[frame - 1];
  const bool observed =
      f.next_point < track.points.size() && track.points[f.next_point].frame_index == frame;
  if (!f.state_ready) {
    if (!observed) return;
    const TrackPoint& prev = track.points[f.next_point - 1];
    initialise_state(f, track.points[f.next_point],
                     tracks_.times_s[frame] - tracks_.times_s[prev.frame_index]);
    ++f.next_point;
    return;
  }
  auto within_of = [&](float nd) {
    return static_cast<std::size_t>(
        std::lower_bound(f.candidate_dist.begin(), f.candidate_dist.end(), nd * nd) -
        f.candidate_dist.begin());
  };
  // EAKF members: their own state and speed, the interaction parameters' posterior mean.
  double mean_px = 0, mean_py = 0, mean_vx = 0, mean_vy = 0, mean_dir = 0, mean_speed = 0;
  for (std::size_t i = 0; i < mk_; ++i) {
    const double* x = kin(f, i);
    mean_px += x[kPx], mean_py += x[kPy], mean_vx += x[kVx], mean_vy += x[kVy];
    mean_dir += x[kDir], mean_speed += x[kSpeed];
  }
  const double nk = static_cast<double>(mk_);
  mean_px /= nk, mean_py /= nk, mean_vx /= nk, mean_vy /= nk, mean_dir /= nk, mean_speed /= nk;
  const auto theta_bar = theta_mean(f);
  const sim::AgentSettings a_bar = agent_settings(theta_bar.data());
  const std::size_t within_bar = within_of(a_bar.neighbor_dist_m);
  const double scale = std::sqrt(dt / 0.4);  // noise levels are given per 0.4 s
  // Particles: the EAKF's mean state and speed, each particle's own interaction parameters.
  const sim::Vec2 pref_bar{static_cast<float>(mean_speed * std::cos(mean_dir)),
                           static_cast<float>(mean_speed * std::sin(mean_dir))};
  bool interacted = false, truncated = false;
  double p_interacting = 0;  // posterior probability that neighbours change the velocity
  std::size_t min_count = kMaxCandidates + 1, max_count = 0;
  f.particle_x.resize(mp_);
  f.particle_y.resize(mp_);
  for (std::size_t j = 0; j < mp_; ++j) {
    const sim::AgentSettings a = agent_settings(par(f, j));
    const std::size_t within = within_of(a.neighbor_dist_m);
    min_count = std::min(min_count, within);
    max_count = std::max(max_count, within);
    if (within > static_cast<std::size_t>(a.max_neighbors)) truncated = true;
    sim::Vec2 v;
    float deviation = 0;
    const sim::Vec2 q =
        integrate(f, a, {float(mean_px), float(mean_py)}, {float(mean_vx), float(mean_vy)},
                  pref_bar, dt, within, &v, &interacted, &deviation);
    if (deviation > s_.interaction_threshold_mps) p_interacting += f.w[j];
    f.particle_x[j] = q.x;
    f.particle_y[j] = q.y;
  }
  // EAKF members walk at their preferred velocity (default): the walking speed then identifies
  // the preferred speed, and ORCA (with interaction parameters that are still uncertain) does
  // not pull it around; the particles above carry the interactions. With orca_kinematics the
  // members move with ORCA among the neighbours when the particles say that neighbours matter
  // now (the first version; measured worse for the preferred speed, docs/identify.md).
  bool unused = false;
  f.prev.resize(2 * mk_);
  for (std::size_t i = 0; i < mk_; ++i)
    std::copy_n(kin(f, i) + kPx, 2, f.prev.data() + 2 * i);
  const std::size_t within_eakf = p_interacting >= 0.5 ? within_bar : 0;
  const float vmax = s_.max_speed_mps;
  for (std::size_t i = 0; i < mk_; ++i) {
    double* x = kin(f, i);
    const double speed = x[kSpeed];
    const sim::Vec2 pref{static_cast<float>(speed * std::cos(x[kDir])),
                         static_cast<float>(speed * std::sin(x[kDir]))};
    sim::Vec2 v, q;
    if (s_.orca_kinematics) {
      q = integrate(f, a_bar, {float(x[kPx]), float(x[kPy])}, {float(x[kVx]), float(x[kVy])}, pref,
                    dt, within_eakf, &v, &unused);
    } else {
      v = sim::abs_sq(pref) > vmax * vmax ? sim::normalize(pref) * vmax : pref;
      q = sim::Vec2{float(x[kPx]), float(x[kPy])} + v * static_cast<float>(dt);
    }
    x[kPx] = q.x + s_.position_noise_m * scale * f.rng.normal();
    x[kPy] = q.y + s_.position_noise_m * scale * f.rng.normal();
    x[kVx] = v.x + s_.velocity_noise_mps * scale * f.rng.normal();
    x[kVy] = v.y + s_.velocity_noise_mps * scale * f.rng.normal();
    x[kDir] += s_.direction_noise_rad * scale * f.rng.normal();
  }
  if (observed) {
    const TrackPoint& point = track.points[f.next_point];
    if (s_.standing_mode && standing_step(f, point, dt, scale)) {
      // A pedestrian standing (arrived at a goal, waiting): the walker model does not apply, so
      // the step says nothing about the preferred speed or direction, nor about the interaction
      // parameters (the particles predict a walker). The position is still tracked.
      if (!f.standing) restore_speed_before_stop(f, tracks_.times_s[frame]);
      f.standing = true;
      const double forget = std::exp(-dt / s_.window_s);
      for (auto& lw : f.log_w)
        lw *= forget;
      normalise_weights(f);
      update_kinematics(f, point, true);
      ++f.next_point;
      relax_speed(f, dt);
      refresh_parameters(f);
      return;
    }
    // Predictive position variance of the EAKF (per axis), for the particle likelihood.
    double var = 0, px = 0, py = 0;
    for (std::size_t i = 0; i < mk_; ++i)
      px += kin(f, i)[kPx], py += kin(f, i)[kPy];
    px /= nk, py /= nk;
    for (std::size_t i = 0; i < mk_; ++i)
      var += std::pow(kin(f, i)[kPx] - px, 2) + std::pow(kin(f, i)[kPy] - py, 2);
    var /= 2 * (nk - 1);
    if (interacted) {
      weigh_and_resample(f, point, dt, var);
      ++f.informative[2], ++f.informative[3];
      if (min_count != max_count) ++f.informative[0];
      if (truncated) ++f.informative[1];
    } else {
      const double forget = std::exp(-dt / s_.window_s);
      for (auto& lw : f.log_w)
        lw *= forget;
      normalise_weights(f);
    }
    update_kinematics(f, point, false);
    ++f.informative[4];
    ++f.next_point;
    f.standing = false;
    remember_speed(f, tracks_.times_s[frame]);
  }
  relax_speed(f, dt);
  refresh_parameters(f);
}

bool Estimator::standing_step(Filter& f, const TrackPoint& point, double dt_s, double scale) const {
  // Two-mode switching model, filtered forward like a two-state HMM: walking at the preferred
  // velocity, or standing still (what a goal-directed agent does once at its goal, and what
  // waiting people do). Each mode's one-step prediction of the observed position is Gaussian:
  // walking = the members' predicted positions, standing = their previous positions plus
  // position noise; the measurement noise is added to both. (A third, decelerating mode with the
  // velocity decaying over RVO2's 1 s goal rule was tried: no better here, and at sigma 0.15 m
  // it took ORCA slow-downs for arrivals; docs/identify.md.)
  const double n = static_cast<double>(mk_);
  const double r = s_.measurement_noise_m * s_.measurement_noise_m;
  auto log_likelihood = [&](auto&& position, double extra_var) {
    double mx = 0, my = 0, var = 0;
    for (std::size_t i = 0; i < mk_; ++i)
      mx += position(i, 0) / n, my += position(i, 1) / n;
    for (std::size_t i = 0; i < mk_; ++i)
      var += std::pow(position(i, 0) - mx, 2) + std::pow(position(i, 1) - my, 2);
    const double s2 = var / (2 * (n - 1)) + extra_var + r;
    const double ex = point.x_m - mx, ey = point.y_m - my;
    return -(ex * ex + ey * ey) / (2 * s2) - std::log(s2);
  };
  const double walk =
      log_likelihood([&](std::size_t i, int c) { return kin(f, i)[c == 0 ? kPx : kPy]; }, 0.0);
  const double q = s_.position_noise_m * scale;
  const double stand =
      log_likelihood([&](std::size_t i, int c) { return f.prev[2 * i + c]; }, q * q);
  const double change = 1.0 - std::exp(-dt_s / s_.mode_change_s);
  const double prior = f.p_standing * (1 - change) + (1 - f.p_standing) * change;
  const double top = std::max(walk, stand);
  const double ps = prior * std::exp(stand - top), pw = (1 - prior) * std::exp(walk - top);
  f.p_standing = ps / (ps + pw);
  if (f.p_standing <= 0.5) return false;
  for (std::size_t i = 0; i < mk_; ++i) {
    double* x = kin(f, i);
    x[kPx] = f.prev[2 * i] + q * f.rng.normal();
    x[kPy] = f.prev[2 * i + 1] + q * f.rng.normal();
    x[kVx] = 0;
    x[kVy] = 0;
  }
  return true;
}

void Estimator::remember_speed(Filter& f, double time_s) const {
  if (f.speed_history.empty()) {
    f.speed_history.assign(kSpeedHistory * mk_, 0.0);
    f.speed_history_t.assign(kSpeedHistory, -1e300);
  }
  const std::size_t slot = f.speed_history_next++ % kSpeedHistory;
  f.speed_history_t[slot] = time_s;
  for (std::size_t i = 0; i < mk_; ++i)
    f.speed_history[slot * mk_ + i] = kin(f, i)[kSpeed];
}

void Estimator::restore_speed_before_stop(Filter& f, double time_s) const {
  // A goal-directed agent slows down before it stands (RVO2's goal rule: the goal vector per 1 s
  // once closer than one second's walk), and the walker model reads that as a lower preferred
  // speed until the standing mode takes over, about when the speed has halved (0.7 s). The
  // preferred speed is therefore taken back to the walking steps before the slow-down:
  // stop_lookback_s before the first standing step (the latest remembered one that old, else the
  // oldest remembered).
  if (f.speed_history.empty()) return;
  std::size_t best = kSpeedHistory, oldest = kSpeedHistory;
  for (std::size_t k = 0; k < kSpeedHistory; ++k) {
    const double t = f.speed_history_t[k];
    if (t < -1e299) continue;
    if (oldest == kSpeedHistory || t < f.speed_history_t[oldest]) oldest = k;
    if (t <= time_s - s_.stop_lookback_s + 1e-9 &&
        (best == kSpeedHistory || t > f.speed_history_t[best]))
      best = k;
  }
  const std::size_t slot = best != kSpeedHistory ? best : oldest;
  if (slot == kSpeedHistory) return;
  for (std::size_t i = 0; i < mk_; ++i)
    kin(f, i)[kSpeed] = f.speed_history[slot * mk_ + i];
}

void Estimator::update_kinematics(Filter& f, const TrackPoint& point, bool standing) {
  const double r = s_.measurement_noise_m * s_.measurement_noise_m;
  const double n = static_cast<double>(mk_);
  std::vector<double> dz(mk_);
  for (std::size_t c : {kPx, kPy}) {
    const double z = c == kPx ? point.x_m : point.y_m;
    std::array<double, kKin> mean{};
    for (std::size_t i = 0; i < mk_; ++i)
      for (std::size_t s = 0; s < kKin; ++s)
        mean[s] += kin(f, i)[s];
    for (auto& v : mean)
      v /= n;
    double var = 0;
    for (std::size_t i = 0; i < mk_; ++i)
      var += std::pow(kin(f, i)[c] - mean[c], 2);
    var /= n - 1;
    if (!(var > 1e-12)) continue;
    const double var_post = 1.0 / (1.0 / var + 1.0 / r);
    const double mean_post = var_post * (mean[c] / var + z / r);
    const double alpha = std::sqrt(var_post / var);
    for (std::size_t i = 0; i < mk_; ++i)
      dz[i] = mean_post - mean[c] + (alpha - 1.0) * (kin(f, i)[c] - mean[c]);
    for (std::size_t s = 0; s < kKin; ++s) {
      // Standing: the position carries no information on the preferred velocity.
      if (s == c || (standing && (s == kDir || s == kSpeed))) continue;
      double cov = 0;
      for (std::size_t i = 0; i < mk_; ++i)
        cov += (kin(f, i)[s] - mean[s]) * (kin(f, i)[c] - mean[c]);
      const double b = cov / (n - 1) / var;
      for (std::size_t i = 0; i < mk_; ++i)
        kin(f, i)[s] += b * dz[i];
    }
    for (std::size_t i = 0; i < mk_; ++i)
      kin(f, i)[c] += dz[i];
  }
  for (std::size_t i = 0; i < mk_; ++i)
    kin(f, i)[kSpeed] = reflect(4, kin(f, i)[kSpeed]);
  f.last_x = point.x_m;
  f.last_y = point.y_m;
}

void Estimator::relax_speed(Filter& f, double dt_s) const {
  // Relaxation of the speed spread toward the prior's, mean kept (RTPS-style): information older
  // than about window_s fades, and the small ensemble cannot collapse.
  const double lambda = 1.0 - std::exp(-dt_s / s_.window_s);
  const double n = static_cast<double>(mk_);
  double mean = 0, var = 0;
  for (std::size_t i = 0; i < mk_; ++i)
    mean += kin(f, i)[kSpeed];
  mean /= n;
  for (std::size_t i = 0; i < mk_; ++i)
    var += std::pow(kin(f, i)[kSpeed] - mean, 2);
  const double sd = std::sqrt(var / (n - 1));
  if (!(sd > 1e-9) || sd >= prior_sd_[4]) return;
  const double factor = (sd + lambda * (prior_sd_[4] - sd)) / sd;
  for (std::size_t i = 0; i < mk_; ++i) {
    double& u = kin(f, i)[kSpeed];
    u = reflect(4, mean + (u - mean) * factor);
  }
}

void normalise_weights(Filter& f) {
  const double top = *std::max_element(f.log_w.begin(), f.log_w.end());
  double total = 0;
  for (std::size_t j = 0; j < f.w.size(); ++j)
    total += (f.w[j] = std::exp(f.log_w[j] - top));
  for (auto& w : f.w)
    w /= total;
}

void Estimator::weigh_and_resample(Filter& f, const TrackPoint& point, double dt_s,
                                   double pred_var) {
  const double forget = std::exp(-dt_s / s_.window_s);
  const double var = s_.measurement_noise_m * s_.measurement_noise_m +
                     s_.model_error_m * s_.model_error_m + pred_var;
  for (std::size_t j = 0; j < mp_; ++j) {
    const double ex = point.x_m - f.particle_x[j], ey = point.y_m - f.particle_y[j];
    f.log_w[j] = f.log_w[j] * forget - (ex * ex + ey * ey) / (2.0 * var);
  }
  normalise_weights(f);
  double sum_sq = 0;
  for (double w : f.w)
    sum_sq += w * w;
  const double n = static_cast<double>(mp_);
  if (1.0 / sum_sq >= 0.5 * n) return;
  // Systematic resampling, then kernel jitter with Liu-West shrinkage (mean and spread kept).
  const std::vector<double> old = f.theta;
  const double start = f.rng.uniform() / n;
  double cumulative = f.w[0];
  std::size_t src = 0;
  for (std::size_t j = 0; j < mp_; ++j) {
    const double target = start + static_cast<double>(j) / n;
    while (cumulative < target && src + 1 < mp_)
      cumulative += f.w[++src];
    std::copy_n(old.data() + src * kTheta, kTheta, par(f, j));
  }
  const double h = s_.jitter, a = std::sqrt(1.0 - h * h);
  for (std::size_t k = 0; k < kTheta; ++k) {
    double mean = 0, var_k = 0;
    for (std::size_t j = 0; j < mp_; ++j)
      mean += par(f, j)[k];
    mean /= n;
    for (std::size_t j = 0; j < mp_; ++j)
      var_k += std::pow(par(f, j)[k] - mean, 2);
    const double sd = std::sqrt(var_k / (n - 1));
    for (std::size_t j = 0; j < mp_; ++j) {
      double& u = par(f, j)[k];
      u = reflect(k, a * u + (1.0 - a) * mean + h * sd * f.rng.normal());
    }
  }
  std::fill(f.log_w.begin(), f.log_w.end(), 0.0);
  std::fill(f.w.begin(), f.w.end(), 1.0 / n);
}

std::pair<double, double> Estimator::dominance_moments(const Filter& f) const {
  double sum = 0, sum_sq = 0;
  for (std::size_t j = 0; j < mp_; ++j) {
    double d = form_.c0;
    for (std::size_t k = 0; k < kP; ++k)
      d += form_.c[k] * std::clamp(f.p[k * mp_ + j], form_.lo[k], form_.hi[k]);
    d = std::clamp(d, 0.0, 1.0);
    sum += f.w[j] * d;
    sum_sq += f.w[j] * d * d;
  }
  return {sum, std::sqrt(std::max(0.0, sum_sq - sum * sum))};
}

PedestrianEstimate Estimator::summarise(const Filter& f) const {
  const Track& track = tracks_.tracks[f.track];
  PedestrianEstimate e;
  e.id = track.id;
  e.frames_seen = track.points.size();
  e.first_time_s = tracks_.times_s[track.points.front().frame_index];
  e.last_time_s = tracks_.times_s[track.points.back().frame_index];
  double path = 0, time = 0;
  for (std::size_t k = 1; k < track.points.size(); ++k) {
    path += std::hypot(track.points[k].x_m - track.points[k - 1].x_m,
                       track.points[k].y_m - track.points[k - 1].y_m);
    time += tracks_.times_s[track.points[k].frame_index] -
            tracks_.times_s[track.points[k - 1].frame_index];
  }
  e.mean_speed_mps = time > 0 ? path / time : 0;
  double w_sq = 0;
  for (double w : f.w)
    w_sq += w * w;
  const double bessel = w_sq < 1.0 ? 1.0 / (1.0 - w_sq) : 1.0;
  for (std::size_t k = 0; k < kP; ++k) {
    double mean = 0, var = 0;
    if (k < kTheta) {
      for (std::size_t j = 0; j < mp_; ++j)
        mean += f.w[j] * f.theta[j * kTheta + k];
      for (std::size_t j = 0; j < mp_; ++j)
        var += f.w[j] * std::pow(f.theta[j * kTheta + k] - mean, 2);
      var *= bessel;
    } else {
      const double n = static_cast<double>(mk_);
      for (std::size_t i = 0; i < mk_; ++i)
        mean += kin(f, i)[kSpeed] / n;
      for (std::size_t i = 0; i < mk_; ++i)
        var += std::pow(kin(f, i)[kSpeed] - mean, 2);
      var /= n - 1;
    }
    ParameterEstimate& pe = e.parameters[k];
    pe.mean = mean;
    pe.sd = std::sqrt(var);
    pe.prior_sd = prior_sd_[k];
    pe.informative_steps = f.informative[k];
    if (pe.informative_steps == 0)
      pe.identifiability = Identifiability::none;
    else if (pe.informative_steps >= s_.min_informative_steps &&
             pe.sd < s_.identified_ratio * pe.prior_sd)
      pe.identifiability = Identifiability::identified;
    else
      pe.identifiability = Identifiability::weak;
    pe.outside_study_box = mean < kMotionParameters[k].min || mean > kMotionParameters[k].max;
  }
  std::vector<std::pair<double, double>> d(mp_);  // (dominance, weight)
  for (std::size_t j = 0; j < mp_; ++j) {
    MotionParameters p{};
    for (std::size_t k = 0; k < kP; ++k)
      p[k] = f.p[k * mp_ + j];
    d[j] = {dominance_of(model_, p), f.w[j]};
  }
  const auto [mean, sd] = dominance_moments(f);
  e.dominance = mean;
  e.dominance_sd = sd;
  std::sort(d.begin(), d.end());
  auto quantile = [&](double q) {
    double cumulative = 0;
    for (const auto& [value, weight] : d)
      if ((cumulative += weight) >= q) return value;
    return d.back().first;
  };
  e.dominance_low = quantile(0.05);
  e.dominance_high = quantile(0.95);
  return e;
}

IdentifyResult Estimator::run(Progress* progress) {
  const std::size_t frames = tracks_.frames.size();
  const std::size_t n_tracks = tracks_.tracks.size();
  filters_.resize(n_tracks);
  // Which tracks are alive (first..last observation) at each frame.
  std::vector<std::size_t> first(n_tracks), last(n_tracks);
  std::vector<std::vector<std::uint32_t>> starting(frames);
  for (std::size_t t = 0; t < n_tracks; ++t) {
    filters_[t].track = t;
    first[t] = tracks_.tracks[t].points.front().frame_index;
    last[t] = tracks_.tracks[t].points.back().frame_index;
    starting[first[t]].push_back(static_cast<std::uint32_t>(t));
  }
  IdentifyResult result;
  std::vector<std::uint32_t> alive;  // sorted track indices alive at the current frame
  Snapshot snap;
  snap.entry_of_track.assign(n_tracks, -1);
  detail::SpatialGrid grid;
  double motion_s = 0, dominance_s = 0;
  std::vector<std::uint32_t> next_alive;
  std::vector<std::pair<double, double>> frame_d(n_tracks);
  using Clock = std::chrono::steady_clock;

  for (std::size_t frame = 0; frame < frames; ++frame) {
    const auto t0 = Clock::now();
    // Tracks alive at the previous frame (still alive now) predict with its frozen snapshot.
    std::vector<std::uint32_t> stepping;
    for (auto t : alive)
      if (last[t] >= frame) stepping.push_back(t);
    const int threads = std::max(1, s_.threads);
// Small frames run serially: a parallel region per frame costs more than it saves there (and
// spin-waiting threads on a busy machine cost a lot more).
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) if (stepping.size() >= 32)
    for (std::size_t k = 0; k < stepping.size(); ++k) {
      Filter& f = filters_[stepping[k]];
      // Neighbour candidates: nearest first, within the members' largest neighbour distance.
      const std::size_t self_entry = static_cast<std::size_t>(snap.entry_of_track[f.track]);
      float max_nd = 0;
      for (std::size_t j = 0; j < mp_; ++j)
        max_nd = std::max(max_nd, f.p[j]);
      grid.query(snap.xs[self_entry], snap.ys[self_entry], max_nd,
                 static_cast<std::uint32_t>(self_entry), kMaxCandidates, f.candidates);
      f.neighbours.clear();
      f.candidate_dist.clear();
      for (const auto& c : f.candidates) {
        f.neighbours.push_back(
            {{static_cast<float>(snap.xs[c.index]), static_cast<float>(snap.ys[c.index])},
             {snap.vx[c.index], snap.vy[c.index]},
             snap.radius[c.index]});
        f.candidate_dist.push_back(c.dist_sq);
      }
      step_track(f, frame);
    }
    // Tracks that start now.
    for (auto t : starting[frame]) {
      Filter& f = filters_[t];
      start(f, tracks_.tracks[t].points.front());
      f.next_point = 1;
    }
    next_alive.clear();
    for (auto t : stepping)
      next_alive.push_back(t);
    for (auto t : starting[frame])
      next_alive.push_back(t);
    std::sort(next_alive.begin(), next_alive.end());
    alive.swap(next_alive);

    // Frozen snapshot of this frame for the next one.
    snap.xs.clear(), snap.ys.clear(), snap.vx.clear(), snap.vy.clear(), snap.radius.clear();
    snap.track.clear();
    for (auto t : alive) {
      const Filter& f = filters_[t];
      double px = 0, py = 0, vx = 0, vy = 0, r = 0;
      if (f.state_ready) {
        for (std::size_t i = 0; i < mk_; ++i) {
          const double* x = kin(f, i);
          px += x[kPx], py += x[kPy], vx += x[kVx], vy += x[kVy];
        }
        px /= static_cast<double>(mk_), py /= static_cast<double>(mk_);
        vx /= static_cast<double>(mk_), vy /= static_cast<double>(mk_);
      } else {
        px = f.last_x, py = f.last_y;
      }
      for (std::size_t j = 0; j < mp_; ++j)
        r += f.w[j] * f.theta[j * kTheta + 3];
      snap.entry_of_track[t] = static_cast<std::int64_t>(snap.xs.size());
      snap.xs.push_back(px), snap.ys.push_back(py);
      snap.vx.push_back(static_cast<float>(vx)), snap.vy.push_back(static_cast<float>(vy));
      snap.radius.push_back(static_cast<float>(r));
      snap.track.push_back(t);
    }
    grid.build(snap.xs, snap.ys);
    const auto t1 = Clock::now();

    // Dominance of every pedestrian observed at this frame.
    for (auto t : alive) {
      const Filter& f = filters_[t];
      const TrackPoint& last_used = tracks_.tracks[t].points[f.next_point - 1];
      if (last_used.frame_index == frame) frame_d[t] = dominance_moments(f);
    }
    const auto t2 = Clock::now();
    for (auto t : alive) {
      const Filter& f = filters_[t];
      const TrackPoint& last_used = tracks_.tracks[t].points[f.next_point - 1];
      if (last_used.frame_index == frame)
        result.frames.push_back({frame, tracks_.tracks[t].id, last_used.x_m, last_used.y_m,
                                 frame_d[t].first, frame_d[t].second});
    }
    motion_s += std::chrono::duration<double>(t1 - t0).count();
    dominance_s += std::chrono::duration<double>(t2 - t1).count();
    if (progress) progress->advance(1, 1);
  }

  for (const auto& f : filters_) {
    result.pedestrians.push_back(summarise(f));
    result.timing.orca_evaluations += f.orca_evaluations;
  }
  result.timing.pedestrians = n_tracks;
  result.timing.frames = frames;
  result.timing.threads = std::max(1, s_.threads);
  if (frames > 0) {
    result.timing.motion_model_s_per_frame = motion_s / static_cast<double>(frames);
    result.timing.dominance_s_per_frame = dominance_s / static_cast<double>(frames);
  }
  return result;
}

}  // namespace

std::string_view identifiability_name(Identifiability value) {
  switch (value) {
    case Identifiability::none:
      return "none";
    case Identifiability::weak:
      return "weak";
    case Identifiability::identified:
      return "identified";
  }
  return "none";
}

double dominance_of(const regression::Model& model, const MotionParameters& parameters) {
  MotionParameters p = parameters;
  for (std::size_t k = 0; k < kP; ++k)
    p[k] = std::clamp(p[k], kMotionParameters[k].min, kMotionParameters[k].max);
  return regression::clamp_dominance(model.predict(p));
}

IdentifyResult identify_tracks(const TrackSet& tracks, const regression::Model& model,
                               const EstimatorSettings& settings, Progress* progress) {
  if (settings.kinematic_members < 4 || settings.parameter_particles < 4)
    throw InputError("ensemble: expected at least 4 kinematic members and 4 parameter particles");
  if (!(settings.measurement_noise_m > 0))
    throw InputError("measurement noise: expected a value > 0 m");
  if (!(settings.window_s > 0)) throw InputError("window: expected a value > 0 s");
  if (!(settings.model_step_s > 0)) throw InputError("model step: expected a value > 0 s");
  if (settings.threads < 1) throw InputError("threads: expected at least 1");
  if (!(settings.mode_change_s > 0)) throw InputError("mode change: expected a time > 0 s");
  if (!(settings.stop_lookback_s >= 0)) throw InputError("stop look-back: expected a time >= 0 s");
  for (std::size_t k = 0; k < kP; ++k) {
    if (!(settings.support.min[k] < settings.support.max[k]) || !(settings.support.min[k] > 0))
      throw InputError(std::string(kMotionParameters[k].key) +
                       ": support must satisfy 0 < min < max");
    if (!(settings.prior.min[k] < settings.prior.max[k]) ||
        settings.prior.min[k] < settings.support.min[k] ||
        settings.prior.max[k] > settings.support.max[k])
      throw InputError(std::string(kMotionParameters[k].key) +
                       ": prior must satisfy support min <= min < max <= support max");
  }
  Estimator estimator(tracks, model, settings);
  return estimator.run(progress);
}

}  // namespace pdm::identify
