#include "pdm/identify/tracks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pdm/common/error.h"
#include "testing.h"

namespace pdm::identify {
namespace {

std::string error_of(std::string_view text, const ImportOptions& options = {}) {
  try {
    parse_tracks(text, "in.txt", options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Tracks, EthObsmatWithCrlfScientificNotationAndFrameRate) {
  const std::string text =
      "   7.8000000e+02   1.0000000e+00   8.4568443e+00   0.0000000e+00   3.5880664e+00   "
      "1.6717144e+00   0.0000000e+00   1.7629183e-01\r\n"
      "   7.8600000e+02   1.0000000e+00   9.1255301e+00   0.0000000e+00   3.6585832e+00   "
      "1.6628772e+00   0.0000000e+00   3.2672255e-01\r\n"
      "   7.8000000e+02   2.0000000e+00   1.0e+00   0.0000000e+00   2.0e+00   "
      "0   0   0\r\n";
  const TrackSet set = parse_tracks(text, "obsmat.txt", {});
  ASSERT_EQ(set.tracks.size(), 2u);
  ASSERT_EQ(set.frames.size(), 2u);
  EXPECT_EQ(set.frames[0], 780);
  EXPECT_NEAR(set.times_s[1] - set.times_s[0], 0.4, 1e-12);  // 6 frames at 15 fps
  EXPECT_NEAR(set.nominal_dt_s, 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(set.tracks[0].points[1].x_m, 9.1255301);
  EXPECT_DOUBLE_EQ(set.tracks[0].points[1].y_m, 3.6585832);  // column 5, not the zero z column
  EXPECT_EQ(set.tracks[1].id, 2);
}

TEST(Tracks, Xy4UnsortedWithDuplicatesGapsAndTabs) {
  const std::string text =
      "20\t1\t2.0\t0\n"
      "0 1 0.0 0\n"
      "10\t1\t1.0\t0\n"
      "10 1 1.0 0\n"  // exact duplicate
      "40 1 4.0 0\n"  // gap: frame 30 missing
      "10 7 5 5\n";
  ImportOptions options;
  options.dt_s = 0.4;
  const TrackSet set = parse_tracks(text, "x.txt", options);
  EXPECT_EQ(set.dropped_duplicates, 1u);
  ASSERT_EQ(set.tracks.size(), 2u);
  const Track& t = set.tracks[0];
  ASSERT_EQ(t.points.size(), 4u);
  EXPECT_DOUBLE_EQ(t.points[1].x_m, 1.0);
  // Frame step 10 = 0.4 s, frame 40 at 1.6 s.
  EXPECT_NEAR(set.times_s[t.points[3].frame_index], 1.6, 1e-12);
  options.fps = 25.0;
  const TrackSet at_fps = parse_tracks(text, "x.txt", options);
  EXPECT_NEAR(at_fps.times_s.back(), 40.0 / 25.0, 1e-12);
}

TEST(Tracks, SimulatorCsvWithHeaderComments) {
  const std::string text =
      "# pdmkit trajectories format_version=1 tool=pdm 0.1.0\n"
      "# scenario=pass_through seed=1 dt=0.1\n"
      "frame,time,agent,x,y,vx,vy\n"
      "0,0,0,-10,0,0,0\n"
      "0,0,1,3,1e-1,0,0\n"
      "1,0.1,0,-9.9,0,1,0\n";
  const TrackSet set = parse_tracks(text, "sim.csv", {});
  ASSERT_EQ(set.tracks.size(), 2u);
  EXPECT_DOUBLE_EQ(set.times_s[1], 0.1);
  EXPECT_DOUBLE_EQ(set.tracks[1].points[0].y_m, 0.1);
  EXPECT_EQ(detect_track_format(text, "sim.csv"), TrackFormat::csv);
}

TEST(Tracks, CsvWithConfiguredColumnNames) {
  const std::string text = "t_sec,person,east,north\n0.0,5,1,2\n0.5,5,1.5,2\n";
  ImportOptions options;
  options.format = TrackFormat::csv;
  options.csv_columns = {{"time", "t_sec"}, {"id", "person"}, {"x", "east"}, {"y", "north"}};
  const TrackSet set = parse_tracks(text, "c.csv", options);
  ASSERT_EQ(set.tracks.size(), 1u);
  EXPECT_DOUBLE_EQ(set.nominal_dt_s, 0.5);
  options.csv_columns["x"] = "lon";
  EXPECT_EQ(error_of(text, options), "in.txt:1: x: no column named 'lon' in the header");
}

TEST(Tracks, DetectsFormats) {
  EXPECT_EQ(detect_track_format("1 2 3 4 5 6 7 8\n", "a"), TrackFormat::eth);
  EXPECT_EQ(detect_track_format("# c\n\n1\t2\t3\t4\n", "a"), TrackFormat::xy4);
  EXPECT_THROW(detect_track_format("1 2 3\n", "a"), InputError);
  EXPECT_EQ(error_of("1 2 3 4 5\n"),
            "in.txt:1: cannot detect the format from 5 numeric columns (expected 8 for ETH "
            "obsmat, 4 for frame id x y, or a CSV header); pass --format");
}

TEST(Tracks, NonsenseIsReportedWithFileLineAndField) {
  EXPECT_EQ(error_of("0 1 0 0\n10 1 nan 0\n"), "in.txt:2: x: expected a finite number, got 'nan'");
  EXPECT_EQ(error_of("0 1 0 0\n-10 1 1 0\n"),
            "in.txt:2: frame: expected a frame number >= 0, got -10");
  EXPECT_EQ(error_of("0 1 0 0\n10 1 50 0\n"),
            "in.txt:2: x,y: pedestrian 1 moves 50.00 m in 0.400 s since line 1; expected at "
            "most 12.0 m/s (tracking error or wrong time base?)");
  EXPECT_EQ(error_of("0 1 0 0\n0 1 0.5 0\n"),
            "in.txt:2: x,y: pedestrian 1 at frame 0 has a second, different position (first at "
            "line 1)");
  EXPECT_EQ(error_of("0 1 0 0\n10 1.5 0 0\n"), "in.txt:2: id: expected an integer, got '1.5'");
  EXPECT_EQ(error_of("0 1 0 0\n10 1 0\n"),
            "in.txt:2: expected 4 columns (frame id x y), got 3 columns");
  EXPECT_EQ(error_of(""), "in.txt: no trajectory rows found");
  EXPECT_EQ(
      error_of("frame,agent,x\n0,1,2\n"),
      "in.txt:1: header: expected 'x' and 'y' columns (columns: frame or time, agent/id, x, y)");
  EXPECT_EQ(error_of("frame,agent,x,y\n0,1,2\n"),
            "in.txt:2: y: missing (row has 3 fields, header has 4)");
  EXPECT_EQ(error_of("frame,time,agent,x,y\n0,0,1,0,0\n1,0.5,2,0,0\n1,0.6,1,0,0\n"),
            "in.txt:4: time: frame 1 has time 0.6 here but 0.5 at line 3");
  ImportOptions eth;
  eth.format = TrackFormat::eth;
  EXPECT_EQ(error_of("0 1 0 0\n", eth),
            "in.txt:1: expected 8 columns (frame id x z y vx vz vy, ETH obsmat), got 4 columns");
}

TEST(Tracks, SharedEthSequenceMatchesItsReadme) {
  PDM_REQUIRE_SHARED();
  const auto path = *testing::shared_dir() / "data/trajectories/eth/obsmat.txt";
  const TrackSet set = read_tracks(path, {});
  EXPECT_EQ(set.point_count(), 8908u);
  EXPECT_EQ(set.tracks.size(), 360u);
  EXPECT_EQ(set.frames.size(), 1448u);
  EXPECT_EQ(set.frames.front(), 780);
  EXPECT_EQ(set.frames.back(), 12381);
  EXPECT_NEAR(set.nominal_dt_s, 0.4, 1e-12);
}

}  // namespace
}  // namespace pdm::identify
