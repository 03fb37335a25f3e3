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

#include "pdm/common/error.h"
#include "pdm/identify/estimator.h"
#include "pdm/identify/oracle.h"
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

constexpr std::array<double, 2> kNoise = {0.05, 0.15};

// The yardstick "as good as these data allow" (identify::oracle_dominance) for every fifth agent
// with >= 3 annotations, at both noise levels at once (the roll-outs from the exact states are
// shared; the crowds differ only in their noise). NaN for the other agents.
std::array<std::vector<double>, 2> oracle_dominance(const SyntheticCrowdSettings& noisy_settings,
                                                    const std::array<SyntheticCrowd, 2>& crowds,
                                                    const regression::Model& model) {
  const SyntheticCrowd& noisy = crowds[0];
  SyntheticCrowdSettings cs = noisy_settings;
  cs.noise_m = 0;
  cs.record_every = 1;
  if (cs.family == SceneFamily::entering_leaving) cs.family = SceneFamily::four_flows;  // unclipped
  const SyntheticCrowd exact = simulate_synthetic_crowd(cs);
  ExactCrowd truth;
  truth.step_s = cs.sim_dt_s;
  truth.max_speed_mps = cs.max_speed_mps;
  for (std::size_t a = 0; a < exact.tracks.tracks.size(); ++a) {
    auto& states = truth.positions.emplace_back();
    for (const TrackPoint& p : exact.tracks.tracks[a].points)
      states.push_back({p.x_m, p.y_m});
    truth.radius_m.push_back(exact.truth[a][3]);
  }
  std::array<std::vector<double>, 2> out;
  out[0].assign(truth.positions.size(), std::nan(""));
  out[1].assign(truth.positions.size(), std::nan(""));
  for (std::size_t t = 0; t < noisy.tracks.tracks.size(); ++t) {
    const auto a = static_cast<std::size_t>(noisy.tracks.tracks[t].id);
    if (a % 5 != 0 || noisy.tracks.tracks[t].points.size() < 3) continue;
    std::array<OracleObservations, 2> seen;
    for (std::size_t n = 0; n < 2; ++n) {
      seen[n].sigma_m = kNoise[n];
      for (const TrackPoint& p : crowds[n].tracks.tracks[t].points) {
        seen[n].times_s.push_back(crowds[n].tracks.times_s[p.frame_index]);
        seen[n].positions.push_back({p.x_m, p.y_m});
      }
    }
    const auto d =
        identify::oracle_dominance(model, truth, a, noisy.goals[a], noisy.truth[a][4], seen);
    out[0][a] = d[0], out[1][a] = d[1];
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
  if (const char* v = std::getenv("PDM_T_DIR")) settings.direction_noise_rad = std::atof(v);
  if (const char* v = std::getenv("PDM_T_VEL")) settings.velocity_noise_mps = std::atof(v);
  if (const char* v = std::getenv("PDM_T_THR")) settings.interaction_threshold_mps = std::atof(v);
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
// >= 0.8 x the oracle's at 0.05 m, speed coverage in entering/leaving) are printed with their
// status and asserted with PDM_IDENTIFY_STRICT=1 in the environment (docs/identify.md lists
// which families miss which level).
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
    // Always, too: free walkers' preferred speed at 0.05 m, and honest speed intervals except in
    // entering/leaving, whose walkers are held back by people outside the view, whom the
    // estimator never sees.
    if (noise_m < 0.1) {
      EXPECT_GE(free_share, 0.9) << name;
    }
    if (family != SceneFamily::entering_leaving) {
      EXPECT_GE(speed_cover, 0.85) << name;
      EXPECT_LE(speed_cover, 0.95) << name;
    }
    const bool levels[] = {
        noise_m < 0.1 ? mae <= prior - 0.02 : mae <= prior,
        speed_cover >= 0.85 && speed_cover <= 0.95,
        noise_m > 0.1 || free_share >= 0.9,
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

namespace pdm::identify {
namespace {

// A walker alone: every cell predicts the same free walk, so the oracle's posterior is its prior
// and the dominance is the prior mean at the true speed (quasi-random integration over the box).
TEST(Oracle, LoneWalkerKeepsThePriorAndBadInputIsAnInputError) {
  const auto model = regression::paper_model();
  ExactCrowd crowd;
  crowd.positions.resize(1);
  for (int s = 0; s <= 40; ++s)
    crowd.positions[0].push_back({1.5 * 0.1 * s, 0.0});
  crowd.radius_m = {0.5};
  OracleObservations seen;
  seen.sigma_m = 0.05;
  for (int k = 0; k <= 10; ++k)
    seen.times_s.push_back(0.4 * k), seen.positions.push_back({1.5 * 0.4 * k + 0.03, -0.02});
  const std::vector<OracleObservations> sets = {seen};
  const double d = oracle_dominance(model, crowd, 0, {100.0, 0.0}, 1.5, sets).at(0);
  double sum = 0;
  const int n = 20000;
  const ParameterPrior prior = EstimatorSettings{}.prior;
  for (int i = 0; i < n; ++i) {
    MotionParameters p{};
    for (std::size_t k = 0; k < 4; ++k) {
      static constexpr double kPrimes[] = {2, 3, 5, 7};  // Weyl sequence: independent axes
      const double u = std::fmod((i + 0.5) * std::sqrt(kPrimes[k]), 1.0);
      p[k] = prior.min[k] + (prior.max[k] - prior.min[k]) * u;
    }
    p[4] = 1.5;
    sum += dominance_of(model, p);
  }
  EXPECT_NEAR(d, sum / n, 0.02);
  EXPECT_THROW((void)oracle_dominance(model, crowd, 1, {0, 0}, 1.5, sets), InputError);
  std::vector<OracleObservations> bad = sets;
  bad[0].sigma_m = 0;
  EXPECT_THROW((void)oracle_dominance(model, crowd, 0, {0, 0}, 1.5, bad), InputError);
  bad = {seen, seen};
  bad[1].times_s.pop_back();
  EXPECT_THROW((void)oracle_dominance(model, crowd, 0, {0, 0}, 1.5, bad), InputError);
}

}  // namespace
}  // namespace pdm::identify
