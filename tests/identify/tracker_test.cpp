// The streaming Tracker: frame by frame it gives the batch's numbers bit for bit, it thins like
// subsample_tracks, and hostile calls give InputError (state kept), never a crash.
#include "pdm/identify/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/identify/run.h"
#include "pdm/identify/synthetic.h"
#include "testing.h"

namespace pdm::identify {
namespace {

std::vector<std::vector<Observation>> frames_of(const TrackSet& tracks) {
  std::vector<std::vector<Observation>> out(tracks.frames.size());
  for (const Track& t : tracks.tracks)
    for (const TrackPoint& p : t.points)
      out[p.frame_index].push_back({t.id, p.x_m, p.y_m});
  return out;
}

// A crowd whose tracks start late, end early and have gaps (pedestrians that disappear from the
// view for a while and come back), listed in each frame in descending id order.
TrackSet ragged_crowd(int agents, double sim_dt_s, int record_every) {
  SyntheticCrowdSettings s;
  s.agents = agents;
  s.duration_s = 14;
  s.sim_dt_s = sim_dt_s;
  s.record_every = record_every;
  s.seed = 5;
  TrackSet tracks = simulate_synthetic_crowd(s).tracks;
  for (Track& t : tracks.tracks) {
    std::vector<TrackPoint> kept;
    const std::size_t n = t.points.size();
    for (std::size_t k = 0; k < n; ++k) {
      const bool late_start = t.id % 3 == 1 && k < n / 4;
      const bool early_end = t.id % 3 == 2 && k > 3 * n / 4;
      const bool gap = t.id % 4 == 0 && k > n / 3 && k < n / 2;
      if (!late_start && !early_end && !gap) kept.push_back(t.points[k]);
    }
    t.points = kept;
  }
  return tracks;
}

void expect_same(const IdentifyResult& a, const IdentifyResult& b) {
  EXPECT_EQ(pedestrians_csv(a, ""), pedestrians_csv(b, ""));
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t k = 0; k < a.frames.size(); ++k) {
    EXPECT_EQ(a.frames[k].frame_index, b.frames[k].frame_index);
    EXPECT_EQ(a.frames[k].id, b.frames[k].id);
    EXPECT_EQ(a.frames[k].dominance, b.frames[k].dominance);  // bit for bit
    EXPECT_EQ(a.frames[k].dominance_sd, b.frames[k].dominance_sd);
  }
  ASSERT_EQ(a.pedestrians.size(), b.pedestrians.size());
  for (std::size_t i = 0; i < a.pedestrians.size(); ++i)
    for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
      EXPECT_EQ(a.pedestrians[i].parameters[k].mean, b.pedestrians[i].parameters[k].mean);
      EXPECT_EQ(a.pedestrians[i].parameters[k].sd, b.pedestrians[i].parameters[k].sd);
    }
}

TEST(Tracker, FrameByFrameEqualsTheBatchBitForBit) {
  const auto model = regression::paper_model();
  const TrackSet tracks = ragged_crowd(48, 0.1, 4);  // >= 32 per frame: the parallel path runs
  EstimatorSettings settings;
  settings.seed = 3;
  settings.threads = 2;
  const IdentifyResult batch = identify_tracks(tracks, model, settings);
  settings.threads = 1;
  Tracker tracker(model, settings);
  IdentifyResult streamed;
  const auto frames = frames_of(tracks);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    std::vector<Observation> frame(frames[k].rbegin(), frames[k].rend());  // any order
    tracker.observe(tracks.times_s[k], frame);
    for (const auto& row : tracker.take_frame_dominance())
      streamed.frames.push_back(row);
    // Asking in between changes nothing.
    if (!frame.empty()) {
      EXPECT_TRUE(tracker.knows(frame.front().id));
      (void)tracker.estimate(frame.front().id);
    }
  }
  streamed.pedestrians = tracker.estimates();
  EXPECT_EQ(tracker.frames_used(), tracks.frames.size());
  EXPECT_EQ(streamed.pedestrians.size(), tracks.tracks.size());
  expect_same(batch, streamed);
  for (std::size_t i = 1; i < streamed.pedestrians.size(); ++i)
    EXPECT_LT(streamed.pedestrians[i - 1].id, streamed.pedestrians[i].id);
}

TEST(Tracker, ThinsDenseInputLikeSubsampleTracks) {
  const auto model = regression::paper_model();
  const TrackSet dense = ragged_crowd(12, 1.0 / 30.0, 1);
  const TrackSet thinned = subsample_tracks(dense, kAnnotationStepS);
  ASSERT_LT(thinned.frames.size(), dense.frames.size() / 10);
  const IdentifyResult a = identify_tracks(dense, model, {});
  const IdentifyResult b = identify_tracks(thinned, model, {});
  EXPECT_EQ(a.timing.frames, thinned.frames.size());
  EXPECT_EQ(pedestrians_csv(a, ""), pedestrians_csv(b, ""));
  // Same rows; frame indices refer to each input's own frames.
  EXPECT_EQ(frames_csv(a, dense, ""), frames_csv(b, thinned, ""));
}

TEST(Tracker, CliAndLibraryGiveTheSameTable) {
  // A 30 fps CSV (the simulator's layout): pdm identify and identify_tracks on the parsed file.
  std::string csv = "frame,time,agent,x,y,vx,vy\n";
  for (int k = 0; k <= 240; ++k)
    for (int a = 0; a < 3; ++a)
      csv += std::to_string(k) + "," + std::to_string(k / 30.0) + "," + std::to_string(a) + "," +
             std::to_string(1.2 * k / 30.0 - 3.0 * a) + "," + std::to_string(0.8 * a) + ",1.2,0\n";
  const auto dir = pdm::testing::temp_dir();
  write_file_atomic(dir / "walk.csv", csv);
  IdentifyRunOptions options;
  options.input = dir / "walk.csv";
  options.out_dir = dir / "out";
  options.progress = false;
  const auto report = run_identify(options);
  const TrackSet parsed = read_tracks(options.input, options.import);
  const IdentifyResult library = identify_tracks(parsed, regression::paper_model(), {});
  EXPECT_EQ(pedestrians_csv(report.result, ""), pedestrians_csv(library, ""));
  EXPECT_EQ(report.frames, 21u);  // t = 0, 0.4, ..., 8 s
}

TEST(Tracker, HostileCallsGiveInputErrorAndKeepTheState) {
  const auto model = regression::paper_model();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Tracker tracker(model);
  Tracker reference(model);
  const std::vector<Observation> two = {{1, 0.0, 0.0}, {2, 5.0, 0.0}};
  for (Tracker* t : {&tracker, &reference}) {
    t->observe(0.0, two);
    t->observe(0.4, std::vector<Observation>{{1, 0.5, 0.0}, {2, 4.5, 0.0}});
  }
  auto expect_error = [&](double time, std::vector<Observation> frame, const std::string& word) {
    try {
      tracker.observe(time, frame);
      ADD_FAILURE() << "no error for " << word;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(word), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  };
  expect_error(0.8, {{1, nan, 0.0}}, "finite position");
  expect_error(0.8, {{1, 1.0, inf}}, "finite position");
  expect_error(0.8, {{1, 1.0, 0.0}, {2, 4.0, 0.0}, {1, 1.0, 0.1}}, "twice");
  expect_error(0.4, two, "after the previous");
  expect_error(0.1, two, "after the previous");
  expect_error(nan, two, "finite");
  expect_error(-inf, two, "finite");
  EXPECT_THROW((void)tracker.estimate(3), InputError);
  EXPECT_FALSE(tracker.knows(3));
  EXPECT_THROW(Tracker(model, {}, TrackerOptions{nan}), InputError);
  EstimatorSettings bad;
  bad.kinematic_members = 2;
  EXPECT_THROW(Tracker(model, bad), InputError);
  // The rejected calls changed nothing.
  const std::vector<Observation> next = {{1, 1.0, 0.0}, {2, 4.0, 0.0}, {3, 9.0, 9.0}};
  tracker.observe(0.8, next);
  reference.observe(0.8, next);
  IdentifyResult a, b;
  a.pedestrians = tracker.estimates();
  b.pedestrians = reference.estimates();
  EXPECT_EQ(pedestrians_csv(a, ""), pedestrians_csv(b, ""));
  EXPECT_EQ(tracker.frames_used(), 3u);
  // An empty frame and a frame inside the annotation step are fine.
  tracker.observe(1.0, {});
  tracker.observe(1.2, {});
  EXPECT_EQ(tracker.frames_used(), 4u);
  EXPECT_EQ(tracker.frames_observed(), 5u);
}

TEST(Tracker, MalformedTrackSetIsReportedNotACrash) {
  TrackSet tracks;
  tracks.source = "hand-built";
  tracks.frames = {0, 1};
  tracks.times_s = {0.0, 0.4};
  tracks.tracks.push_back({1, {{0, 0.0, 0.0}, {5, 1.0, 0.0}}});
  EXPECT_THROW(identify_tracks(tracks, regression::paper_model(), {}), InputError);
  tracks.tracks[0].points[1].frame_index = 1;
  tracks.times_s = {0.4, 0.0};
  EXPECT_THROW(identify_tracks(tracks, regression::paper_model(), {}), InputError);
  tracks.times_s = {0.0, 0.4};
  tracks.tracks[0].points[1].x_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(identify_tracks(tracks, regression::paper_model(), {}), InputError);
  tracks.tracks[0].points[1] = {0, 0.1, 0.0};  // twice in frame 0
  EXPECT_THROW(identify_tracks(tracks, regression::paper_model(), {}), InputError);
  tracks.times_s = {0.0};
  EXPECT_THROW(identify_tracks(tracks, regression::paper_model(), {}), InputError);
}

}  // namespace
}  // namespace pdm::identify
