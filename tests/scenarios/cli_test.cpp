// End-to-end: the built `pdm` binary simulates a scenario, writes trajectories, and reports a
// bad scenario file as one "pdm: error:" line with exit status 1.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "pdm/common/files.h"
#include "testing.h"

namespace {

struct Outcome {
  int status = -1;
  std::string output;  // stdout and stderr
};

Outcome run(const std::string& arguments) {
  const std::string command =
      (pdm::testing::binary_dir() / "bin" / "pdm").string() + " " + arguments + " 2>&1";
  Outcome out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr)
    out.output += buffer.data();
  const int raw = pclose(pipe);
  out.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return out;
}

TEST(PdmSimulate, PrintsSummaryAndWritesTrajectories) {
  const auto dir = pdm::testing::temp_dir();
  const auto scenario = pdm::testing::source_dir() / "scenarios" / "standing_group.toml";
  const Outcome o =
      run("simulate " + scenario.string() + " --set highlighted.pref_speed=2.0 --threads 2 -o " +
          (dir / "traj.csv").string());
  ASSERT_EQ(o.status, 0) << o.output;
  EXPECT_NE(o.output.find("scenario:"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("standing_group (6 agents, physics none, seed 31)"), std::string::npos);
  EXPECT_NE(o.output.find("highlighted arrival:"), std::string::npos);
  EXPECT_NE(o.output.find("not arrived:"), std::string::npos);
  const std::string csv = pdm::read_file(dir / "traj.csv");
  EXPECT_TRUE(csv.starts_with("# pdmkit trajectories format_version=1"));
  EXPECT_NE(csv.find("pref_speed_mps=2 "), std::string::npos);
}

TEST(PdmSimulate, BadFileGivesOneErrorLineAndStatus1) {
  const auto dir = pdm::testing::temp_dir();
  const auto bad = dir / "bad.toml";
  pdm::write_file_atomic(bad, "format = \"pdmkit-scenario\"\nformat_version = 1\nname = 7\n");
  const Outcome o = run("simulate " + bad.string());
  EXPECT_EQ(o.status, 1);
  EXPECT_EQ(o.output, "pdm: error: " + bad.string() + ":3: name: expected a string, got 7\n");
}

TEST(PdmSimulate, BadOverrideAndUsageErrors) {
  const auto scenario = pdm::testing::source_dir() / "scenarios" / "corridor.toml";
  const Outcome o = run("simulate " + scenario.string() + " --set highlighted.speed=3");
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.output.find("pdm: error: override \"highlighted.speed=3\": unknown key"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(run("simulate").status, 2);  // missing the required scenario: usage error
}

}  // namespace
