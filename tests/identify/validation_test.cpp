// An oracle bound on what the observations of the four-flow validation scene can say about the
// planning horizon at all (docs/identify.md, "Validation"; the estimator's validation is
// families_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pdm/identify/estimator.h"
#include "pdm/identify/synthetic.h"
#include "pdm/sim/orca.h"

namespace pdm::identify {
namespace {

constexpr double kMinInteraction_s = 10.0;  // agents that interact at least 10 s

// Oracle bound on the planning horizon. Everything but tau is given exactly: noise-free states
// at the simulator's 0.1 s, the neighbours' true trajectories and radii, the agent's true other
// parameters and goal direction. Each 1.6 s window (four 2.5 fps annotations) is rolled out with
// ORCA from the true state, once with the true tau and once with each tau of a grid; the squared
// position differences at the annotation times, over sigma^2 and summed over the whole track, give
// the chi-square by which noisy annotations could tell that tau from the truth. A tau with
// chi-square < 4 (two standard deviations) cannot be told apart by any estimator that uses the
// same windows. The share of agents whose indistinguishable taus all lie within 2.5 s of the true
// one (0.089 in dominance) bounds how often tau can be pinned down well enough for the dominance
// target.
struct OracleBound {
  std::size_t agents = 0;
  double reproduced = 0;      // share whose true-tau roll-outs reproduce the track (< 2 cm rms)
  double identifiable = 0;    // share with every indistinguishable tau within 2.5 s
  double median_width_s = 0;  // median width of the indistinguishable tau set
};

OracleBound oracle_horizon_bound(double noise_m, std::uint64_t seed) {
  SyntheticCrowdSettings cs;
  cs.seed = seed;
  cs.noise_m = 0;
  cs.record_every = 1;
  const SyntheticCrowd crowd = simulate_synthetic_crowd(cs);
  const auto& tracks = crowd.tracks.tracks;
  const std::size_t steps = tracks[0].points.size();
  auto position = [&](std::size_t a, std::size_t s) {
    return sim::Vec2{static_cast<float>(tracks[a].points[s].x_m),
                     static_cast<float>(tracks[a].points[s].y_m)};
  };
  // World: position += velocity * dt, so the velocity used over step s-1 -> s is exact here.
  auto velocity = [&](std::size_t a, std::size_t s) {
    return s == 0 ? sim::Vec2{} : (position(a, s) - position(a, s - 1)) / 0.1F;
  };
  // The goals of synthetic.cpp: 200 m beyond the far side, at the start's lateral offset.
  const float far = static_cast<float>(cs.side_m / 2.0 + 200.0);
  auto goal_of = [&](std::size_t a) {
    const sim::Vec2 start = position(a, 0);
    switch (a % 4) {
      case 0:
        return sim::Vec2{far, start.y};
      case 1:
        return sim::Vec2{-far, start.y};
      case 2:
        return sim::Vec2{start.x, far};
      default:
        return sim::Vec2{start.x, -far};
    }
  };
  constexpr std::size_t kWindow = 16, kEvery = 4;
  std::vector<double> grid;
  for (double tau = 1.0; tau <= 24.0 + 1e-9; tau += 0.5)
    grid.push_back(tau);
  OracleBound bound;
  std::vector<double> widths;
  std::vector<sim::OrcaNeighbor> neighbours;
  for (std::size_t a = 0; a < tracks.size(); ++a) {
    if (crowd.interaction_s[a] < kMinInteraction_s) continue;
    ++bound.agents;
    const auto& p = crowd.truth[a];
    auto roll_out = [&](double tau, std::size_t s0, std::vector<sim::Vec2>& path) {
      sim::OrcaAgent agent;
      agent.settings.neighbor_dist_m = static_cast<float>(p[0]);
      agent.settings.max_neighbors = static_cast<int>(p[1]);
      agent.settings.time_horizon_s = static_cast<float>(tau);
      agent.settings.radius_m = static_cast<float>(p[3]);
      agent.settings.max_speed_mps = cs.max_speed_mps;
      const sim::Vec2 goal = goal_of(a);
      sim::Vec2 q = position(a, s0), v = velocity(a, s0);
      path.clear();
      for (std::size_t h = 0; h < kWindow; ++h) {
        neighbours.clear();
        for (std::size_t o = 0; o < tracks.size(); ++o)
          if (o != a)
            neighbours.push_back(
                {position(o, s0 + h), velocity(o, s0 + h), static_cast<float>(crowd.truth[o][3])});
        agent.position = q;
        agent.velocity = v;
        agent.pref_velocity = sim::normalize(goal - q) * static_cast<float>(p[4]);
        v = sim::compute_orca_velocity(agent, neighbours, 0.1F);
        q += v * 0.1F;
        path.push_back(q);
      }
    };
    std::vector<double> chi2(grid.size(), 0.0);
    double err_sq = 0;
    std::size_t err_n = 0;
    std::vector<sim::Vec2> truth_path, path;
    for (std::size_t s0 = 1; s0 + kWindow < steps; s0 += kWindow) {
      roll_out(p[2], s0, truth_path);
      for (std::size_t h = 0; h < kWindow; ++h, ++err_n)
        err_sq += sim::abs_sq(truth_path[h] - position(a, s0 + h + 1));
      for (std::size_t g = 0; g < grid.size(); ++g) {
        roll_out(grid[g], s0, path);
        for (std::size_t h = kEvery - 1; h < kWindow; h += kEvery)
          chi2[g] += sim::abs_sq(path[h] - truth_path[h]) / (noise_m * noise_m);
      }
    }
    if (std::sqrt(err_sq / static_cast<double>(err_n)) < 0.02) bound.reproduced += 1;
    double lo = p[2], hi = p[2];
    for (std::size_t g = 0; g < grid.size(); ++g)
      if (chi2[g] < 4.0) lo = std::min(lo, grid[g]), hi = std::max(hi, grid[g]);
    widths.push_back(hi - lo);
    if (p[2] - lo <= 2.5 && hi - p[2] <= 2.5) bound.identifiable += 1;
  }
  const double n = static_cast<double>(std::max<std::size_t>(bound.agents, 1));
  bound.reproduced /= n;
  bound.identifiable /= n;
  std::sort(widths.begin(), widths.end());
  if (!widths.empty()) bound.median_width_s = widths[widths.size() / 2];
  return bound;
}

TEST(Validation, OracleBoundOnPlanningHorizon) {
  for (double noise_m : {0.05, 0.15})
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const OracleBound b = oracle_horizon_bound(noise_m, seed);
      std::printf(
          "oracle sigma %.2f seed %llu: %zu agents interacting >= 10 s | true-tau roll-outs "
          "reproduce the track for %.0f %% | tau pinned within 2.5 s for %.0f %% | median width "
          "of the indistinguishable tau set %.1f s\n",
          noise_m, static_cast<unsigned long long>(seed), b.agents, 100 * b.reproduced,
          100 * b.identifiable, b.median_width_s);
      // The roll-outs are the estimator's motion model: they must reproduce the simulator.
      EXPECT_GE(b.reproduced, 0.9);
      EXPECT_GT(b.agents, 0u);
    }
}

}  // namespace
}  // namespace pdm::identify
