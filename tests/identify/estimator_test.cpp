#include "pdm/identify/estimator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/identify/run.h"
#include "pdm/identify/synthetic.h"
#include "pdm/sim/world.h"
#include "testing.h"

namespace pdm::identify {
namespace {

TEST(Estimator, LoneWalkerGivesSpeedAndFlagsInteractionParametersUnidentifiable) {
  SyntheticCrowdSettings s;
  s.agents = 1;
  s.noise_m = 0.05;
  s.duration_s = 20;
  const auto crowd = simulate_synthetic_crowd(s);
  EstimatorSettings settings;
  settings.measurement_noise_m = 0.05;
  const auto result = identify_tracks(crowd.tracks, regression::paper_model(), settings);
  ASSERT_EQ(result.pedestrians.size(), 1u);
  const auto& e = result.pedestrians[0];
  EXPECT_NEAR(e.parameters[4].mean, crowd.truth[0][4], 0.1);
  EXPECT_EQ(e.parameters[4].identifiability, Identifiability::identified);
  // Nobody within range: nothing is learnt about the interaction parameters.
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(e.parameters[k].identifiability, Identifiability::none) << k;
    EXPECT_EQ(e.parameters[k].informative_steps, 0) << k;
    EXPECT_GT(e.parameters[k].sd, 0.7 * e.parameters[k].prior_sd) << k;
    // The posterior is the prior: uniform over the study box (its mean and 5/95 % quantiles).
    const double lo = settings.prior.min[k], hi = settings.prior.max[k];
    EXPECT_NEAR(e.parameters[k].mean, 0.5 * (lo + hi), 1e-9) << k;
    if (k != 1) {
      EXPECT_NEAR(e.parameters[k].sd, e.parameters[k].prior_sd, 1e-9) << k;
      EXPECT_NEAR(e.parameters[k].low, lo + 0.05 * (hi - lo), 1e-9) << k;
      EXPECT_NEAR(e.parameters[k].high, lo + 0.95 * (hi - lo), 1e-9) << k;
    }
  }
  // The dominance interval then reflects the horizon prior: wide.
  EXPECT_GT(e.dominance_high - e.dominance_low, 0.3);
}

// Regression: 30 fps input (the simulator's rate) gave preferred speeds near the support's lower
// edge; the filter is tuned for 0.4 s annotations and dense input is thinned to that rate.
TEST(Estimator, DenseInputThinnedToAnnotationRateGivesTheSameSpeedAs2point5Fps) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SyntheticCrowdSettings sparse;
    sparse.agents = 1;
    sparse.duration_s = 20;
    sparse.seed = seed;
    SyntheticCrowdSettings dense = sparse;
    dense.sim_dt_s = 1.0 / 30.0;
    dense.record_every = 1;
    const auto a = simulate_synthetic_crowd(sparse);
    const auto b = simulate_synthetic_crowd(dense);
    ASSERT_NEAR(b.tracks.nominal_dt_s, 1.0 / 30.0, 1e-6);
    const TrackSet thinned = subsample_tracks(b.tracks, 0.4);
    ASSERT_EQ(thinned.tracks.size(), 1u);
    ASSERT_NEAR(thinned.nominal_dt_s, 0.4, 1e-3);
    EXPECT_NEAR(static_cast<double>(thinned.frames.size()),
                static_cast<double>(b.tracks.frames.size()) / 12.0, 1.0);
    for (std::size_t k = 1; k < thinned.times_s.size(); ++k)
      EXPECT_GE(thinned.times_s[k] - thinned.times_s[k - 1], 0.399);
    EstimatorSettings settings;
    settings.measurement_noise_m = 0.05;
    const auto model = regression::paper_model();
    const double truth = a.truth[0][4];
    ASSERT_DOUBLE_EQ(truth, b.truth[0][4]);
    const auto ra = identify_tracks(a.tracks, model, settings);
    const auto rb = identify_tracks(thinned, model, settings);
    EXPECT_NEAR(ra.pedestrians[0].parameters[4].mean, truth, 0.1) << "2.5 fps, seed " << seed;
    EXPECT_NEAR(rb.pedestrians[0].parameters[4].mean, truth, 0.1) << "30 fps, seed " << seed;
  }
  // Input already at 0.4 s (ETH) is left as it is.
  SyntheticCrowdSettings s;
  s.agents = 2;
  s.duration_s = 10;
  const auto c = simulate_synthetic_crowd(s);
  const TrackSet same = subsample_tracks(c.tracks, 0.4);
  EXPECT_EQ(same.frames, c.tracks.frames);
  EXPECT_EQ(same.point_count(), c.tracks.point_count());
}

TEST(Estimator, RunIdentifyThinsA30FpsCsvAndSaysSo) {
  // A walker at 1.3 m/s, 10 s at 30 fps (301 frames) in the simulator's CSV layout.
  std::string csv = "frame,time,agent,x,y,vx,vy\n";
  for (int k = 0; k <= 300; ++k)
    csv += std::to_string(k) + "," + std::to_string(k / 30.0) + ",0," +
           std::to_string(1.3 * k / 30.0) + ",0,1.3,0\n";
  const auto dir = pdm::testing::temp_dir();
  write_file_atomic(dir / "walk.csv", csv);
  IdentifyRunOptions options;
  options.input = dir / "walk.csv";
  options.out_dir = dir / "out";
  options.progress = false;
  const auto report = run_identify(options);
  EXPECT_EQ(report.frames, 26u);  // t = 0, 0.4, ..., 10 s
  EXPECT_NE(report.summary.find("input thinned from 301 frames"), std::string::npos)
      << report.summary;
  ASSERT_EQ(report.result.pedestrians.size(), 1u);
  EXPECT_NEAR(report.result.pedestrians[0].parameters[4].mean, 1.3, 0.1);
}

TEST(Estimator, DeterministicAndIndependentOfThreadCount) {
  SyntheticCrowdSettings s;
  s.agents = 48;  // >= 32 pedestrians per frame: the parallel path runs
  s.duration_s = 12;
  const auto crowd = simulate_synthetic_crowd(s);
  EstimatorSettings one;
  one.seed = 7;
  EstimatorSettings two = one;
  two.threads = 2;
  const auto model = regression::paper_model();
  const auto a = identify_tracks(crowd.tracks, model, one);
  const auto b = identify_tracks(crowd.tracks, model, two);
  const auto c = identify_tracks(crowd.tracks, model, one);
  EXPECT_EQ(pedestrians_csv(a, ""), pedestrians_csv(b, ""));
  EXPECT_EQ(frames_csv(a, crowd.tracks, ""), frames_csv(b, crowd.tracks, ""));
  EXPECT_EQ(pedestrians_csv(a, ""), pedestrians_csv(c, ""));
  EstimatorSettings other = one;
  other.seed = 8;
  EXPECT_NE(pedestrians_csv(a, ""),
            pedestrians_csv(identify_tracks(crowd.tracks, model, other), ""));
}

TEST(Estimator, DominanceUsesStudyBoxClampedValues) {
  const auto model = regression::paper_model();
  MotionParameters slow_wide = {15, 10, 24, 0.8, 0.5};  // pref speed below the study's 1.2
  MotionParameters at_min = {15, 10, 24, 0.8, 1.2};
  EXPECT_DOUBLE_EQ(dominance_of(model, slow_wide), dominance_of(model, at_min));
  MotionParameters dominant = {3, 1, 1, 2.0, 2.2};
  EXPECT_DOUBLE_EQ(dominance_of(model, dominant), 1.0);  // raw 1.16, clamped to [0, 1]
}

TEST(Estimator, RejectsInvalidSettings) {
  const auto crowd = simulate_synthetic_crowd({});
  EstimatorSettings bad;
  bad.kinematic_members = 2;
  EXPECT_THROW(identify_tracks(crowd.tracks, regression::paper_model(), bad), InputError);
  bad = {};
  bad.measurement_noise_m = 0;
  EXPECT_THROW(identify_tracks(crowd.tracks, regression::paper_model(), bad), InputError);
  bad = {};
  bad.horizon_cells = 0;
  EXPECT_THROW(identify_tracks(crowd.tracks, regression::paper_model(), bad), InputError);
  bad = {};
  bad.evidence_weight = 0;
  EXPECT_THROW(identify_tracks(crowd.tracks, regression::paper_model(), bad), InputError);
  bad = {};
  bad.model_error_dof = -1;
  EXPECT_THROW(identify_tracks(crowd.tracks, regression::paper_model(), bad), InputError);
}

// Deliverable 6: the shared ETH sequence end to end. "Walking" = observed speed between
// consecutive annotations above 0.5 m/s.
TEST(Estimator, SharedEthSequenceEndToEnd) {
  PDM_REQUIRE_SHARED();
  IdentifyRunOptions options;
  options.input = *testing::shared_dir() / "data/trajectories/eth/obsmat.txt";
  options.out_dir = testing::temp_dir();
  options.progress = false;
  options.estimator.threads = 2;
  const auto report = run_identify(options);
  EXPECT_EQ(report.tracks, 360u);
  const TrackSet tracks = read_tracks(options.input, {});
  std::vector<double> walking;
  for (const auto& t : tracks.tracks)
    for (std::size_t k = 1; k < t.points.size(); ++k) {
      const double dt =
          tracks.times_s[t.points[k].frame_index] - tracks.times_s[t.points[k - 1].frame_index];
      const double v =
          std::hypot(t.points[k].x_m - t.points[k - 1].x_m, t.points[k].y_m - t.points[k - 1].y_m) /
          dt;
      if (v > 0.5) walking.push_back(v);
    }
  std::vector<double> pref;
  for (const auto& e : report.result.pedestrians)
    if (e.frames_seen >= 3) pref.push_back(e.parameters[4].mean);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double walking_median = median(walking), pref_median = median(pref);
  std::printf(
      "ETH: median walking speed %.3f m/s (%zu steps > 0.5 m/s), median estimated "
      "preferred speed %.3f m/s (%zu pedestrians with >= 3 annotations)\n",
      walking_median, walking.size(), pref_median, pref.size());
  EXPECT_NEAR(pref_median, walking_median, 0.2);
  for (const char* name : {"pedestrians.csv", "frames.csv", "timing.csv"})
    EXPECT_TRUE(std::filesystem::exists(options.out_dir / name)) << name;
  // The figure is drawn only with a drawing function (report::identify_tracks_png).
  EXPECT_FALSE(std::filesystem::exists(options.out_dir / "tracks.png"));
}

// A walker who arrives at a goal and stands there (RVO2's goal rule: it slows down over the last
// second and stops). A walker-only filter reads the standing frames as a slow walker and drags the
// preferred speed down; the walking/standing switching model leaves those steps out of the
// preferred speed and takes it back to before the slow-down (stop_lookback_s). Observed at 0.4 s
// with sigma 0.05 m; the last 12 s of the track are standing.
TEST(Estimator, WalkerWhoStopsAtTheGoalKeepsItsPreferredSpeed) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const double speed_mps = 1.3 + 0.2 * static_cast<double>(seed);
    sim::World world(sim::WorldSettings{0.1F, 1});
    sim::AgentSettings a;
    a.pref_speed_mps = static_cast<float>(speed_mps);
    a.max_speed_mps = 2.5F;
    const auto id = world.add_agent({0.0F, 0.0F}, a);
    world.set_goal(id, {10.0F, 2.0F});
    TrackSet tracks;
    tracks.source = "stopping walker";
    tracks.nominal_dt_s = 0.4;
    Track track;
    std::mt19937_64 noise(seed);
    auto normal = [&] {
      const double u1 = 1.0 - static_cast<double>(noise() >> 11) * 0x1.0p-53;
      const double u2 = static_cast<double>(noise() >> 11) * 0x1.0p-53;
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    };
    for (int step = 0; step <= 200; ++step) {
      if (step % 4 == 0) {
        const sim::Vec2 p = world.position(id);
        track.points.push_back(
            {tracks.frames.size(), p.x + 0.05 * normal(), p.y + 0.05 * normal()});
        tracks.frames.push_back(step / 4);
        tracks.times_s.push_back(0.1 * step);
      }
      world.step();
    }
    ASSERT_LT(std::hypot(world.position(id).x - 10.0F, world.position(id).y - 2.0F), 0.05F);
    tracks.tracks.push_back(track);
    EstimatorSettings settings;
    settings.measurement_noise_m = 0.05;
    settings.seed = seed;
    const auto model = regression::paper_model();
    const double with_mode =
        identify_tracks(tracks, model, settings).pedestrians[0].parameters[4].mean;
    settings.standing_mode = false;
    const double walker_only =
        identify_tracks(tracks, model, settings).pedestrians[0].parameters[4].mean;
    std::printf("seed %llu: true %.2f m/s, with the standing mode %.3f, walker only %.3f\n",
                static_cast<unsigned long long>(seed), speed_mps, with_mode, walker_only);
    // Measured: 1.375 / 1.732 / 1.892 m/s against 0.325 / 0.324 / 0.322 walker-only.
    EXPECT_NEAR(with_mode, speed_mps, 0.15) << "seed " << seed;
    EXPECT_LT(walker_only, speed_mps - 0.3) << "seed " << seed;
  }
}

TEST(Estimator, PriorOutsideTheSupportIsRejected) {
  TrackSet tracks;
  EstimatorSettings settings;
  settings.prior.max[2] = settings.support.max[2] + 1.0;
  EXPECT_THROW(identify_tracks(tracks, regression::paper_model(), settings), InputError);
  settings = EstimatorSettings{};
  settings.mode_change_s = 0.0;
  EXPECT_THROW(identify_tracks(tracks, regression::paper_model(), settings), InputError);
}

}  // namespace
}  // namespace pdm::identify
