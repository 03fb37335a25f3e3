#include "pdm/identify/estimator.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "filter.h"
#include "pdm/common/error.h"
#include "pdm/sim/orca.h"

namespace pdm::identify {
namespace detail {
namespace {

std::uint64_t stream_seed(std::uint64_t seed, std::int64_t id) {
  Rng mix(seed ^ (static_cast<std::uint64_t>(id) * 0xD1B54A32D192ED03ULL));
  mix.next();
  return mix.next();
}

void validate(const EstimatorSettings& settings) {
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
}

void normalise_weights(Filter& f) {
  const double top = *std::max_element(f.log_w.begin(), f.log_w.end());
  double total = 0;
  for (std::size_t j = 0; j < f.w.size(); ++j)
    total += (f.w[j] = std::exp(f.log_w[j] - top));
  for (auto& w : f.w)
    w /= total;
}

}  // namespace

double Rng::normal() {
  // Box-Muller; u1 in (0, 1].
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

DominanceForm::DominanceForm(const regression::Model& model) {
  c0 = model.coefficients.intercept;
  for (std::size_t k = 0; k < kP; ++k) {
    const double hr = model.half_ranges[k];
    c[k] = static_cast<float>(model.coefficients.d[k] / hr);
    c0 -= model.coefficients.d[k] * model.defaults[k] / hr;
    lo[k] = static_cast<float>(kMotionParameters[k].min);
    hi[k] = static_cast<float>(kMotionParameters[k].max);
  }
}

FilterEngine::FilterEngine(regression::Model model, const EstimatorSettings& settings)
    : model_(std::move(model)),
      s_(settings),
      form_(model_),
      mk_(static_cast<std::size_t>(std::max(0, settings.kinematic_members))),
      mp_(static_cast<std::size_t>(std::max(0, settings.parameter_particles))) {
  validate(s_);
  for (std::size_t k = 0; k < kP; ++k)
    prior_sd_[k] = (s_.prior.max[k] - s_.prior.min[k]) / std::sqrt(12.0);
}

double FilterEngine::reflect(std::size_t k, double u) const {
  const double lo = s_.support.min[k], hi = s_.support.max[k];
  if (u < lo) u = 2 * lo - u;
  if (u > hi) u = 2 * hi - u;
  return std::clamp(u, lo, hi);
}

sim::AgentSettings FilterEngine::agent_settings(const double* theta) const {
  sim::AgentSettings a;
  a.neighbor_dist_m = static_cast<float>(theta[0]);
  a.max_neighbors =
      std::clamp(static_cast<int>(std::lround(theta[1])), 1, static_cast<int>(kMaxCandidates));
  a.time_horizon_s = static_cast<float>(theta[2]);
  a.radius_m = static_cast<float>(theta[3]);
  a.max_speed_mps = s_.max_speed_mps;
  return a;
}

std::array<double, kTheta> FilterEngine::theta_mean(const Filter& f) const {
  std::array<double, kTheta> m{};
  for (std::size_t j = 0; j < mp_; ++j)
    for (std::size_t k = 0; k < kTheta; ++k)
      m[k] += f.w[j] * f.theta[j * kTheta + k];
  return m;
}

void FilterEngine::gather_neighbours(Filter& f, const Snapshot& snap, const SpatialGrid& grid,
                                     std::uint32_t self) const {
  // Neighbour candidates: nearest first, within the particles' largest neighbour distance, around
  // the pedestrian's snapshot position (its own state when it was not in the snapshot).
  float max_nd = 0;
  for (std::size_t j = 0; j < mp_; ++j)
    max_nd = std::max(max_nd, f.p[j]);
  double cx = 0, cy = 0;
  if (self != kNoEntry) {
    cx = snap.xs[self], cy = snap.ys[self];
  } else {
    for (std::size_t i = 0; i < mk_; ++i)
      cx += kin(f, i)[kPx], cy += kin(f, i)[kPy];
    cx /= static_cast<double>(mk_), cy /= static_cast<double>(mk_);
  }
  grid.query(cx, cy, max_nd, self, kMaxCandidates, f.candidates);
  f.neighbours.clear();
  f.candidate_dist.clear();
  for (const auto& c : f.candidates) {
    f.neighbours.push_back(
        {{static_cast<float>(snap.xs[c.index]), static_cast<float>(snap.ys[c.index])},
         {snap.vx[c.index], snap.vy[c.index]},
         snap.radius[c.index]});
    f.candidate_dist.push_back(c.dist_sq);
  }
}

void FilterEngine::add_to_snapshot(const Filter& f, Snapshot& snap) const {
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
  snap.xs.push_back(px), snap.ys.push_back(py);
  snap.vx.push_back(static_cast<float>(vx)), snap.vy.push_back(static_cast<float>(vy));
  snap.radius.push_back(static_cast<float>(r));
}

Filter FilterEngine::start(std::int64_t id, const Sighting& seen) const {
  Filter f;
  f.id = id;
  f.first_time_s = f.last_time_s = seen.time_s;
  f.frames_seen = 1;
  f.x.assign(mk_ * kKin, 0.0);
  f.theta.assign(mp_ * kTheta, 0.0);
  f.log_w.assign(mp_, 0.0);
  f.w.assign(mp_, 1.0 / static_cast<double>(mp_));
  f.p.assign(kP * mp_, 0.0F);
  f.rng = Rng(stream_seed(s_.seed, id));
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
    kin(f, i)[kPx] = seen.x_m;
    kin(f, i)[kPy] = seen.y_m;
  }
  f.last_x = seen.x_m;
  f.last_y = seen.y_m;
  refresh_parameters(f);
  return f;
}

void FilterEngine::initialise_state(Filter& f, const Sighting& seen) const {
  const double dt_s = seen.time_s - f.last_time_s;
  const double vx = (seen.x_m - f.last_x) / dt_s, vy = (seen.y_m - f.last_y) / dt_s;
  const double sz = s_.measurement_noise_m;
  const double sv = std::sqrt(2.0) * sz / dt_s;
  const double dir = std::atan2(vy, vx);
  for (std::size_t i = 0; i < mk_; ++i) {
    double* x = kin(f, i);
    x[kPx] = seen.x_m + sz * f.rng.normal();
    x[kPy] = seen.y_m + sz * f.rng.normal();
    x[kVx] = vx + sv * f.rng.normal();
    x[kVy] = vy + sv * f.rng.normal();
    x[kDir] = dir + 0.15 * f.rng.normal();
  }
  f.state_ready = true;
  f.last_x = seen.x_m;
  f.last_y = seen.y_m;
}

void FilterEngine::refresh_parameters(Filter& f) const {
  // Particle j is paired with EAKF member j mod mk for its preferred speed.
  for (std::size_t j = 0; j < mp_; ++j) {
    for (std::size_t k = 0; k < kTheta; ++k)
      f.p[k * mp_ + j] = static_cast<float>(f.theta[j * kTheta + k]);
    f.p[4 * mp_ + j] = static_cast<float>(f.x[(j % mk_) * kKin + kSpeed]);
  }
}

sim::Vec2 FilterEngine::integrate(Filter& f, const sim::AgentSettings& a, sim::Vec2 position,
                                  sim::Vec2 velocity, sim::Vec2 pref, double dt_s,
                                  std::size_t within, sim::Vec2* end_velocity, bool* interacted,
                                  float* deviation) const {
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

void FilterEngine::step(Filter& f, const Sighting& seen, const Snapshot& snap,
                        const SpatialGrid& grid, std::uint32_t self) const {
  f.path_m += std::hypot(seen.x_m - f.last_x, seen.y_m - f.last_y);
  f.path_time_s += seen.time_s - f.last_time_s;
  ++f.frames_seen;
  if (!f.state_ready) {
    initialise_state(f, seen);
    f.last_time_s = seen.time_s;
    return;
  }
  gather_neighbours(f, snap, grid, self);
  predict_and_update(f, seen);
  f.last_time_s = seen.time_s;
}

void FilterEngine::predict_and_update(Filter& f, const Sighting& seen) const {
  const double dt = seen.time_s - f.last_time_s;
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
  {
    if (s_.standing_mode && standing_step(f, seen, dt, scale)) {
      // A pedestrian standing (arrived at a goal, waiting): the walker model does not apply, so
      // the step says nothing about the preferred speed or direction, nor about the interaction
      // parameters (the particles predict a walker). The position is still tracked.
      if (!f.standing) restore_speed_before_stop(f, seen.time_s);
      f.standing = true;
      const double forget = std::exp(-dt / s_.window_s);
      for (auto& lw : f.log_w)
        lw *= forget;
      normalise_weights(f);
      update_kinematics(f, seen, true);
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
      weigh_and_resample(f, seen, dt, var);
      ++f.informative[2], ++f.informative[3];
      if (min_count != max_count) ++f.informative[0];
      if (truncated) ++f.informative[1];
    } else {
      const double forget = std::exp(-dt / s_.window_s);
      for (auto& lw : f.log_w)
        lw *= forget;
      normalise_weights(f);
    }
    update_kinematics(f, seen, false);
    ++f.informative[4];
    f.standing = false;
    remember_speed(f, seen.time_s);
  }
  relax_speed(f, dt);
  refresh_parameters(f);
}

bool FilterEngine::standing_step(Filter& f, const Sighting& seen, double dt_s, double scale) const {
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
    const double ex = seen.x_m - mx, ey = seen.y_m - my;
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

void FilterEngine::remember_speed(Filter& f, double time_s) const {
  if (f.speed_history.empty()) {
    f.speed_history.assign(kSpeedHistory * mk_, 0.0);
    f.speed_history_t.assign(kSpeedHistory, -1e300);
  }
  const std::size_t slot = f.speed_history_next++ % kSpeedHistory;
  f.speed_history_t[slot] = time_s;
  for (std::size_t i = 0; i < mk_; ++i)
    f.speed_history[slot * mk_ + i] = kin(f, i)[kSpeed];
}

void FilterEngine::restore_speed_before_stop(Filter& f, double time_s) const {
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

void FilterEngine::update_kinematics(Filter& f, const Sighting& seen, bool standing) const {
  const double r = s_.measurement_noise_m * s_.measurement_noise_m;
  const double n = static_cast<double>(mk_);
  std::vector<double>& dz = f.dz;
  dz.resize(mk_);
  for (std::size_t c : {kPx, kPy}) {
    const double z = c == kPx ? seen.x_m : seen.y_m;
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
  f.last_x = seen.x_m;
  f.last_y = seen.y_m;
}

void FilterEngine::relax_speed(Filter& f, double dt_s) const {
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

void FilterEngine::weigh_and_resample(Filter& f, const Sighting& seen, double dt_s,
                                      double pred_var) const {
  const double forget = std::exp(-dt_s / s_.window_s);
  const double var = s_.measurement_noise_m * s_.measurement_noise_m +
                     s_.model_error_m * s_.model_error_m + pred_var;
  for (std::size_t j = 0; j < mp_; ++j) {
    const double ex = seen.x_m - f.particle_x[j], ey = seen.y_m - f.particle_y[j];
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

std::pair<double, double> FilterEngine::dominance_moments(const Filter& f) const {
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

PedestrianEstimate FilterEngine::summarise(const Filter& f) const {
  PedestrianEstimate e;
  e.id = f.id;
  e.frames_seen = f.frames_seen;
  e.first_time_s = f.first_time_s;
  e.last_time_s = f.last_time_s;
  e.mean_speed_mps = f.path_time_s > 0 ? f.path_m / f.path_time_s : 0;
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
}  // namespace detail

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
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    p[k] = std::clamp(p[k], kMotionParameters[k].min, kMotionParameters[k].max);
  return regression::clamp_dominance(model.predict(p));
}
}  // namespace pdm::identify
