#include "pdm/identify/oracle.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "pdm/common/error.h"
#include "pdm/identify/estimator.h"
#include "pdm/sim/orca.h"

namespace pdm::identify {
namespace {

// One axis of the oracle's grid: representative values and their prior mass.
struct OracleAxis {
  std::vector<double> rep, mass;
};

OracleAxis equal_cells(double lo, double hi, int n) {
  OracleAxis ax;
  for (int c = 0; c < n; ++c)
    ax.rep.push_back(lo + (c + 0.5) * (hi - lo) / n), ax.mass.push_back(1.0 / n);
  return ax;
}

// The whole study box: 3 neighbour-distance cells, max neighbours in 1, 2-4, 5-12, 13-40,
// 16 horizon cells and 8 radius cells.
struct OracleGrid {
  OracleAxis nd = equal_cells(3, 30, 3);
  OracleAxis mn{{1, 3, 8, 26}, {1 / 40.0, 3 / 40.0, 8 / 40.0, 28 / 40.0}};
  OracleAxis tau = equal_cells(1, 24, 16);
  OracleAxis radius = equal_cells(0.3, 2.0, 8);
  std::size_t cells() const {
    return nd.rep.size() * mn.rep.size() * tau.rep.size() * radius.rep.size();
  }
};

struct ExactView {
  const ExactCrowd& crowd;
  float step;
  sim::Vec2 position(std::size_t a, std::size_t s) const {
    return {static_cast<float>(crowd.positions[a][s][0]),
            static_cast<float>(crowd.positions[a][s][1])};
  }
  sim::Vec2 velocity(std::size_t a, std::size_t s) const {
    return s == 0 ? sim::Vec2{} : (position(a, s) - position(a, s - 1)) / step;
  }
};

// The walker's position after `n` simulator steps from step s0 with the cell's settings.
sim::Vec2 roll_out(const ExactView& view, std::size_t agent, std::size_t s0, std::size_t n,
                   const sim::AgentSettings& settings, sim::Vec2 goal, float speed,
                   std::vector<sim::OrcaNeighbor>& neighbours) {
  const std::size_t agents = view.crowd.positions.size();
  sim::OrcaAgent self;
  self.settings = settings;
  sim::Vec2 q = view.position(agent, s0), v = view.velocity(agent, s0);
  for (std::size_t h = 0; h < n; ++h) {
    neighbours.clear();
    for (std::size_t o = 0; o < agents; ++o)
      if (o != agent)
        neighbours.push_back({view.position(o, s0 + h), view.velocity(o, s0 + h),
                              static_cast<float>(view.crowd.radius_m[o])});
    sim::Vec2 pref = goal - q;
    if (sim::abs_sq(pref) > speed * speed) pref = sim::normalize(pref) * speed;
    self.position = q;
    self.velocity = v;
    self.pref_velocity = pref;
    v = sim::compute_orca_velocity(self, neighbours, view.step);
    q += v * view.step;
  }
  return q;
}

void check(const ExactCrowd& crowd, std::size_t agent, std::span<const OracleObservations> sets) {
  if (agent >= crowd.positions.size() || crowd.radius_m.size() != crowd.positions.size())
    throw InputError("oracle: agent " + std::to_string(agent) + " out of range of " +
                     std::to_string(crowd.positions.size()) + " agents (or radii missing)");
  if (!(crowd.step_s > 0)) throw InputError("oracle: step_s: expected a time > 0 s");
  for (const auto& set : sets) {
    if (!(set.sigma_m > 0)) throw InputError("oracle: sigma_m: expected a value > 0 m");
    if (set.times_s != sets.front().times_s || set.positions.size() != set.times_s.size())
      throw InputError("oracle: every observation set needs the same times, one position each");
  }
}

/// Per observation set, the accumulated Gaussian log-likelihood of every grid cell: each
/// annotation interval rolled out with ORCA from the exact state, scored against the annotation.
std::vector<std::vector<double>> grid_log_likelihoods(
    const OracleGrid& grid, const ExactCrowd& crowd, std::size_t agent, sim::Vec2 goal, float speed,
    std::span<const OracleObservations> observation_sets) {
  const ExactView view{crowd, static_cast<float>(crowd.step_s)};
  const std::size_t sets = observation_sets.size();
  // A cell's representative predicts the track only approximately: 2 cm in quadrature.
  std::vector<double> var(sets);
  for (std::size_t n = 0; n < sets; ++n)
    var[n] = observation_sets[n].sigma_m * observation_sets[n].sigma_m + 0.02 * 0.02;
  std::vector<std::vector<double>> log_lik(sets, std::vector<double>(grid.cells(), 0.0));
  std::vector<sim::OrcaNeighbor> neighbours;
  const std::size_t steps = crowd.positions[agent].size();
  const auto& times = observation_sets.front().times_s;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    const auto s0 = static_cast<std::size_t>(std::llround(times[k] / crowd.step_s));
    const auto n = static_cast<std::size_t>(std::llround((times[k + 1] - times[k]) / crowd.step_s));
    if (s0 + n >= steps) break;
    std::size_t c = 0;
    for (double v_nd : grid.nd.rep)
      for (double v_mn : grid.mn.rep)
        for (double v_tau : grid.tau.rep)
          for (double v_r : grid.radius.rep) {
            sim::AgentSettings settings;
            settings.neighbor_dist_m = static_cast<float>(v_nd);
            settings.max_neighbors = static_cast<int>(v_mn);
            settings.time_horizon_s = static_cast<float>(v_tau);
            settings.radius_m = static_cast<float>(v_r);
            settings.max_speed_mps = static_cast<float>(crowd.max_speed_mps);
            const sim::Vec2 q = roll_out(view, agent, s0, n, settings, goal, speed, neighbours);
            for (std::size_t m = 0; m < sets; ++m) {
              const auto& z = observation_sets[m].positions[k + 1];
              const double ex = z[0] - q.x, ey = z[1] - q.y;
              log_lik[m][c] -= (ex * ex + ey * ey) / (2 * var[m]);
            }
            ++c;
          }
  }
  return log_lik;
}

/// The posterior-mean dominance over the grid (prior mass times likelihood per cell).
double posterior_mean_dominance(const regression::Model& model, const OracleGrid& grid,
                                const std::vector<double>& log_lik, double preferred_speed_mps) {
  const double top = *std::max_element(log_lik.begin(), log_lik.end());
  double total = 0, mean_d = 0;
  std::size_t c = 0;
  for (std::size_t i = 0; i < grid.nd.rep.size(); ++i)
    for (std::size_t j = 0; j < grid.mn.rep.size(); ++j)
      for (std::size_t g = 0; g < grid.tau.rep.size(); ++g)
        for (std::size_t b = 0; b < grid.radius.rep.size(); ++b, ++c) {
          const double w = grid.nd.mass[i] * grid.mn.mass[j] * grid.tau.mass[g] *
                           grid.radius.mass[b] * std::exp(log_lik[c] - top);
          total += w;
          mean_d += w * dominance_of(model, {grid.nd.rep[i], grid.mn.rep[j], grid.tau.rep[g],
                                             grid.radius.rep[b], preferred_speed_mps});
        }
  return mean_d / total;
}

}  // namespace

std::vector<double> oracle_dominance(const regression::Model& model, const ExactCrowd& crowd,
                                     std::size_t agent, std::array<double, 2> goal_xy,
                                     double preferred_speed_mps,
                                     std::span<const OracleObservations> observation_sets) {
  check(crowd, agent, observation_sets);
  if (observation_sets.empty()) return {};
  const OracleGrid grid;
  const sim::Vec2 goal{static_cast<float>(goal_xy[0]), static_cast<float>(goal_xy[1])};
  const auto log_lik = grid_log_likelihoods(
      grid, crowd, agent, goal, static_cast<float>(preferred_speed_mps), observation_sets);
  std::vector<double> out;
  for (const auto& cells : log_lik)
    out.push_back(posterior_mean_dominance(model, grid, cells, preferred_speed_mps));
  return out;
}

}  // namespace pdm::identify
