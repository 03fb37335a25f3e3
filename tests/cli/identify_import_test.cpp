// End-to-end: `pdm identify` imports a PeTrack file in cm at 16 fps (--format petrack --units cm
// --fps 16, and auto-detected from its header) into metres and frame times, and reports the
// usual import mistakes as one "pdm: error:" line with exit status 1.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pdm/common/csv.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "testing.h"

namespace {

using Outcome = pdm::testing::ShellResult;

Outcome run(const std::string& arguments) {
  return pdm::testing::run_shell((pdm::testing::binary_dir() / "bin" / "pdm").string() + " " +
                                 arguments);
}

// Three walkers recorded at 16 fps for 10 s, positions in cm (1.3, 1.2 and 1.0 m/s).
constexpr double kFps = 16;
double truth_x_m(long id, long frame) {
  const double t = static_cast<double>(frame) / kFps;
  return id == 1 ? -5.0 + 1.3 * t : id == 2 ? 5.0 - 1.2 * t : -4.0 + 1.0 * t;
}
double truth_y_m(long id) {
  return id == 1 ? 0.5 : id == 2 ? -0.6 : 2.0;
}

std::string petrack_cm(std::string_view column_header) {
  std::string text = "# PeTrack project: corridor.pet\r\n" + std::string(column_header) + "\r\n";
  for (long id = 1; id <= 3; ++id)
    for (long frame = 0; frame < 160; ++frame)
      text += std::to_string(id) + " " + std::to_string(frame) + " " +
              pdm::format_fixed(truth_x_m(id, frame) * 100, 4) + " " +
              pdm::format_fixed(truth_y_m(id) * 100, 4) + " 175.0\r\n";
  return text;
}

bool one_error_line(const Outcome& o) {
  return o.rc == 1 && o.out.starts_with("pdm: error: ") && o.out.find('\n') + 1 == o.out.size();
}

TEST(PdmIdentifyImport, PetrackInCmAt16FpsGivesMetresAndTimes) {
  const auto dir = pdm::testing::temp_dir();
  pdm::write_file_atomic(dir / "p.txt", petrack_cm("# id frame x/cm y/cm z/cm"));
  const std::string input = (dir / "p.txt").string() + " -q --threads 1 -o ";
  const Outcome o = run("identify " + input + (dir / "explicit").string() +
                        " --format petrack --units cm --fps 16");
  ASSERT_EQ(o.rc, 0) << o.out;
  EXPECT_NE(o.out.find("3 pedestrians"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("petrack input"), std::string::npos) << o.out;
  const std::string frames = pdm::read_file(dir / "explicit" / "frames.csv");
  const pdm::CsvTable table = pdm::parse_csv_table(frames, "frames.csv");
  ASSERT_GE(table.rows.size(), 3u * 20u);  // 10 s of three walkers, at least one row per 0.4 s
  for (const auto& row : table.rows) {
    const long frame = *pdm::parse_int(row.fields[0]);
    const long id = *pdm::parse_int(row.fields[2]);
    EXPECT_NEAR(*pdm::parse_double(row.fields[1]), static_cast<double>(frame) / kFps, 1e-9);
    EXPECT_NEAR(*pdm::parse_double(row.fields[3]), truth_x_m(id, frame), 1e-9);
    EXPECT_NEAR(*pdm::parse_double(row.fields[4]), truth_y_m(id), 1e-9);
  }
  // Detected from the header, the unit from its x/cm: the same tables.
  const Outcome detected = run("identify " + input + (dir / "detected").string() + " --fps 16");
  ASSERT_EQ(detected.rc, 0) << detected.out;
  EXPECT_EQ(pdm::read_file(dir / "detected" / "frames.csv"), frames);
  EXPECT_EQ(pdm::read_file(dir / "detected" / "pedestrians.csv"),
            pdm::read_file(dir / "explicit" / "pedestrians.csv"));
}

TEST(PdmIdentifyImport, UsualMistakesGiveOneErrorLine) {
  const auto dir = pdm::testing::temp_dir();
  const std::string headed = (dir / "headed.txt").string();
  const std::string bare = (dir / "bare.txt").string();
  pdm::write_file_atomic(headed, petrack_cm("# id frame x/cm y/cm z/cm"));
  pdm::write_file_atomic(bare, petrack_cm("# id frame x y z"));
  const std::string out = " -q -o " + (dir / "out").string();

  const Outcome no_fps = run("identify " + headed + out);
  EXPECT_TRUE(one_error_line(no_fps)) << no_fps.out;
  EXPECT_EQ(no_fps.out, "pdm: error: " + headed +
                            ": PeTrack frame numbers carry no time base: pass the recording's "
                            "frame rate with --fps (e.g. --fps 16)\n");

  const Outcome cm_as_m = run("identify " + bare + out + " --format petrack --fps 16");
  EXPECT_TRUE(one_error_line(cm_as_m)) << cm_as_m.out;
  EXPECT_NE(cm_as_m.out.find("median walking speed 120.0 m/s"), std::string::npos) << cm_as_m.out;
  EXPECT_NE(cm_as_m.out.find("pass --units cm"), std::string::npos) << cm_as_m.out;

  const std::string h = (dir / "H.txt").string();
  pdm::write_file_atomic(h, "1 0 0\n0 1 0\n");
  const Outcome short_h = run("identify " + bare + out + " --fps 16 --homography " + h);
  EXPECT_EQ(short_h.out, "pdm: error: " + h +
                             ":2: expected a 3x3 homography: 3 lines of 3 numbers (rows of H), "
                             "got 2 rows\n");
  pdm::write_file_atomic(h, "1 2 0\n2 4 0\n0 0 1\n");
  const Outcome singular = run("identify " + bare + out + " --fps 16 --homography " + h);
  EXPECT_TRUE(one_error_line(singular)) << singular.out;
  EXPECT_NE(singular.out.find("singular"), std::string::npos) << singular.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "frames.csv"));
}

}  // namespace
