#include "pdm/identify/estimator.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "filter.h"
#include "pdm/common/error.h"
#include "pdm/common/stats.h"
#include "pdm/sim/orca.h"

namespace pdm::identify {
namespace detail {
namespace {

std::uint64_t pedestrian_seed(std::uint64_t seed, std::int64_t id) {
  SplitMix64 mix(seed ^ (static_cast<std::uint64_t>(id) * 0xD1B54A32D192ED03ULL));
  mix.next();
  return mix.next();
}

void validate(const EstimatorSettings& settings) {
  if (settings.kinematic_members < 4)
    throw InputError("ensemble: expected at least 4 kinematic members");
  if (!(settings.measurement_noise_m > 0))
    throw InputError("measurement noise: expected a value > 0 m");
  if (!(settings.window_s > 0)) throw InputError("window: expected a value > 0 s");
  if (!(settings.model_step_s > 0)) throw InputError("model step: expected a value > 0 s");
  if (!(settings.held_back_threshold_mps >= 0))
    throw InputError("held-back threshold: expected a speed >= 0 m/s");
  if (!(settings.held_spread_s >= 0)) throw InputError("held spread: expected a time >= 0 s");
  if (settings.threads < 1) throw InputError("threads: expected at least 1");
  if (!(settings.mode_change_s > 0)) throw InputError("mode change: expected a time > 0 s");
  if (!(settings.stop_lookback_s >= 0)) throw InputError("stop look-back: expected a time >= 0 s");
  if (settings.neighbour_distance_cells < 1 || settings.horizon_cells < 1 ||
      settings.radius_cells < 1 || settings.neighbour_distance_cells > 64 ||
      settings.horizon_cells > 64 || settings.radius_cells > 64)
    throw InputError("grid: expected 1 to 64 cells per axis");
  if (!(settings.model_error_dof >= 0))
    throw InputError("model error: expected degrees of freedom >= 0 (0 = Gaussian)");
  if (!(settings.model_error_m >= 0)) throw InputError("model error: expected a value >= 0 m");
  if (!(settings.evidence_weight > 0 && settings.evidence_weight <= 1))
    throw InputError("evidence weight: expected a value in (0, 1]");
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

}  // namespace

DominanceForm::DominanceForm(const regression::Model& model) {
  // The model's own prediction, read as a linear form in parameter units: the slope per unit of
  // each parameter around the study box's centre and the value there (exact for the linear
  // models; the tangent of an ordinal model's implied dominance).
  MotionParameters centre{};
  for (std::size_t k = 0; k < kP; ++k) {
    lo[k] = static_cast<float>(kMotionParameters[k].min);
    hi[k] = static_cast<float>(kMotionParameters[k].max);
    centre[k] = 0.5 * (kMotionParameters[k].min + kMotionParameters[k].max);
  }
  const double at_centre = model.predict(centre);
  c0 = at_centre;
  for (std::size_t k = 0; k < kP; ++k) {
    MotionParameters step = centre;
    step[k] += 1.0;
    const double slope = model.predict(step) - at_centre;
    c[k] = static_cast<float>(slope);
    c0 -= slope * centre[k];
  }
}

FilterEngine::FilterEngine(regression::Model model, const EstimatorSettings& settings)
    : model_(std::move(model)),
      s_(settings),
      form_(model_),
      mk_(static_cast<std::size_t>(std::max(0, settings.kinematic_members))) {
  validate(s_);
  for (std::size_t k = 0; k < kP; ++k)
    prior_sd_[k] = (s_.prior.max[k] - s_.prior.min[k]) / std::sqrt(12.0);
  build_grid();
}

void FilterEngine::build_grid() {
  // Continuous axes: equal-width cells over the prior's range (equal prior mass).
  auto continuous = [&](std::size_t k, int cells) {
    GridAxis& axis = grid_.axes[k];
    const double lo = s_.prior.min[k], width = (s_.prior.max[k] - lo) / cells;
    for (int c = 0; c < cells; ++c) {
      axis.lo.push_back(lo + c * width);
      axis.hi.push_back(lo + (c + 1) * width);
      axis.rep.push_back(lo + (c + 0.5) * width);
      axis.mid.push_back(axis.rep.back());
      axis.mass.push_back(1.0 / cells);
      axis.within_var.push_back(width * width / 12.0);
    }
  };
  continuous(0, s_.neighbour_distance_cells);
  continuous(2, s_.horizon_cells);
  continuous(3, s_.radius_cells);
  // Max neighbours: integer ranges, finer where one more neighbour changes the most.
  GridAxis& mn = grid_.axes[1];
  const int first = static_cast<int>(std::lround(s_.prior.min[kMaxNeighbours]));
  const int last = static_cast<int>(std::lround(s_.prior.max[1]));
  static constexpr int kStarts[] = {1, 2, 3, 5, 8, 13, 21, 31, 41, 61, 1 << 30};
  const double count = last - first + 1;
  for (std::size_t c = 0; c + 1 < std::size(kStarts); ++c) {
    const int a = std::max(first, kStarts[c]), b = std::min(last, kStarts[c + 1] - 1);
    if (a > b) continue;
    const double n = b - a + 1;
    mn.lo.push_back(a);
    mn.hi.push_back(b);
    mn.rep.push_back(std::round(0.5 * (a + b)));
    mn.mid.push_back(0.5 * (a + b));
    mn.mass.push_back(n / count);
    mn.within_var.push_back((n * n - 1.0) / 12.0);
  }
  const auto& ax = grid_.axes;
  grid_.cells = ax[0].size() * ax[1].size() * ax[2].size() * ax[3].size();
  grid_.log_prior.resize(grid_.cells);
  for (std::size_t i = 0; i < ax[0].size(); ++i)
    for (std::size_t j = 0; j < ax[1].size(); ++j)
      for (std::size_t a = 0; a < ax[2].size(); ++a)
        for (std::size_t b = 0; b < ax[3].size(); ++b)
          grid_.log_prior[grid_.index(i, j, a, b)] =
              std::log(ax[0].mass[i] * ax[1].mass[j] * ax[2].mass[a] * ax[3].mass[b]);
}

double FilterEngine::reflect(std::size_t k, double u) const {
  const double lo = s_.support.min[k], hi = s_.support.max[k];
  if (u < lo) u = 2 * lo - u;
  if (u > hi) u = 2 * hi - u;
  return std::clamp(u, lo, hi);
}

sim::AgentSettings FilterEngine::agent_settings(const std::array<double, kTheta>& theta) const {
  sim::AgentSettings a;
  a.neighbor_dist_m = static_cast<float>(theta[kNeighbourDistance]);
  a.max_neighbors = std::clamp(static_cast<int>(std::lround(theta[kMaxNeighbours])), 1,
                               static_cast<int>(kMaxCandidates));
  a.time_horizon_s = static_cast<float>(theta[kHorizon]);
  a.radius_m = static_cast<float>(theta[kRadius]);
  a.max_speed_mps = s_.max_speed_mps;
  return a;
}

void FilterEngine::gather_neighbours(Filter& f, const Snapshot& snap, const SpatialGrid& grid,
                                     std::uint32_t self) const {
  // Neighbour candidates: nearest first, within the grid's largest neighbour distance, around
  // the pedestrian's snapshot position (its own state when it was not in the snapshot).
  const double max_nd = grid_.axes[0].rep.back();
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
  r = f.theta_mean[kRadius];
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
  f.log_lik.assign(grid_.cells, 0.0);
  f.rng = SplitMix64(pedestrian_seed(s_.seed, id));
  // Latin-hypercube draws of the preferred-speed prior: one stratum per member, shuffled,
  // jittered inside the stratum.
  std::vector<std::size_t> order(mk_);
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = mk_ - 1; i > 0; --i)
    std::swap(order[i], order[static_cast<std::size_t>(f.rng.next() % (i + 1))]);
  for (std::size_t i = 0; i < mk_; ++i) {
    const double q =
        (static_cast<double>(order[i]) + 0.05 + 0.9 * f.rng.uniform01()) / static_cast<double>(mk_);
    kin(f, i)[kSpeed] = s_.prior.min[kPreferredSpeed] +
                        (s_.prior.max[kPreferredSpeed] - s_.prior.min[kPreferredSpeed]) * q;
    kin(f, i)[kPx] = seen.x_m;
    kin(f, i)[kPy] = seen.y_m;
  }
  f.last_x = seen.x_m;
  f.last_y = seen.y_m;
  summarise_grid(f);
  return f;
}

void FilterEngine::summarise_grid(Filter& f) const {
  // Posterior = prior x exp(log-likelihood), normalised; per-axis means and variances (between
  // cells plus the prior's spread inside a cell) and the moments of the linear dominance part.
  const auto& ax = grid_.axes;
  f.post.resize(grid_.cells);
  double top = -1e300;
  for (std::size_t c = 0; c < grid_.cells; ++c)
    top = std::max(top, f.post[c] = grid_.log_prior[c] + f.log_lik[c]);
  double total = 0;
  for (auto& w : f.post)
    total += (w = std::exp(w - top));
  for (auto& w : f.post)
    w /= total;
  std::array<std::vector<double>, kTheta> marginal;
  for (std::size_t k = 0; k < kTheta; ++k)
    marginal[k].assign(ax[k].size(), 0.0);
  double lin = 0, lin_sq = 0;
  std::size_t c = 0;
  for (std::size_t i = 0; i < ax[0].size(); ++i)
    for (std::size_t j = 0; j < ax[1].size(); ++j)
      for (std::size_t a = 0; a < ax[2].size(); ++a)
        for (std::size_t b = 0; b < ax[3].size(); ++b, ++c) {
          const double w = f.post[c];
          marginal[0][i] += w, marginal[1][j] += w, marginal[2][a] += w, marginal[3][b] += w;
          const double l = form_.c[0] * ax[0].mid[i] + form_.c[1] * ax[1].mid[j] +
                           form_.c[2] * ax[2].mid[a] + form_.c[3] * ax[3].mid[b];
          lin += w * l;
          lin_sq += w * l * l;
        }
  double within = 0;
  for (std::size_t k = 0; k < kTheta; ++k) {
    double m = 0, m2 = 0, wv = 0;
    for (std::size_t i = 0; i < ax[k].size(); ++i) {
      m += marginal[k][i] * ax[k].mid[i];
      m2 += marginal[k][i] * ax[k].mid[i] * ax[k].mid[i];
      wv += marginal[k][i] * ax[k].within_var[i];
    }
    f.theta_mean[k] = m;
    f.theta_var[k] = std::max(0.0, m2 - m * m) + wv;
    within += static_cast<double>(form_.c[k]) * form_.c[k] * wv;
  }
  f.grid_dominance_mean = lin;
  f.grid_dominance_var = std::max(0.0, lin_sq - lin * lin) + within;
}

bool FilterEngine::predict_grid(Filter& f, sim::Vec2 position, sim::Vec2 velocity, sim::Vec2 pref,
                                double dt_s) const {
  // Neighbour distance and max neighbours act only through the neighbour set: the k nearest
  // candidates, k = min(#within neighbour distance, max neighbours). The distinct k of this step
  // are predicted once each for every (horizon, radius); every cell maps onto one of them.
  map_cells_to_neighbour_sets(f);
  const bool interacted = predict_neighbour_sets(f, position, velocity, pref, dt_s);
  update_interaction_probabilities(f);
  return interacted;
}

void FilterEngine::map_cells_to_neighbour_sets(Filter& f) const {
  const auto& ax = grid_.axes;
  f.set_sizes.clear();
  f.set_of_cell.resize(ax[0].size() * ax[1].size());
  std::vector<std::size_t> within(ax[0].size());
  for (std::size_t i = 0; i < ax[0].size(); ++i) {
    const float nd = static_cast<float>(ax[0].rep[i]);
    within[i] = static_cast<std::size_t>(
        std::lower_bound(f.candidate_dist.begin(), f.candidate_dist.end(), nd * nd) -
        f.candidate_dist.begin());
    for (std::size_t j = 0; j < ax[1].size(); ++j)
      f.set_sizes.push_back(std::min(within[i], static_cast<std::size_t>(ax[1].rep[j])));
  }
  std::vector<std::size_t> all = f.set_sizes;
  std::sort(f.set_sizes.begin(), f.set_sizes.end());
  f.set_sizes.erase(std::unique(f.set_sizes.begin(), f.set_sizes.end()), f.set_sizes.end());
  for (std::size_t ij = 0; ij < all.size(); ++ij)
    f.set_of_cell[ij] = static_cast<std::size_t>(
        std::lower_bound(f.set_sizes.begin(), f.set_sizes.end(), all[ij]) - f.set_sizes.begin());
  if (within.front() != within.back()) ++f.informative[kNeighbourDistance];
  if (within.back() > static_cast<std::size_t>(ax[1].rep.front())) ++f.informative[kMaxNeighbours];
}

bool FilterEngine::predict_neighbour_sets(Filter& f, sim::Vec2 position, sim::Vec2 velocity,
                                          sim::Vec2 pref, double dt_s) const {
  const auto& ax = grid_.axes;
  const std::size_t per_set = ax[2].size() * ax[3].size();
  const std::size_t n = f.set_sizes.size() * per_set;
  f.step_qx.resize(n), f.step_qy.resize(n), f.deviates.resize(n);
  bool interacted = false;
  for (std::size_t k = 0; k < f.set_sizes.size(); ++k)
    for (std::size_t a = 0; a < ax[2].size(); ++a)
      for (std::size_t b = 0; b < ax[3].size(); ++b) {
        const std::size_t slot = (k * ax[2].size() + a) * ax[3].size() + b;
        if (f.set_sizes[k] == 0 && (a > 0 || b > 0)) {  // free walking: one prediction
          f.step_qx[slot] = f.step_qx[k * per_set], f.step_qy[slot] = f.step_qy[k * per_set];
          f.deviates[slot] = f.deviates[k * per_set];
          continue;
        }
        sim::AgentSettings s;
        s.neighbor_dist_m = 1e9F;
        s.max_neighbors = static_cast<int>(f.set_sizes[k]);
        s.time_horizon_s = static_cast<float>(ax[2].rep[a]);
        s.radius_m = static_cast<float>(ax[3].rep[b]);
        s.max_speed_mps = s_.max_speed_mps;
        bool moved = false;
        float deviation = 0;
        sim::Vec2 v;
        const sim::Vec2 q =
            integrate(f, s, position, velocity, pref, dt_s, f.set_sizes[k], &v, &moved, &deviation);
        f.step_qx[slot] = q.x, f.step_qy[slot] = q.y;
        f.deviates[slot] =
            static_cast<unsigned char>((deviation > s_.interaction_threshold_mps ? kInteracts : 0) |
                                       (deviation > s_.held_back_threshold_mps ? kHeldBack : 0));
        interacted = interacted || moved;
      }
  return interacted;
}

void FilterEngine::update_interaction_probabilities(Filter& f) const {
  // Posterior probabilities (before this step's update) that neighbours change the velocity by
  // more than interaction_threshold_mps and by more than held_back_threshold_mps, in one pass.
  const auto& ax = grid_.axes;
  const std::size_t per_set = ax[2].size() * ax[3].size();
  double interacting = 0, held_back = 0;
  std::size_t c = 0;
  for (std::size_t i = 0; i < ax[0].size(); ++i)
    for (std::size_t j = 0; j < ax[1].size(); ++j) {
      const std::size_t base = f.set_of_cell[i * ax[1].size() + j] * per_set;
      for (std::size_t ab = 0; ab < per_set; ++ab, ++c) {
        if (f.deviates[base + ab] & kInteracts) interacting += f.post[c];
        if (f.deviates[base + ab] & kHeldBack) held_back += f.post[c];
      }
    }
  f.p_interacting = interacting;
  f.p_held_back = held_back;
}

void FilterEngine::update_grid(Filter& f, const Sighting* seen, double dt_s,
                               double pred_var) const {
  // Forgetting (the evidence window), then the step's Student-t log-likelihood of the observed
  // position under each cell's prediction. The scale is sigma^2 + model error^2 (per 0.4 s) +
  // the EAKF's predictive variance; heavy tails bound what one unexplained step can do.
  const double forget = std::exp(-dt_s / s_.window_s);
  for (auto& l : f.log_lik)
    l *= forget;
  if (seen) {
    const auto& ax = grid_.axes;
    const std::size_t per_set = ax[2].size() * ax[3].size();
    const double model_var = s_.model_error_m * s_.model_error_m * dt_s / 0.4;
    const double scale = s_.measurement_noise_m * s_.measurement_noise_m + model_var + pred_var;
    const double nu = s_.model_error_dof;
    std::vector<double> ll(f.step_qx.size());
    for (std::size_t slot = 0; slot < ll.size(); ++slot) {
      const double ex = seen->x_m - f.step_qx[slot], ey = seen->y_m - f.step_qy[slot];
      const double r2 = (ex * ex + ey * ey) / scale;
      ll[slot] =
          s_.evidence_weight * (nu > 0 ? -0.5 * (nu + 2.0) * std::log1p(r2 / nu) : -0.5 * r2);
    }
    std::size_t c = 0;
    for (std::size_t i = 0; i < ax[0].size(); ++i)
      for (std::size_t j = 0; j < ax[1].size(); ++j) {
        const double* base = ll.data() + f.set_of_cell[i * ax[1].size() + j] * per_set;
        for (std::size_t ab = 0; ab < per_set; ++ab, ++c)
          f.log_lik[c] += base[ab];
      }
  }
  summarise_grid(f);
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

FilterEngine::MeanState FilterEngine::mean_state(const Filter& f) const {
  MeanState m;
  for (std::size_t i = 0; i < mk_; ++i) {
    const double* x = kin(f, i);
    m.px += x[kPx], m.py += x[kPy], m.vx += x[kVx], m.vy += x[kVy];
    m.dir += x[kDir], m.speed += x[kSpeed];
  }
  const double nk = static_cast<double>(mk_);
  m.px /= nk, m.py /= nk, m.vx /= nk, m.vy /= nk, m.dir /= nk, m.speed /= nk;
  return m;
}

void FilterEngine::move_members(Filter& f, double dt, double scale) const {
  // EAKF members walk at their preferred velocity (default): the walking speed then identifies
  // the preferred speed, and ORCA with uncertain interaction parameters does not pull it around;
  // the grid carries the interactions. With orca_kinematics the members move with ORCA among the
  // neighbours (posterior-mean settings) when the grid says that neighbours matter now.
  bool unused = false;
  const sim::AgentSettings a_bar = agent_settings(f.theta_mean);
  const std::size_t within_bar =
      f.p_interacting >= 0.5
          ? static_cast<std::size_t>(
                std::lower_bound(f.candidate_dist.begin(), f.candidate_dist.end(),
                                 a_bar.neighbor_dist_m * a_bar.neighbor_dist_m) -
                f.candidate_dist.begin())
          : 0;
  f.prev.resize(2 * mk_);
  for (std::size_t i = 0; i < mk_; ++i)
    std::copy_n(kin(f, i) + kPx, 2, f.prev.data() + 2 * i);
  const float vmax = s_.max_speed_mps;
  for (std::size_t i = 0; i < mk_; ++i) {
    double* x = kin(f, i);
    const double speed = x[kSpeed];
    const sim::Vec2 pref{static_cast<float>(speed * std::cos(x[kDir])),
                         static_cast<float>(speed * std::sin(x[kDir]))};
    sim::Vec2 v, q;
    if (s_.orca_kinematics) {
      q = integrate(f, a_bar, {float(x[kPx]), float(x[kPy])}, {float(x[kVx]), float(x[kVy])}, pref,
                    dt, within_bar, &v, &unused);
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
}

double FilterEngine::predictive_position_variance(const Filter& f) const {
  // Predictive position variance of the EAKF (per axis), for the grid likelihood.
  const double nk = static_cast<double>(mk_);
  double var = 0, px = 0, py = 0;
  for (std::size_t i = 0; i < mk_; ++i)
    px += kin(f, i)[kPx], py += kin(f, i)[kPy];
  px /= nk, py /= nk;
  for (std::size_t i = 0; i < mk_; ++i)
    var += std::pow(kin(f, i)[kPx] - px, 2) + std::pow(kin(f, i)[kPy] - py, 2);
  var /= 2 * (nk - 1);
  return var;
}

void FilterEngine::predict_and_update(Filter& f, const Sighting& seen) const {
  const double dt = seen.time_s - f.last_time_s;
  const double scale = std::sqrt(dt / 0.4);  // noise levels are given per 0.4 s
  // Predict: every grid cell from the EAKF's mean state and preferred velocity, then the members.
  const MeanState m = mean_state(f);
  const sim::Vec2 pref_bar{static_cast<float>(m.speed * std::cos(m.dir)),
                           static_cast<float>(m.speed * std::sin(m.dir))};
  const bool interacted =
      predict_grid(f, {float(m.px), float(m.py)}, {float(m.vx), float(m.vy)}, pref_bar, dt);
  move_members(f, dt, scale);
  // Update: standing, or walking (grid evidence, then the kinematics).
  if (s_.standing_mode && standing_step(f, seen, dt, scale)) {
    // A pedestrian standing (arrived at a goal, waiting): the walker model does not apply, so
    // the step says nothing about the preferred speed or direction, nor about the interaction
    // parameters (the grid predicts a walker). The position is still tracked.
    if (!f.standing) restore_speed_before_stop(f, seen.time_s);
    f.standing = true;
    update_grid(f, nullptr, dt, 0);
    update_kinematics(f, seen, 0.0);
    relax_speed(f, dt);
    return;
  }
  const double var = predictive_position_variance(f);
  if (interacted) ++f.informative[kHorizon], ++f.informative[kRadius];
  update_grid(f, interacted ? &seen : nullptr, dt, var);
  // Held back by neighbours, the walking velocity says little about the preferred one: the
  // speed and direction learn from the step only as far as walking near the preferred velocity
  // is probable.
  update_kinematics(f, seen, 1.0 - f.p_held_back);
  ++f.informative[kPreferredSpeed];
  f.standing = false;
  remember_speed(f, seen.time_s);
  relax_speed(f, dt);
}

bool FilterEngine::standing_step(Filter& f, const Sighting& seen, double dt_s, double scale) const {
  // Two-mode switching model, filtered forward like a two-state HMM: walking at the preferred
  // velocity, or standing still (what a goal-directed agent does once at its goal, and what
  // waiting people do). Each mode's one-step prediction of the observed position is Gaussian:
  // walking = the members' predicted positions, standing = their previous positions plus
  // position noise; the measurement noise is added to both (docs/experiments.md measures a
  // third, decelerating mode).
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

void FilterEngine::update_kinematics(Filter& f, const Sighting& seen,
                                     double speed_information) const {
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
      if (s == c) continue;
      double cov = 0;
      for (std::size_t i = 0; i < mk_; ++i)
        cov += (kin(f, i)[s] - mean[s]) * (kin(f, i)[c] - mean[c]);
      // The preferred velocity learns only the share speed_information of the step.
      const double gain = s == kDir || s == kSpeed ? speed_information : 1.0;
      if (!(gain > 0)) continue;
      const double b = gain * cov / (n - 1) / var;
      for (std::size_t i = 0; i < mk_; ++i)
        kin(f, i)[s] += b * dz[i];
    }
    for (std::size_t i = 0; i < mk_; ++i)
      kin(f, i)[c] += dz[i];
  }
  for (std::size_t i = 0; i < mk_; ++i)
    kin(f, i)[kSpeed] = reflect(kPreferredSpeed, kin(f, i)[kSpeed]);
  f.last_x = seen.x_m;
  f.last_y = seen.y_m;
}

void FilterEngine::relax_speed(Filter& f, double dt_s) const {
  // Relaxation of the speed spread toward the prior's, mean kept (RTPS-style): information older
  // than about window_s fades, and the small ensemble cannot collapse. While neighbours probably
  // change the walker's velocity it relaxes faster (held_spread_s): the walk then does not show
  // the preferred speed, and the interval stays wide until free walking is seen.
  double rate = 1.0 / s_.window_s;
  if (s_.held_spread_s > 0 && !f.standing) rate += f.p_interacting / s_.held_spread_s;
  const double lambda = 1.0 - std::exp(-dt_s * rate);
  const double n = static_cast<double>(mk_);
  double mean = 0, var = 0;
  for (std::size_t i = 0; i < mk_; ++i)
    mean += kin(f, i)[kSpeed];
  mean /= n;
  for (std::size_t i = 0; i < mk_; ++i)
    var += std::pow(kin(f, i)[kSpeed] - mean, 2);
  const double sd = std::sqrt(var / (n - 1));
  if (!(sd > 1e-9) || sd >= prior_sd_[kPreferredSpeed]) return;
  const double factor = (sd + lambda * (prior_sd_[kPreferredSpeed] - sd)) / sd;
  for (std::size_t i = 0; i < mk_; ++i) {
    double& u = kin(f, i)[kSpeed];
    u = reflect(kPreferredSpeed, mean + (u - mean) * factor);
  }
}

std::pair<double, double> FilterEngine::dominance_moments(const Filter& f) const {
  // d = c0 + (linear part over the grid) + c_speed * clamp(speed); the grid part's moments are
  // kept by summarise_grid, the speed's come from the members (independent of the grid).
  double m = 0, m2 = 0;
  const double n = static_cast<double>(mk_);
  for (std::size_t i = 0; i < mk_; ++i) {
    const double u = std::clamp(static_cast<float>(kin(f, i)[kSpeed]), form_.lo[kPreferredSpeed],
                                form_.hi[kPreferredSpeed]) *
                     form_.c[kPreferredSpeed];
    m += u / n, m2 += u * u / n;
  }
  const double mean = form_.c0 + f.grid_dominance_mean + m;
  const double var = f.grid_dominance_var + std::max(0.0, m2 - m * m) * n / (n - 1);
  return {std::clamp(mean, 0.0, 1.0), std::sqrt(var)};
}

namespace {

// Quantile q of a piecewise-uniform distribution (cell masses over [lo, hi] intervals).
double cell_quantile(const GridAxis& axis, const std::vector<double>& mass, double q,
                     bool integer) {
  double cumulative = 0;
  for (std::size_t i = 0; i < axis.size(); ++i) {
    if (cumulative + mass[i] >= q && mass[i] > 0) {
      const double t = (q - cumulative) / mass[i];
      if (!integer) return axis.lo[i] + t * (axis.hi[i] - axis.lo[i]);
      const double n = axis.hi[i] - axis.lo[i] + 1;
      return axis.lo[i] + std::min(n - 1, std::floor(t * n));
    }
    cumulative += mass[i];
  }
  return axis.hi.back();
}

// Radical inverse in base b: a low-discrepancy point in [0, 1) for sample index i.
double radical_inverse(std::size_t i, std::size_t b) {
  double inv = 1.0 / static_cast<double>(b), f = inv, r = 0;
  for (; i > 0; i /= b, f *= inv)
    r += f * static_cast<double>(i % b);
  return r;
}

}  // namespace

FilterEngine::SpeedMoments FilterEngine::speed_moments(const Filter& f) const {
  const double n = static_cast<double>(mk_);
  SpeedMoments m;
  for (std::size_t i = 0; i < mk_; ++i)
    m.mean += kin(f, i)[kSpeed] / n;
  for (std::size_t i = 0; i < mk_; ++i)
    m.var += std::pow(kin(f, i)[kSpeed] - m.mean, 2) / (n - 1);
  return m;
}

void FilterEngine::summarise_parameters(const Filter& f, const SpeedMoments& speed,
                                        PedestrianEstimate& e) const {
  const auto& ax = grid_.axes;
  std::array<std::vector<double>, kTheta> marginal;
  for (std::size_t k = 0; k < kTheta; ++k)
    marginal[k].assign(ax[k].size(), 0.0);
  std::size_t c = 0;
  for (std::size_t i = 0; i < ax[0].size(); ++i)
    for (std::size_t j = 0; j < ax[1].size(); ++j)
      for (std::size_t a = 0; a < ax[2].size(); ++a)
        for (std::size_t b = 0; b < ax[3].size(); ++b, ++c) {
          marginal[0][i] += f.post[c], marginal[1][j] += f.post[c];
          marginal[2][a] += f.post[c], marginal[3][b] += f.post[c];
        }
  const double speed_mean = speed.mean, speed_var = speed.var;
  for (std::size_t k = 0; k < kP; ++k) {
    ParameterEstimate& pe = e.parameters[k];
    if (k < kTheta) {
      pe.mean = f.theta_mean[k];
      pe.sd = std::sqrt(f.theta_var[k]);
      pe.low = cell_quantile(ax[k], marginal[k], 0.05, k == 1);
      pe.high = cell_quantile(ax[k], marginal[k], 0.95, k == 1);
    } else {
      pe.mean = speed_mean;
      pe.sd = std::sqrt(speed_var);
      // Student-t quantile with mk - 1 degrees of freedom: the sd is an ensemble estimate.
      const double t95 = student_t_quantile(0.95, static_cast<double>(mk_ - 1));
      pe.low = std::max(s_.support.min[kPreferredSpeed], speed_mean - t95 * pe.sd);
      pe.high = std::min(s_.support.max[kPreferredSpeed], speed_mean + t95 * pe.sd);
    }
    pe.prior_sd = prior_sd_[k];
    pe.informative_steps = f.informative[k];
    if (pe.informative_steps == 0)
      pe.identifiability = Identifiability::none;
    else if (pe.informative_steps >= s_.min_informative_steps &&
             pe.sd < s_.identified_ratio * pe.prior_sd)
      pe.identifiability = Identifiability::identified;
    else
      pe.identifiability = Identifiability::weak;
    pe.outside_study_box = pe.mean < kMotionParameters[k].min || pe.mean > kMotionParameters[k].max;
  }
}

void FilterEngine::sample_dominance(const Filter& f, const SpeedMoments& speed,
                                    PedestrianEstimate& e) const {
  const auto& ax = grid_.axes;
  const double speed_mean = speed.mean, speed_var = speed.var;
  // Dominance: deterministic samples of the posterior. Cells by systematic sampling of the
  // grid posterior, a low-discrepancy point inside each cell (uniform prior there), the speed
  // from a Gaussian with the members' mean and sd (its quantiles through the same points).
  constexpr std::size_t kSamples = 1024;
  std::vector<double> d(kSamples);
  std::vector<double> cumulative(grid_.cells);
  std::partial_sum(f.post.begin(), f.post.end(), cumulative.begin());
  const double speed_sd = std::sqrt(speed_var);
  for (std::size_t s = 0; s < kSamples; ++s) {
    const double u = (static_cast<double>(s) + 0.5) / kSamples;
    std::size_t cell = static_cast<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), u * cumulative.back()) -
        cumulative.begin());
    cell = std::min(cell, grid_.cells - 1);
    std::size_t rest = cell;
    std::array<std::size_t, kTheta> idx{};
    for (std::size_t k = kTheta; k-- > 0;) {
      idx[k] = rest % ax[k].size();
      rest /= ax[k].size();
    }
    MotionParameters p{};
    static constexpr std::size_t kBases[] = {2, 3, 5, 7, 11};
    for (std::size_t k = 0; k < kTheta; ++k) {
      const double t = radical_inverse(s + 1, kBases[k]);
      p[k] = k == 1 ? std::floor(ax[k].lo[idx[k]] + t * (ax[k].hi[idx[k]] - ax[k].lo[idx[k]] + 1))
                    : ax[k].lo[idx[k]] + t * (ax[k].hi[idx[k]] - ax[k].lo[idx[k]]);
    }
    // Speed: mean + sd * z, z from the inverse logistic approximation of the normal quantile.
    const double t = std::clamp(radical_inverse(s + 1, kBases[4]), 1e-6, 1 - 1e-6);
    p[kPreferredSpeed] = speed_mean + speed_sd * 0.5513 * std::log(t / (1 - t));
    d[s] = dominance_of(model_, p);
  }
  double mean = 0, sq = 0;
  for (double v : d)
    mean += v / kSamples;
  for (double v : d)
    sq += (v - mean) * (v - mean) / kSamples;
  std::sort(d.begin(), d.end());
  e.dominance = mean;
  e.dominance_sd = std::sqrt(sq);
  e.dominance_low = d[static_cast<std::size_t>(0.05 * kSamples)];
  e.dominance_high = d[static_cast<std::size_t>(0.95 * kSamples) - 1];
}

PedestrianEstimate FilterEngine::summarise(const Filter& f) const {
  PedestrianEstimate e;
  e.id = f.id;
  e.frames_seen = f.frames_seen;
  e.first_time_s = f.first_time_s;
  e.last_time_s = f.last_time_s;
  e.mean_speed_mps = f.path_time_s > 0 ? f.path_m / f.path_time_s : 0;
  const SpeedMoments speed = speed_moments(f);
  summarise_parameters(f, speed, e);
  sample_dominance(f, speed, e);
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
