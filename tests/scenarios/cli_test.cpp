// End-to-end: the built `pdm` binary simulates a scenario, writes trajectories, and reports a
// bad scenario file as one "pdm: error:" line with exit status 1.
#include <gtest/gtest.h>

#include <string>

#include "pdm/common/files.h"
#include "testing.h"

namespace {

using Outcome = pdm::testing::ShellResult;

Outcome run(const std::string& arguments) {
  return pdm::testing::run_shell((pdm::testing::binary_dir() / "bin" / "pdm").string() + " " +
                                 arguments);
}

TEST(PdmSimulate, PrintsSummaryAndWritesTrajectories) {
  const auto dir = pdm::testing::temp_dir();
  const auto scenario = pdm::testing::source_dir() / "scenarios" / "standing_group.toml";
  const Outcome o =
      run("simulate " + scenario.string() + " --set highlighted.pref_speed=2.0 --threads 2 -o " +
          (dir / "traj.csv").string());
  ASSERT_EQ(o.rc, 0) << o.out;
  EXPECT_NE(o.out.find("scenario:"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("standing_group (6 agents, physics none, seed 31)"), std::string::npos);
  EXPECT_NE(o.out.find("highlighted arrival:"), std::string::npos);
  EXPECT_NE(o.out.find("not arrived:"), std::string::npos);
  const std::string csv = pdm::read_file(dir / "traj.csv");
  EXPECT_TRUE(csv.starts_with("# pdmkit trajectories format_version=1"));
  EXPECT_NE(csv.find("pref_speed_mps=2 "), std::string::npos);
}

TEST(PdmSimulate, BadFileGivesOneErrorLineAndStatus1) {
  const auto dir = pdm::testing::temp_dir();
  const auto bad = dir / "bad.toml";
  pdm::write_file_atomic(bad, "format = \"pdmkit-scenario\"\nformat_version = 1\nname = 7\n");
  const Outcome o = run("simulate " + bad.string());
  EXPECT_EQ(o.rc, 1);
  EXPECT_EQ(o.out, "pdm: error: " + bad.string() + ":3:8: name: expected a string, got 7\n");
}

TEST(PdmSimulate, BadOverrideAndUsageErrors) {
  const auto scenario = pdm::testing::source_dir() / "scenarios" / "corridor.toml";
  const Outcome o = run("simulate " + scenario.string() + " --set highlighted.speed=3");
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.out.find("pdm: error: override \"highlighted.speed=3\": unknown key"),
            std::string::npos)
      << o.out;
  EXPECT_EQ(run("simulate").rc, 2);  // missing the required scenario: usage error
}

}  // namespace
