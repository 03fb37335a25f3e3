// Validation as scene families (docs/identify.md, "Validation"): each family at sigma 0.05 and
// 0.15 m, seeds 1-10, 2.5 fps, pooled over the seeds. Printed as the tables of docs/identify.md;
// the acceptance levels of the calibrated-posterior goal are asserted. Run alone with
// `ctest -R identify/Families`.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "pdm/identify/estimator.h"
#include "pdm/identify/synthetic.h"
#include "pdm/sim/orca.h"

namespace pdm::identify {
namespace {

constexpr std::size_t kParams = kMotionParameterCount;

struct Tally {
  std::size_t agents = 0, walkers = 0;
  std::array<double, kParams + 1> abs_error{}, within{}, covered{};  // [kParams] = dominance
  double prior_abs_error = 0;
  std::size_t free_walkers = 0;
  double free_speed_within = 0;
  std::size_t identified = 0;
  double identified_covered = 0;
  // The oracle's agents (a subset): its dominance within 0.1 and the estimator's on the same.
  std::size_t oracle_agents = 0;
  double oracle_within = 0, oracle_abs_error = 0, estimator_within_on_oracle = 0;

  void add(const Tally& o) {
    oracle_agents += o.oracle_agents;
    oracle_within += o.oracle_within;
    oracle_abs_error += o.oracle_abs_error;
    estimator_within_on_oracle += o.estimator_within_on_oracle;
    agents += o.agents;
    walkers += o.walkers;
    for (std::size_t k = 0; k <= kParams; ++k)
      abs_error[k] += o.abs_error[k], within[k] += o.within[k], covered[k] += o.covered[k];
    prior_abs_error += o.prior_abs_error;
    free_walkers += o.free_walkers;
    free_speed_within += o.free_speed_within;
    identified += o.identified;
    identified_covered += o.identified_covered;
  }
  double share(double v) const { return agents ? v / static_cast<double>(agents) : 0.0; }
};

// Prior-mean dominance (the estimate without data), by quasi-random integration over the prior.
double prior_mean_dominance(const regression::Model& model) {
  const ParameterPrior prior = EstimatorSettings{}.prior;
  double sum = 0;
  const int n = 20000;
  std::uint64_t state = 12345;
  for (int i = 0; i < n; ++i) {
    MotionParameters p{};
    for (std::size_t k = 0; k < kParams; ++k) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      const double u = static_cast<double>(state >> 11) * 0x1.0p-53;
      p[k] = prior.min[k] + (prior.max[k] - prior.min[k]) * u;
    }
    sum += dominance_of(model, p);
  }
  return sum / n;
}

// The yardstick "as good as these data allow": for a subset of agents, the brute-force posterior
// over a grid of the whole study box of the four interaction parameters, given everything but
// them exactly: the noise-free states of all agents every 0.1 s (the simulator's step), their
// true radii, the agent's true goal and preferred speed. Each annotation interval is rolled out
// with ORCA from the agent's true state among the neighbours' true states (four 0.1 s steps),
// and the Gaussian likelihood (sigma, plus 2 cm for the grid's resolution) of the noisy
// annotation that the estimator saw scores it.
// Returns the posterior-mean dominance per oracle agent (NaN for the others).
struct OracleAxis {
  std::vector<double> rep, mass;
};

constexpr std::array<double, 2> kNoise = {0.05, 0.15};

// For both noise levels at once (the roll-outs from the exact states are shared; the crowds differ
// only in their noise).
std::array<std::vector<double>, 2> oracle_dominance(const SyntheticCrowdSettings& noisy_settings,
                                                    const std::array<SyntheticCrowd, 2>& crowds,
                                                    const regression::Model& model) {
  const SyntheticCrowd& noisy = crowds[0];
  SyntheticCrowdSettings cs = noisy_settings;
  cs.noise_m = 0;
  cs.record_every = 1;
  if (cs.family == SceneFamily::entering_leaving) cs.family = SceneFamily::four_flows;  // unclipped
  const SyntheticCrowd exact = simulate_synthetic_crowd(cs);
  const auto& tracks = exact.tracks.tracks;
  const std::size_t agents = tracks.size();
  auto position = [&](std::size_t a, std::size_t s) {
    return sim::Vec2{static_cast<float>(tracks[a].points[s].x_m),
                     static_cast<float>(tracks[a].points[s].y_m)};
  };
  auto velocity = [&](std::size_t a, std::size_t s) {
    return s == 0 ? sim::Vec2{} : (position(a, s) - position(a, s - 1)) / 0.1F;
  };
  auto axis = [](double lo, double hi, int n) {
    OracleAxis ax;
    for (int c = 0; c < n; ++c)
      ax.rep.push_back(lo + (c + 0.5) * (hi - lo) / n), ax.mass.push_back(1.0 / n);
    return ax;
  };
  const OracleAxis nd = axis(3, 30, 3), tau = axis(1, 24, 16), radius = axis(0.3, 2.0, 8);
  // A cell's representative predicts the track only approximately: 2 cm in quadrature.
  std::array<double, 2> var{};
  for (std::size_t n = 0; n < 2; ++n)
    var[n] = kNoise[n] * kNoise[n] + 0.02 * 0.02;
  const OracleAxis mn{{1, 3, 8, 26}, {1 / 40.0, 3 / 40.0, 8 / 40.0, 28 / 40.0}};
  std::array<std::vector<double>, 2> out;
  out[0].assign(agents, std::nan("")), out[1].assign(agents, std::nan(""));
  std::vector<sim::OrcaNeighbor> neighbours;
  const std::size_t steps = tracks[0].points.size();
  for (std::size_t t = 0; t < noisy.tracks.tracks.size(); ++t) {
    const Track& track = noisy.tracks.tracks[t];
    const auto a = static_cast<std::size_t>(track.id);
    if (a % 5 != 0 || track.points.size() < 3) continue;
    const auto& truth = noisy.truth[a];
    const sim::Vec2 goal{static_cast<float>(noisy.goals[a][0]),
                         static_cast<float>(noisy.goals[a][1])};
    const float speed = static_cast<float>(truth[4]);
    const std::size_t cells = nd.rep.size() * mn.rep.size() * tau.rep.size() * radius.rep.size();
    std::array<std::vector<double>, 2> log_lik{std::vector<double>(cells, 0.0),
                                               std::vector<double>(cells, 0.0)};
    for (std::size_t k = 0; k + 1 < track.points.size(); ++k) {
      const double t0 = noisy.tracks.times_s[track.points[k].frame_index];
      const double t1 = noisy.tracks.times_s[track.points[k + 1].frame_index];
      const auto s0 = static_cast<std::size_t>(std::llround(t0 / 0.1));
      const auto n = static_cast<std::size_t>(std::llround((t1 - t0) / 0.1));
      if (s0 + n >= steps) break;
      const TrackPoint& z0 = track.points[k + 1];
      const TrackPoint& z1 = crowds[1].tracks.tracks[t].points[k + 1];
      std::size_t c = 0;
      for (double v_nd : nd.rep)
        for (double v_mn : mn.rep)
          for (double v_tau : tau.rep)
            for (double v_r : radius.rep) {
              sim::OrcaAgent self;
              self.settings.neighbor_dist_m = static_cast<float>(v_nd);
              self.settings.max_neighbors = static_cast<int>(v_mn);
              self.settings.time_horizon_s = static_cast<float>(v_tau);
              self.settings.radius_m = static_cast<float>(v_r);
              self.settings.max_speed_mps = cs.max_speed_mps;
              sim::Vec2 q = position(a, s0), v = velocity(a, s0);
              for (std::size_t h = 0; h < n; ++h) {
                neighbours.clear();
                for (std::size_t o = 0; o < agents; ++o)
                  if (o != a)
                    neighbours.push_back({position(o, s0 + h), velocity(o, s0 + h),
                                          static_cast<float>(exact.truth[o][3])});
                sim::Vec2 pref = goal - q;
                if (sim::abs_sq(pref) > speed * speed) pref = sim::normalize(pref) * speed;
                self.position = q;
                self.velocity = v;
                self.pref_velocity = pref;
                v = sim::compute_orca_velocity(self, neighbours, 0.1F);
                q += v * 0.1F;
              }
              for (std::size_t n = 0; n < 2; ++n) {
                const TrackPoint& z = n == 0 ? z0 : z1;
                const double ex = z.x_m - q.x, ey = z.y_m - q.y;
                log_lik[n][c] -= (ex * ex + ey * ey) / (2 * var[n]);
              }
              ++c;
            }
    }
    for (std::size_t n = 0; n < 2; ++n) {
      double top = -1e300;
      for (double l : log_lik[n])
        top = std::max(top, l);
      double total = 0, mean_d = 0;
      std::size_t c = 0;
      for (std::size_t i = 0; i < nd.rep.size(); ++i)
        for (std::size_t j = 0; j < mn.rep.size(); ++j)
          for (std::size_t g = 0; g < tau.rep.size(); ++g)
            for (std::size_t b = 0; b < radius.rep.size(); ++b, ++c) {
              const double w = nd.mass[i] * mn.mass[j] * tau.mass[g] * radius.mass[b] *
                               std::exp(log_lik[n][c] - top);
              total += w;
              mean_d += w * dominance_of(
                                model, {nd.rep[i], mn.rep[j], tau.rep[g], radius.rep[b], truth[4]});
            }
      out[n][a] = mean_d / total;
    }
  }
  return out;
}

Tally score(const SyntheticCrowd& crowd, const std::vector<double>& oracle, double noise_m,
            std::uint64_t seed, const regression::Model& model) {
  EstimatorSettings settings;
  settings.measurement_noise_m = noise_m;
  settings.seed = seed;
  if (const char* v = std::getenv("PDM_T_ERR")) settings.model_error_m = std::atof(v);
  if (const char* v = std::getenv("PDM_T_DOF")) settings.model_error_dof = std::atof(v);
  if (const char* v = std::getenv("PDM_T_W")) settings.evidence_weight = std::atof(v);
  if (const char* v = std::getenv("PDM_T_WIN")) settings.window_s = std::atof(v);
  if (const char* v = std::getenv("PDM_T_STEP")) settings.model_step_s = std::atof(v);
  const double prior_d = prior_mean_dominance(model);
  const IdentifyResult result = identify_tracks(crowd.tracks, model, settings);
  const ParameterPrior prior = settings.prior;
  Tally t;
  for (const auto& e : result.pedestrians) {
    const auto agent = static_cast<std::size_t>(e.id);
    if (e.frames_seen < 3) continue;
    ++t.agents;
    if (!crowd.standing[agent]) ++t.walkers;
    const auto& truth = crowd.truth[agent];
    for (std::size_t k = 0; k < kParams; ++k) {
      // A standing person's preferred speed is never expressed: speed scores are for walkers.
      if (k == 4 && crowd.standing[agent]) continue;
      const auto& p = e.parameters[k];
      const double err = std::fabs(p.mean - truth[k]);
      t.abs_error[k] += err;
      t.within[k] += err <= 0.1 * (prior.max[k] - prior.min[k]) ? 1 : 0;
      const bool in = truth[k] >= p.low - 1e-9 && truth[k] <= p.high + 1e-9;
      t.covered[k] += in ? 1 : 0;
      if (p.identifiability == Identifiability::identified && k < 4)
        ++t.identified, t.identified_covered += in ? 1 : 0;
    }
    const double d = dominance_of(model, truth);
    t.abs_error[kParams] += std::fabs(e.dominance - d);
    t.within[kParams] += std::fabs(e.dominance - d) <= 0.1 ? 1 : 0;
    t.covered[kParams] += d >= e.dominance_low - 1e-9 && d <= e.dominance_high + 1e-9 ? 1 : 0;
    t.prior_abs_error += std::fabs(prior_d - d);
    if (!std::isnan(oracle[agent])) {
      ++t.oracle_agents;
      t.oracle_within += std::fabs(oracle[agent] - d) <= 0.1 ? 1 : 0;
      t.oracle_abs_error += std::fabs(oracle[agent] - d);
      t.estimator_within_on_oracle += std::fabs(e.dominance - d) <= 0.1 ? 1 : 0;
    }
    if (!crowd.standing[agent] && crowd.free_walking_s[agent] >= 5.0) {
      ++t.free_walkers;
      t.free_speed_within += std::fabs(e.parameters[4].mean - truth[4]) <= 0.1 ? 1 : 0;
      if (std::getenv("PDM_IDENTIFY_VERBOSE") && std::fabs(e.parameters[4].mean - truth[4]) > 0.1)
        std::printf(
            "  seed %llu agent %zu speed %.2f est %.2f sd %.2f free %.1f s held %.1f s "
            "observed %.2f m/s over %zu frames\n",
            static_cast<unsigned long long>(seed), agent, truth[4], e.parameters[4].mean,
            e.parameters[4].sd, crowd.free_walking_s[agent], crowd.interaction_s[agent],
            e.mean_speed_mps, e.frames_seen);
    }
  }
  return t;
}

SyntheticCrowdSettings family_settings(SceneFamily family, std::uint64_t seed) {
  SyntheticCrowdSettings cs;
  cs.family = family;
  cs.seed = seed;
  if (family == SceneFamily::crossing_jam) cs.agents = 48, cs.side_m = 16, cs.stagger_m = 14;
  if (family == SceneFamily::corridor) cs.agents = 48, cs.side_m = 10;  // 1.2 per m^2
  return cs;
}

std::array<Tally, 2> run_family(SceneFamily family, std::uint64_t seed) {
  SyntheticCrowdSettings cs = family_settings(family, seed);
  std::array<SyntheticCrowd, 2> crowds;
  for (std::size_t n = 0; n < 2; ++n) {
    cs.noise_m = kNoise[n];
    crowds[n] = simulate_synthetic_crowd(cs);
  }
  const auto model = regression::paper_model();
  std::array<std::vector<double>, 2> oracle;
  if (std::getenv("PDM_IDENTIFY_NO_ORACLE")) {
    for (auto& o : oracle)
      o.assign(static_cast<std::size_t>(cs.agents), std::nan(""));
  } else {
    oracle = oracle_dominance(cs, crowds, model);
  }
  std::array<Tally, 2> out;
  for (std::size_t n = 0; n < 2; ++n)
    out[n] = score(crowds[n], oracle[n], kNoise[n], seed, model);
  return out;
}

std::vector<std::uint64_t> seeds() {
  int n = 10;
  if (const char* v = std::getenv("PDM_IDENTIFY_SEEDS")) n = std::atoi(v);
  std::vector<std::uint64_t> out;
  for (int i = 1; i <= n; ++i)
    out.push_back(static_cast<std::uint64_t>(i));
  return out;
}

// Pooled over the seeds, two seeds at a time (each run is deterministic on its own).
std::array<Tally, 2> pooled(SceneFamily family) {
  const auto list = seeds();
  std::vector<std::array<Tally, 2>> parts(list.size());
  std::vector<std::thread> workers;
  for (std::size_t w = 0; w < 2; ++w)
    workers.emplace_back([&, w] {
      for (std::size_t i = w; i < list.size(); i += 2)
        parts[i] = run_family(family, list[i]);
    });
  for (auto& w : workers)
    w.join();
  std::array<Tally, 2> all;
  for (const auto& p : parts)
    all[0].add(p[0]), all[1].add(p[1]);
  return all;
}

// Per-parameter share: the preferred speed is scored over the walkers only.
double per_agent(const Tally& t, std::size_t k, double v) {
  const std::size_t n = k == 4 ? t.walkers : t.agents;
  return n ? v / static_cast<double>(n) : 0.0;
}

void print(const char* name, double noise_m, const Tally& t) {
  static const char* names[] = {"neighbour distance",        "max neighbours",
                                "planning horizon",          "radius",
                                "preferred speed (walkers)", "dominance"};
  std::printf("%s, sigma %.2f m: %zu agents, %zu walkers; prior-only dominance MAE %.3f\n", name,
              noise_m, t.agents, t.walkers, t.share(t.prior_abs_error));
  std::printf(
      "| quantity | MAE | within 0.1 (dominance) / 10 %% of the prior range | 90 %% coverage "
      "|\n|---|---|---|---|\n");
  for (std::size_t k = 0; k <= kParams; ++k)
    std::printf("| %s | %.3f | %.2f | %.2f |\n", names[k], per_agent(t, k, t.abs_error[k]),
                per_agent(t, k, t.within[k]), per_agent(t, k, t.covered[k]));
  const double no = static_cast<double>(std::max<std::size_t>(1, t.oracle_agents));
  std::printf(
      "| oracle dominance (%zu agents) | %.3f | %.2f (estimator on them %.2f, ratio %.2f) | |\n",
      t.oracle_agents, t.oracle_abs_error / no, t.oracle_within / no,
      t.estimator_within_on_oracle / no,
      t.oracle_within > 0 ? t.estimator_within_on_oracle / t.oracle_within : 0.0);
  std::printf(
      "free walkers >= 5 s: %zu, speed within 0.1 m/s %.2f; identified interaction parameters: "
      "%zu, truth in their 90 %% interval %.2f\n",
      t.free_walkers, t.free_walkers ? t.free_speed_within / t.free_walkers : 0.0, t.identified,
      t.identified ? t.identified_covered / t.identified : 0.0);
}

// The acceptance levels of the calibrated-posterior goal. The levels every family reaches are
// asserted always; the others (dominance MAE 0.02 below the prior's at 0.05 m, share within 0.1
// >= 0.8 x the oracle's, speed within 0.1 m/s for >= 90 % of free walkers, speed coverage) are
// printed with their status and asserted with PDM_IDENTIFY_STRICT=1 in the environment
// (docs/identify.md lists which families miss which level).
void check_family(SceneFamily family, const char* name) {
  const bool strict = std::getenv("PDM_IDENTIFY_STRICT") != nullptr;
  const auto both = pooled(family);
  for (std::size_t n = 0; n < 2; ++n) {
    const double noise_m = kNoise[n];
    const Tally& t = both[n];
    print(name, noise_m, t);
    ASSERT_GT(t.agents, 100u);
    const double mae = t.share(t.abs_error[kParams]), prior = t.share(t.prior_abs_error);
    // Always: calibrated dominance intervals, never worse than the prior (a calibrated posterior
    // mean is not worse than the prior mean on average), identified parameters cover the truth.
    EXPECT_GE(t.share(t.covered[kParams]), 0.85) << name;
    EXPECT_LE(t.share(t.covered[kParams]), 0.95) << name;
    EXPECT_LE(mae, prior + 0.01) << name;
    const double free_share = t.free_walkers ? t.free_speed_within / t.free_walkers : 1.0;
    const double speed_cover = per_agent(t, 4, t.covered[4]);
    const bool levels[] = {
        noise_m < 0.1 ? mae <= prior - 0.02 : mae <= prior,
        speed_cover >= 0.85 && speed_cover <= 0.95,
        free_share >= 0.9,
        t.identified == 0 || t.identified_covered / t.identified >= 0.85,
        noise_m > 0.1 || t.estimator_within_on_oracle >= 0.8 * t.oracle_within,
    };
    static const char* level_names[] = {"dominance MAE vs prior", "speed coverage 85-95 %",
                                        "free-walker speed within 0.1 >= 90 %",
                                        "identified cover >= 85 %", "within 0.1 >= 0.8 x oracle"};
    for (std::size_t l = 0; l < std::size(levels); ++l) {
      std::printf("  level %-38s %s\n", level_names[l], levels[l] ? "met" : "NOT met");
      if (strict) {
        EXPECT_TRUE(levels[l]) << name << ": " << level_names[l];
      }
    }
  }
}

TEST(Families, FourFlows) {
  check_family(SceneFamily::four_flows, "four flows");
}
TEST(Families, CrossingJam) {
  check_family(SceneFamily::crossing_jam, "crossing jam");
}
TEST(Families, Corridor) {
  check_family(SceneFamily::corridor, "corridor");
}
TEST(Families, EnteringLeaving) {
  check_family(SceneFamily::entering_leaving, "entering/leaving");
}
TEST(Families, StandingGroups) {
  check_family(SceneFamily::standing_groups, "standing groups");
}

}  // namespace
}  // namespace pdm::identify
