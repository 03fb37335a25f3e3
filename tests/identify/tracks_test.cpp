#include "pdm/identify/tracks.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/identify/estimator.h"
#include "pdm/identify/homography.h"
#include "pdm/regression/model.h"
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

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A PeTrack export in cm at 16 fps (CRLF, header comments): pedestrian 1 walks +x at 1.3 m/s from
// x = -3 m, pedestrian 2 walks -x at 1.0 m/s from frame 8; heights in the z column.
constexpr double kPetrackFps = 16;
double petrack_x_m(int id, int frame) {
  return id == 1 ? -3.0 + 1.3 * frame / kPetrackFps : 3.0 - 1.0 * (frame - 8) / kPetrackFps;
}
double petrack_y_m(int id) {
  return id == 1 ? 0.5 : -0.8;
}

std::string petrack_text(std::string_view column_header) {
  std::string text = "# PeTrack project: corridor.pet\r\n# raw trajectory file: c.trc\r\n";
  text += std::string(column_header) + "\r\n";
  for (int id = 1; id <= 2; ++id)
    for (int frame = id == 1 ? 0 : 8; frame < 48; ++frame)
      text += std::to_string(id) + " " + std::to_string(frame) + " " +
              format_fixed(petrack_x_m(id, frame) * 100, 3) + " " +
              format_fixed(petrack_y_m(id) * 100, 3) + " 175.20\r\n";
  return text;
}

void expect_petrack_metres_and_times(const TrackSet& set) {
  ASSERT_EQ(set.tracks.size(), 2u);
  ASSERT_EQ(set.frames.size(), 48u);
  EXPECT_NEAR(set.nominal_dt_s, 1 / kPetrackFps, 1e-12);
  for (std::size_t k = 0; k < set.frames.size(); ++k)
    EXPECT_NEAR(set.times_s[k], static_cast<double>(set.frames[k]) / kPetrackFps, 1e-12);
  for (const Track& track : set.tracks) {
    ASSERT_EQ(track.points.size(), track.id == 1 ? 48u : 40u);
    for (const TrackPoint& p : track.points) {
      const int frame = static_cast<int>(set.frames[p.frame_index]);
      EXPECT_NEAR(p.x_m, petrack_x_m(static_cast<int>(track.id), frame), 1e-9);
      EXPECT_NEAR(p.y_m, petrack_y_m(static_cast<int>(track.id)), 1e-9);
    }
  }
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
            "obsmat, 4 for frame id x y, a CSV header, or a PeTrack '# id frame x y z' header); "
            "pass --format");
  EXPECT_EQ(detect_track_format("# id frame x/cm y/cm z/cm\r\n1 0 1 2 3\r\n", "a"),
            TrackFormat::petrack);
  EXPECT_EQ(detect_track_format("# PeTrack project: a.pet\n1 0 1 2\n", "a"), TrackFormat::petrack);
}

TEST(Tracks, NonsenseIsReportedWithFileLineAndField) {
  EXPECT_EQ(error_of("0 1 0 0\n10 1 nan 0\n"), "in.txt:2: x: expected a finite number, got 'nan'");
  EXPECT_EQ(error_of("0 1 0 0\n-10 1 1 0\n"),
            "in.txt:2: frame: expected a frame number >= 0, got -10");
  // One 50 m jump among walking steps (median 1 m/s): a tracking error, not a unit.
  EXPECT_EQ(error_of("0 1 0 0\n10 1 0.4 0\n20 1 0.8 0\n30 1 50 0\n"),
            "in.txt:4: x,y: pedestrian 1 moves 49.20 m in 0.400 s since line 3; expected at "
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

TEST(Tracks, PetrackInCmAt16FpsGivesMetresAndFrameTimes) {
  const std::string text = petrack_text("# id frame x/cm y/cm z/cm");
  ImportOptions options;
  options.format = TrackFormat::petrack;
  options.units = LengthUnit::cm;
  options.fps = 16;
  expect_petrack_metres_and_times(parse_tracks(text, "p.txt", options));
  // Auto-detected from the header, the unit taken from "x/cm".
  ImportOptions detected;
  detected.fps = 16;
  EXPECT_EQ(detect_track_format(text, "p.txt"), TrackFormat::petrack);
  expect_petrack_metres_and_times(parse_tracks(text, "p.txt", detected));
  // A header without units needs --units cm.
  const std::string bare = petrack_text("# id frame x y z");
  expect_petrack_metres_and_times(parse_tracks(bare, "p.txt", options));
}

TEST(Tracks, PetrackMistakesGiveOneLineMessages) {
  const std::string text = petrack_text("# id frame x/cm y/cm z/cm");
  ImportOptions no_fps;
  no_fps.format = TrackFormat::petrack;
  EXPECT_EQ(error_of(text, no_fps),
            "in.txt: PeTrack frame numbers carry no time base: pass the recording's frame rate "
            "with --fps (e.g. --fps 16)");
  ImportOptions negative_fps = no_fps;
  negative_fps.fps = -16;
  EXPECT_EQ(error_of(text, negative_fps), "--fps: expected a frame rate > 0 frames/s, got -16");
  ImportOptions metres;
  metres.fps = 16;
  metres.units = LengthUnit::m;
  EXPECT_EQ(error_of(text, metres),
            "in.txt:3: header: declares positions in cm but --units m was given (drop --units "
            "or correct it)");
  // No unit in the header and none given: metres, and the cm walking speed is reported.
  ImportOptions unitless;
  unitless.fps = 16;
  unitless.format = TrackFormat::petrack;
  EXPECT_EQ(error_of(petrack_text("# id frame x y z"), unitless),
            "in.txt: x,y: median walking speed 130.0 m/s over 86 steps is above 5.0 m/s: "
            "positions in cm read as metres? pass --units cm (or pixels without --homography, "
            "or a wrong --fps)");
  EXPECT_EQ(error_of("# id frame x y z\n1 0 1 2\n1 1 1 2 3 4 5 6 7 8 9 10 11\n", unitless),
            "in.txt:3: expected 4 to 12 columns (id frame x y [z ...], PeTrack), got 13 columns");
}

TEST(Tracks, UnitsScaleEveryTextFormat) {
  // The same walk (1.25 m/s along x, 0.4 s steps) written in m, cm and mm.
  for (const auto& [unit, per_metre] :
       {std::pair{LengthUnit::m, 1.0}, {LengthUnit::cm, 100.0}, {LengthUnit::mm, 1000.0}}) {
    SCOPED_TRACE(std::string(length_unit_name(unit)));
    const double scale = per_metre;
    auto v = [scale](double metres) { return format_double(metres * scale); };
    const std::string eth =
        "0 1 " + v(1) + " 0 " + v(2) + " 0 0 0\n6 1 " + v(1.5) + " 0 " + v(2) + " 0 0 0\n";
    const std::string xy4 = "0 1 " + v(1) + " " + v(2) + "\n10 1 " + v(1.5) + " " + v(2) + "\n";
    const std::string csv =
        "time,id,x,y\n0,1," + v(1) + "," + v(2) + "\n0.4,1," + v(1.5) + "," + v(2) + "\n";
    const std::string petrack =
        "# id frame x y z\n1 0 " + v(1) + " " + v(2) + " 0\n1 10 " + v(1.5) + " " + v(2) + " 0\n";
    for (const auto& [format, text] : {std::pair{TrackFormat::eth, eth},
                                       {TrackFormat::xy4, xy4},
                                       {TrackFormat::csv, csv},
                                       {TrackFormat::petrack, petrack}}) {
      SCOPED_TRACE(std::string(track_format_name(format)));
      ImportOptions options;
      options.format = format;
      options.units = unit;
      if (format == TrackFormat::petrack) options.fps = 25;
      const TrackSet set = parse_tracks(text, "u.txt", options);
      ASSERT_EQ(set.point_count(), 2u);
      EXPECT_NEAR(set.tracks[0].points[0].x_m, 1.0, 1e-12);
      EXPECT_NEAR(set.tracks[0].points[1].x_m, 1.5, 1e-12);
      EXPECT_NEAR(set.tracks[0].points[1].y_m, 2.0, 1e-12);
      EXPECT_NEAR(set.times_s[1] - set.times_s[0], 0.4, 1e-12);
    }
  }
  EXPECT_THROW(parse_length_unit("inch"), InputError);
  EXPECT_EQ(parse_track_format("petrack"), TrackFormat::petrack);
}

TEST(Tracks, MedianSpeedAboveWalkingIsReportedWithTheLikelyUnit) {
  // 1.3 m/s written in cm, and in mm, at 0.4 s steps.
  const std::string cm = "0 1 0 0\n10 1 52 0\n20 1 104 0\n30 1 156 0\n";
  const std::string mm = "0 1 0 0\n10 1 520 0\n20 1 1040 0\n30 1 1560 0\n";
  EXPECT_EQ(error_of(cm),
            "in.txt: x,y: median walking speed 130.0 m/s over 3 steps is above 5.0 m/s: "
            "positions in cm read as metres? pass --units cm (or pixels without --homography, "
            "or a wrong --fps)");
  EXPECT_EQ(error_of(mm),
            "in.txt: x,y: median walking speed 1300.0 m/s over 3 steps is above 5.0 m/s: "
            "positions in mm read as m? pass --units mm (or pixels without --homography, or a "
            "wrong --fps)");
  ImportOptions in_cm;
  in_cm.units = LengthUnit::cm;
  EXPECT_EQ(error_of(mm, in_cm),
            "in.txt: x,y: median walking speed 13.0 m/s over 3 steps is above 5.0 m/s: "
            "positions in mm read as cm? pass --units mm (or pixels without --homography, or a "
            "wrong --fps)");
  EXPECT_NEAR(parse_tracks(cm, "in.txt", in_cm).tracks[0].points[3].x_m, 1.56, 1e-12);
}

// A camera looking down at an angle: world = H [a b 1]^T / W, with W varying over the image.
constexpr std::array<double, 9> kPerspectiveH{0.021, -0.004, -6.5,   0.001, 0.034,
                                              -3.2,  2e-4,   1.1e-3, 1.0};

TEST(Tracks, HomographyAppliesRowsToTheFilesXYColumnsInOrder) {
  Homography h;
  h.h = kPerspectiveH;
  // Independent closed form for one pixel: the file's x multiplies H's first column.
  const double a = 320, b = 100;
  const double w = 2e-4 * a + 1.1e-3 * b + 1.0;
  const auto world = h.apply(a, b);
  ASSERT_TRUE(world);
  EXPECT_NEAR((*world)[0], (0.021 * a - 0.004 * b - 6.5) / w, 1e-12);
  EXPECT_NEAR((*world)[1], (0.001 * a + 0.034 * b - 3.2) / w, 1e-12);
  const auto back = h.inverse().apply((*world)[0], (*world)[1]);
  ASSERT_TRUE(back);
  EXPECT_NEAR((*back)[0], a, 1e-9);
  EXPECT_NEAR((*back)[1], b, 1e-9);
}

TEST(Tracks, HomographyRoundTripImportsPixelTracksAsWorldMetres) {
  // The matrix as an H.txt would hold it: rows on lines, CRLF, a comment, scientific notation.
  std::string h_text = "# world = H * [u v 1]\r\n";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      h_text +=
          "  " + format_double(
                     kPerspectiveH[3 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)]);
    h_text += "\r\n";
  }
  const Homography h = parse_homography(h_text, "H.txt");
  EXPECT_EQ(h.h, kPerspectiveH);
  // Known world walks, projected to pixels with the inverse, written as xy4 and CSV.
  const Homography to_pixels = h.inverse();
  struct Truth {
    int frame, id;
    double x, y;
  };
  std::vector<Truth> truth;
  for (int k = 0; k < 8; ++k) {
    truth.push_back({10 * k, 1, -2.0 + 0.5 * k, 1.0 + 0.1 * k});
    truth.push_back({10 * k, 2, 4.0 - 0.45 * k, -1.5});
  }
  std::string xy4, csv = "frame,id,x,y\n";
  for (const Truth& t : truth) {
    const auto pixel = to_pixels.apply(t.x, t.y);
    ASSERT_TRUE(pixel);
    const std::string u = format_double((*pixel)[0]), v = format_double((*pixel)[1]);
    xy4 += std::to_string(t.frame) + " " + std::to_string(t.id) + " " + u + " " + v + "\n";
    csv += std::to_string(t.frame) + "," + std::to_string(t.id) + "," + u + "," + v + "\n";
  }
  for (const std::string& text : {xy4, csv}) {
    ImportOptions options;
    options.homography = h;
    const TrackSet set = parse_tracks(text, "pixels.txt", options);
    ASSERT_EQ(set.point_count(), truth.size());
    for (const Truth& t : truth) {
      const Track& track = set.tracks[static_cast<std::size_t>(t.id - 1)];
      const TrackPoint& p = track.points[static_cast<std::size_t>(t.frame / 10)];
      EXPECT_NEAR(p.x_m, t.x, 1e-9);
      EXPECT_NEAR(p.y_m, t.y, 1e-9);
    }
  }
  // The same pixels read without the homography walk at hundreds of "m/s": reported.
  EXPECT_NE(error_of(xy4).find("median walking speed"), std::string::npos) << error_of(xy4);
}

TEST(Tracks, BadHomographyFilesGiveOneLineMessages) {
  auto error = [](std::string_view text) {
    return error_of([&] { parse_homography(text, "H.txt"); });
  };
  const std::string expected = "expected a 3x3 homography: 3 lines of 3 numbers (rows of H)";
  EXPECT_EQ(error("1 0 0\n0 1 0\n"), "H.txt:2: " + expected + ", got 2 rows");
  EXPECT_EQ(error(""), "H.txt: " + expected + ", got 0 rows");
  EXPECT_EQ(error("1 0 0 0\n0 1 0\n0 0 1\n"), "H.txt:1: row 1: " + expected + ", got 4 numbers");
  EXPECT_EQ(error("1 0 0\n0 1 0\n0 0 1\n1 1 1\n"), "H.txt:4: " + expected + ", got a 4th row");
  EXPECT_EQ(error("1 0 0\n0 one 0\n0 0 1\n"),
            "H.txt:2: row 2: expected a finite number, got 'one'");
  EXPECT_EQ(error("1 0 0\n0 1 0\n0 0 inf\n"),
            "H.txt:3: row 3: expected a finite number, got 'inf'");
  EXPECT_EQ(error("1 2 3\n2 4 6\n0 0 1\n"),
            "H.txt: the homography is singular (determinant 0 up to rounding): it cannot map "
            "pixels to a ground plane");
  EXPECT_EQ(error("0 0 0\n0 0 0\n0 0 0\n"),
            "H.txt: the homography is singular (determinant 0 up to rounding): it cannot map "
            "pixels to a ground plane");
  EXPECT_EQ(parse_homography("1,0,0\n0,1,0\n0,0,2\n", "H.txt").h[8], 2.0);
  // A pixel on the line W = 0 (the horizon) has no ground position.
  ImportOptions options;
  options.homography = parse_homography("1 0 0\n0 1 0\n1 0 -100\n", "H.txt");
  EXPECT_EQ(error_of("0 1 100 5\n", options),
            "in.txt:1: x,y: pixel (100, 5) maps to infinity under the homography (third "
            "component 0; wrong matrix or a transposed one?)");
}

TrackSet hand_built() {
  TrackSet set;
  set.source = "hand-built";
  set.frames = {0, 1, 2};
  set.times_s = {0.0, 0.4, 0.8};
  set.nominal_dt_s = 0.4;
  set.tracks = {{3, {{0, 0.0, 0.0}, {1, 0.5, 0.0}, {2, 1.0, 0.0}}}, {7, {{1, 5.0, 5.0}}}};
  return set;
}

TEST(Tracks, ValidatorRejectsEachHostileHandBuiltTrackSet) {
  EXPECT_NO_THROW(validate_tracks(hand_built()));
  const std::vector<std::pair<std::function<void(TrackSet&)>, std::string>> cases = {
      {[](TrackSet& s) { s.times_s.pop_back(); },
       "hand-built: times_s: expected one time per frame (3 frames), got 2 times"},
      {[](TrackSet& s) { s.times_s[1] = NAN; },
       "hand-built: times_s[1]: expected a finite time, got nan"},
      {[](TrackSet& s) { s.times_s[2] = 0.4; },
       "hand-built: times_s[2]: expected times strictly increasing, got 0.4 after 0.4"},
      {[](TrackSet& s) { s.frames[2] = 1; },
       "hand-built: frames[2]: expected frame numbers strictly ascending, got 1 after 1"},
      {[](TrackSet& s) { s.nominal_dt_s = INFINITY; },
       "hand-built: nominal_dt_s: expected a finite step >= 0 s, got inf"},
      {[](TrackSet& s) { s.tracks[1].id = 3; },
       "hand-built: tracks[1]: expected unique ids, got id 3 twice (tracks[0] too)"},
      {[](TrackSet& s) { s.tracks[1].id = 1; },
       "hand-built: tracks[1]: expected tracks sorted by id, got id 1 after 3"},
      {[](TrackSet& s) { s.tracks[1].points.clear(); },
       "hand-built: tracks[1] (id 7): expected at least one point"},
      {[](TrackSet& s) { s.tracks[1].points[0].frame_index = 3; },
       "hand-built: tracks[1] (id 7).points[0].frame_index: expected an index below the 3 "
       "frames, got 3"},
      {[](TrackSet& s) { std::swap(s.tracks[0].points[0], s.tracks[0].points[1]); },
       "hand-built: tracks[0] (id 3).points[1].frame_index: expected points sorted by frame, "
       "one per frame, got 0 after 1"},
      {[](TrackSet& s) { s.tracks[0].points[1].frame_index = 0; },
       "hand-built: tracks[0] (id 3).points[1].frame_index: expected points sorted by frame, "
       "one per frame, got 0 after 0"},
      {[](TrackSet& s) { s.tracks[0].points[2].y_m = -INFINITY; },
       "hand-built: tracks[0] (id 3).points[2]: expected a finite position, got (1, -inf)"},
      {[](TrackSet& s) { s.tracks[0].points[0].x_m = NAN; },
       "hand-built: tracks[0] (id 3).points[0]: expected a finite position, got (nan, 0)"},
  };
  for (const auto& [mutate, message] : cases) {
    TrackSet set = hand_built();
    mutate(set);
    EXPECT_EQ(error_of([&] { validate_tracks(set); }), message);
    // Functions that take a TrackSet check it instead of reading past the end.
    EXPECT_EQ(error_of([&] { subsample_tracks(set, 0.4); }), message);
  }
  TrackSet unnamed = hand_built();
  unnamed.source.clear();
  unnamed.tracks[1].points[0].frame_index = 99;
  EXPECT_EQ(error_of([&] { validate_tracks(unnamed); }),
            "TrackSet: tracks[1] (id 7).points[0].frame_index: expected an index below the 3 "
            "frames, got 99");
}

TEST(Tracks, IdentifyTracksRejectsAFrameIndexPastTheEnd) {
  TrackSet set = hand_built();
  set.tracks[1].points[0].frame_index = 1000;
  const regression::Model model = regression::load_model("paper");
  EXPECT_EQ(error_of([&] { identify_tracks(set, model, EstimatorSettings{}); }),
            "hand-built: tracks[1] (id 7).points[0].frame_index: expected an index below the 3 "
            "frames, got 1000");
}

TEST(Tracks, EveryParsedTrackSetPassesTheValidator) {
  ImportOptions petrack;
  petrack.fps = 16;
  EXPECT_NO_THROW(
      validate_tracks(parse_tracks(petrack_text("# id frame x/cm y/cm z/cm"), "p", petrack)));
  EXPECT_NO_THROW(validate_tracks(parse_tracks("20 1 2 0\n0 1 0 0\n10 1 1 0\n", "x", {})));
}

TEST(Tracks, SharedEthHomographyImportsItsPixelsBackToObsmat) {
  const auto shared = testing::shared_dir();
  ASSERT_TRUE(shared) << "needs ../shared/data/trajectories/eth/";
  const auto dir = *shared / "data/trajectories/eth";
  const Homography h = read_homography(dir / "H.txt");
  const TrackSet world = read_tracks(dir / "obsmat.txt", {});
  // The annotations were made in pixels: H^-1 gives whole pixels inside the 640 x 480 image.
  const Homography to_pixels = h.inverse();
  std::string pixels;
  for (const Track& track : world.tracks)
    for (const TrackPoint& p : track.points) {
      const auto px = to_pixels.apply(p.x_m, p.y_m);
      ASSERT_TRUE(px);
      for (double v : *px) {
        EXPECT_NEAR(v, std::round(v), 1e-4);
        EXPECT_GE(v, 0.0);
        EXPECT_LT(v, 640.0);
      }
      pixels += std::to_string(world.frames[p.frame_index]) + " " + std::to_string(track.id) + " " +
                format_fixed(std::round((*px)[0]), 0) + " " +
                format_fixed(std::round((*px)[1]), 0) + "\n";
    }
  // Those whole pixels, imported as frame-id-u-v text through H.txt, give obsmat's metres back:
  // rounding moved each pixel by < 1e-4 px, a few micrometres on the ground.
  ImportOptions options;
  options.format = TrackFormat::xy4;
  options.fps = 15;
  options.homography = h;
  const TrackSet imported = parse_tracks(pixels, "pixels.txt", options);
  ASSERT_EQ(imported.point_count(), world.point_count());
  ASSERT_EQ(imported.times_s, world.times_s);
  double worst = 0;
  for (std::size_t t = 0; t < world.tracks.size(); ++t)
    for (std::size_t k = 0; k < world.tracks[t].points.size(); ++k) {
      const TrackPoint& a = world.tracks[t].points[k];
      const TrackPoint& b = imported.tracks[t].points[k];
      worst = std::max(worst, std::hypot(a.x_m - b.x_m, a.y_m - b.y_m));
    }
  EXPECT_LT(worst, 1e-3);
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
