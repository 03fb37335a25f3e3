// Synthetic validation (docs/identify.md, "Validation"): a crowd with known, varied parameters,
// observed at 2.5 fps with Gaussian position noise, identified by the estimator; and an oracle
// bound on what the observations can say about the planning horizon at all.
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

constexpr double kMinInteraction_s = 10.0;  // the "agents that interact at least 10 s"

struct Scores {
  std::array<double, 5> mae{};
  std::array<double, 5> identified_share{};
  double speed_within_01 = 0;
  double dominance_within_01 = 0;
  double dominance_mae = 0;
  std::size_t agents = 0;
};

// Scores over the agents whose simulated interaction time is at least min_interaction_s.
Scores score(const SyntheticCrowd& crowd, const IdentifyResult& result,
             const regression::Model& model, double min_interaction_s) {
  Scores s;
  const bool verbose = std::getenv("PDM_IDENTIFY_VERBOSE") != nullptr;
  for (const auto& e : result.pedestrians) {
    const auto agent = static_cast<std::size_t>(e.id);
    if (crowd.interaction_s[agent] < min_interaction_s) continue;
    ++s.agents;
    const auto& truth = crowd.truth[agent];
    for (std::size_t k = 0; k < 5; ++k) {
      s.mae[k] += std::fabs(e.parameters[k].mean - truth[k]);
      if (e.parameters[k].identifiability == Identifiability::identified)
        s.identified_share[k] += 1;
    }
    if (std::fabs(e.parameters[4].mean - truth[4]) <= 0.1) s.speed_within_01 += 1;
    const double d_true = dominance_of(model, truth);
    s.dominance_mae += std::fabs(e.dominance - d_true);
    if (std::fabs(e.dominance - d_true) <= 0.1) s.dominance_within_01 += 1;
    if (verbose)
      std::printf(
          "  agent %2zu interacting %4.1f s true (%4.1f %2.0f %4.1f %.2f %.2f) est (%4.1f %4.1f "
          "%4.1f %.2f %.2f) d %.2f est %.2f\n",
          agent, crowd.interaction_s[agent], truth[0], truth[1], truth[2], truth[3], truth[4],
          e.parameters[0].mean, e.parameters[1].mean, e.parameters[2].mean, e.parameters[3].mean,
          e.parameters[4].mean, d_true, e.dominance);
  }
  const double n = std::max<double>(1.0, static_cast<double>(s.agents));
  for (std::size_t k = 0; k < 5; ++k)
    s.mae[k] /= n, s.identified_share[k] /= n;
  s.speed_within_01 /= n;
  s.dominance_within_01 /= n;
  s.dominance_mae /= n;
  return s;
}

void print(const std::string& label, const Scores& s) {
  std::printf(
      "%s: agents %zu | MAE nd %.2f m, mn %.2f, tau %.2f s, r %.3f m, speed %.3f m/s | "
      "identified share nd %.2f mn %.2f tau %.2f r %.2f speed %.2f | speed within 0.1: "
      "%.0f %% | dominance MAE %.3f, within 0.1: %.0f %%\n",
      label.c_str(), s.agents, s.mae[0], s.mae[1], s.mae[2], s.mae[3], s.mae[4],
      s.identified_share[0], s.identified_share[1], s.identified_share[2], s.identified_share[3],
      s.identified_share[4], 100 * s.speed_within_01, s.dominance_mae, 100 * s.dominance_within_01);
}

// Dominance error of the prior alone (no data): the prior-mean dominance against each agent's
// true dominance; the estimator has to beat it to have learnt anything.
double prior_only_dominance_mae(const SyntheticCrowd& crowd, const regression::Model& model) {
  const ParameterPrior support = EstimatorSettings{}.prior;
  double prior_mean_d = 0;
  const int n = 20000;
  std::uint64_t state = 12345;
  for (int i = 0; i < n; ++i) {
    MotionParameters p{};
    for (std::size_t k = 0; k < 5; ++k) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      const double u = static_cast<double>(state >> 11) * 0x1.0p-53;
      p[k] = support.min[k] + (support.max[k] - support.min[k]) * u;
    }
    prior_mean_d += dominance_of(model, p) / n;
  }
  double mae = 0;
  for (const auto& t : crowd.truth)
    mae += std::fabs(prior_mean_d - dominance_of(model, t));
  return mae / static_cast<double>(crowd.truth.size());
}

struct ValidationRun {
  Scores all, interacting;
  double prior_mae = 0;
  double min_interaction_s = 0, median_interaction_s = 0;
};

ValidationRun run_validation(double noise_m, std::uint64_t seed, bool orca_kinematics = false) {
  SyntheticCrowdSettings crowd_settings;
  crowd_settings.noise_m = noise_m;
  crowd_settings.seed = seed;
  const SyntheticCrowd crowd = simulate_synthetic_crowd(crowd_settings);
  EstimatorSettings settings;
  settings.measurement_noise_m = noise_m;
  settings.seed = seed;
  // For comparing with the first version's kinematics (docs/identify.md).
  settings.orca_kinematics =
      orca_kinematics || std::getenv("PDM_IDENTIFY_ORCA_KINEMATICS") != nullptr;
  // For the session-3 comparisons (docs/identify.md, "Dominance bias"): the walker-only motion
  // model, and the session-2 prior (uniform over the whole support).
  if (std::getenv("PDM_IDENTIFY_NO_STANDING_MODE")) settings.standing_mode = false;

  if (std::getenv("PDM_IDENTIFY_SUPPORT_PRIOR")) {
    settings.prior.min = settings.support.min;
    settings.prior.max = settings.support.max;
  }
  const auto model = regression::paper_model();
  const IdentifyResult result = identify_tracks(crowd.tracks, model, settings);
  ValidationRun run{score(crowd, result, model, 0.0),
                    score(crowd, result, model, kMinInteraction_s),
                    prior_only_dominance_mae(crowd, model)};
  std::vector<double> t = crowd.interaction_s;
  std::sort(t.begin(), t.end());
  run.min_interaction_s = t.front();
  run.median_interaction_s = t[t.size() / 2];
  return run;
}

void print_run(const char* sigma, std::uint64_t seed, const ValidationRun& run) {
  const std::string label = std::string("sigma ") + sigma + " seed " + std::to_string(seed);
  std::printf("%s: interaction time min %.1f s, median %.1f s\n", label.c_str(),
              run.min_interaction_s, run.median_interaction_s);
  print(label + " all", run.all);
  print(label + " interacting >= 10 s", run.interacting);
  std::printf(
      "  prior-only dominance MAE %.3f; acceptance (interacting >= 10 s) speed>=90%%: %s, "
      "dominance>=80%%: %s\n",
      run.prior_mae, run.interacting.speed_within_01 >= 0.9 ? "met" : "NOT met",
      run.interacting.dominance_within_01 >= 0.8 ? "met" : "NOT met");
}

// The brief's acceptance levels (sigma 0.05 m, agents interacting >= 10 s): speed within 0.1 m/s
// for 90 % of agents, dominance within 0.1 for 80 %. They are printed and are NOT met
// (docs/identify.md has the measured figures and the oracle bound below explains the dominance
// part). The assertions are the levels the estimator does reach, so that a regression shows up.
// Seeds 1-3, or 1..N with PDM_IDENTIFY_SEEDS=N in the environment (for the wider figures in
// docs/identify.md).
std::vector<std::uint64_t> validation_seeds() {
  std::vector<std::uint64_t> seeds = {1, 2, 3};
  if (const char* n = std::getenv("PDM_IDENTIFY_SEEDS")) {
    seeds.clear();
    for (int i = 1; i <= std::atoi(n); ++i)
      seeds.push_back(static_cast<std::uint64_t>(i));
  }
  return seeds;
}

TEST(Validation, SyntheticCrowdLowNoise) {
  for (std::uint64_t seed : validation_seeds()) {
    const ValidationRun run = run_validation(0.05, seed);
    print_run("0.05", seed, run);
    // The scene is meant to make everyone interact: most agents avoid others for >= 10 s.
    EXPECT_GE(run.interacting.agents, 20u);
    const Scores& s = run.all;
    EXPECT_GE(s.speed_within_01, 0.7);
    EXPECT_LT(s.mae[4], 0.15);
    EXPECT_LT(s.dominance_mae, run.prior_mae + 0.1);
  }
}

TEST(Validation, SyntheticCrowdHighNoise) {
  for (std::uint64_t seed : validation_seeds()) {
    const ValidationRun run = run_validation(0.15, seed);
    print_run("0.15", seed, run);
    EXPECT_LT(run.all.mae[4], 0.25);
  }
}

// The default kinematics (EAKF members walking at their preferred velocity) against the first
// version's (members also moving with ORCA): the preferred speed of the agents interacting
// >= 10 s is recovered more often (docs/identify.md, Method 1: 87.4 % against 79.7 % over ten
// seeds at sigma 0.05 m).
TEST(Validation, WalkingKinematicsRecoverSpeedBetterThanOrcaKinematics) {
  double walking = 0, orca = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    walking += run_validation(0.05, seed).interacting.speed_within_01 / 3.0;
    orca += run_validation(0.05, seed, true).interacting.speed_within_01 / 3.0;
  }
  std::printf(
      "speed within 0.1 m/s (interacting >= 10 s, seeds 1-3): walking kinematics %.1f %%, "
      "ORCA kinematics %.1f %%\n",
      100 * walking, 100 * orca);
  EXPECT_GT(walking, orca + 0.03);
}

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
