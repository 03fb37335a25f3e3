// The example programs run on a small synthetic crowd: their tables must say what the library
// calls they wrap compute, and bad input must give a one-line error and exit status 1.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pdm/common/text.h"
#include "pdm/identify/estimator.h"
#include "pdm/identify/synthetic.h"
#include "pdm/identify/tracks.h"
#include "pdm/navigation/complementary.h"
#include "pdm/navigation/crowd.h"
#include "pdm/regression/model.h"
#include "testing.h"

namespace {

using Outcome = pdm::testing::ShellResult;

Outcome run(const std::string& program, const std::string& arguments) {
  return pdm::testing::run_shell(program + " " + arguments);
}

std::vector<std::vector<std::string>> table_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::vector<std::string> row;
    for (std::string w; words >> w;)
      row.push_back(w);
    rows.push_back(row);
  }
  return rows;
}

// A 12-pedestrian synthetic crowd written as CSV (frame,time,agent,x,y).
std::string write_crowd(const std::filesystem::path& dir) {
  pdm::identify::SyntheticCrowdSettings s;
  s.agents = 12;
  s.duration_s = 16.0;
  s.seed = 3;
  const auto crowd = pdm::identify::simulate_synthetic_crowd(s);
  std::ostringstream csv;
  csv << "frame,time,agent,x,y\n";
  for (std::size_t f = 0; f < crowd.tracks.frames.size(); ++f)
    for (const auto& t : crowd.tracks.tracks)
      for (const auto& p : t.points)
        if (p.frame_index == f)
          csv << crowd.tracks.frames[f] << ',' << pdm::format_double(crowd.tracks.times_s[f]) << ','
              << t.id << ',' << pdm::format_double(p.x_m) << ',' << pdm::format_double(p.y_m)
              << '\n';
  const auto path = dir / "crowd.csv";
  std::ofstream(path) << csv.str();
  return path.string();
}

}  // namespace

TEST(IdentifyDominanceExample, PrintsOneRowPerPedestrianMatchingTheLibrary) {
  const auto dir = pdm::testing::temp_dir();
  const std::string file = write_crowd(dir);
  const Outcome o = run(PDM_EXAMPLE_IDENTIFY, file + " --seed 5 --threads 2");
  ASSERT_EQ(o.rc, 0) << o.out;

  const auto tracks = pdm::identify::read_tracks(file, {});
  pdm::identify::EstimatorSettings settings;
  settings.seed = 5;
  const auto expected =
      pdm::identify::identify_tracks(tracks, pdm::regression::paper_model(), settings);
  const auto rows = table_rows(o.out);
  ASSERT_EQ(rows.size(), expected.pedestrians.size() + 1) << o.out;  // header + one per id
  EXPECT_EQ(rows[0][0], "id");
  EXPECT_EQ(rows[0][8], "dominance");
  for (std::size_t i = 0; i < expected.pedestrians.size(); ++i) {
    const auto& e = expected.pedestrians[i];
    const auto& row = rows[i + 1];
    ASSERT_EQ(row.size(), 12u) << o.out;
    EXPECT_EQ(row[0], std::to_string(e.id));
    EXPECT_EQ(row[1], std::to_string(e.frames_seen));
    for (std::size_t k = 0; k < 5; ++k)
      EXPECT_EQ(row[3 + k], pdm::format_fixed(e.parameters[k].mean, 3)) << "id " << e.id;
    EXPECT_EQ(row[8], pdm::format_fixed(e.dominance, 3)) << "id " << e.id;
    const double d = std::stod(row[8]), lo = std::stod(row[9]), hi = std::stod(row[10]);
    EXPECT_GE(d, 0.0);
    EXPECT_LE(d, 1.0);
    EXPECT_LE(lo, d + 1e-3);
    EXPECT_GE(hi, d - 1e-3);
    EXPECT_EQ(row[11],
              std::string(pdm::identify::identifiability_name(e.parameters[2].identifiability)));
  }
}

TEST(IdentifyDominanceExample, BadInputIsOneLineAndExitStatusOne) {
  const auto dir = pdm::testing::temp_dir();
  const Outcome missing = run(PDM_EXAMPLE_IDENTIFY, (dir / "nope.csv").string());
  EXPECT_EQ(missing.rc, 1);
  EXPECT_NE(missing.out.find("identify_dominance: error: "), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("nope.csv"), std::string::npos) << missing.out;
  EXPECT_EQ(std::count(missing.out.begin(), missing.out.end(), '\n'), 1) << missing.out;
  const Outcome usage = run(PDM_EXAMPLE_IDENTIFY, "");
  EXPECT_EQ(usage.rc, 1);
  EXPECT_NE(usage.out.find("usage:"), std::string::npos) << usage.out;
}

TEST(ComplementaryRobotExample, TakesTheComplementOfTheMeanDominance) {
  // Pedestrians at 0.2 and 0.4: d_des = mean(1 - d) = 0.7.
  const Outcome o = run(PDM_EXAMPLE_COMPLEMENTARY, "0.2 0.4");
  ASSERT_EQ(o.rc, 0) << o.out;
  EXPECT_NE(o.out.find("d_des = 0.7000"), std::string::npos) << o.out;
  const auto solution = pdm::navigation::solve_complementary(
      pdm::regression::paper_model(), pdm::navigation::CrowdSettings::default_robot_profile(), 0.7);
  EXPECT_NE(o.out.find("achieved dominance " + pdm::format_fixed(solution.achieved_dominance, 4)),
            std::string::npos)
      << o.out;
  // The robot's parameters reproduce the achieved dominance under the paper's model.
  for (std::size_t k = 0; k < 5; ++k) {
    const std::string key(pdm::kMotionParameters[k].key);
    const auto at = o.out.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    std::istringstream line(o.out.substr(at, o.out.find('\n', at) - at));
    std::string name, nominal, robot;
    line >> name >> nominal >> robot;
    EXPECT_EQ(robot, pdm::format_fixed(solution.parameters[k], 3)) << key;
  }
  // Same numbers from standard input.
  const Outcome piped =
      run("printf '0.2\\n0.4\\n' | " + std::string(PDM_EXAMPLE_COMPLEMENTARY), "-");
  EXPECT_EQ(piped.out, o.out);
}

TEST(ComplementaryRobotExample, RefusesValuesOutsideTheUnitInterval) {
  const Outcome o = run(PDM_EXAMPLE_COMPLEMENTARY, "0.3 1.5");
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.out.find("dominance 2: expected a number in [0, 1], got \"1.5\""), std::string::npos)
      << o.out;
}
