#include "pdm/pipeline/stimulus_design.h"

#include <gtest/gtest.h>

#include "pdm/common/error.h"
#include "pdm/common/sha256.h"
#include "testing.h"

namespace pdm::pipeline {
namespace {

namespace fs = std::filesystem;

// A study scenario's name means the copy embedded in pdm: the same bytes as the checkout's
// scenarios/<name>.toml, so the recorded SHA-256 is that file's.
TEST(StimulusDesign, EmbeddedNameRecordsTheCheckoutFilesHash) {
  const StimulusDesignJob job;
  const auto source = resolve_scenario(job, "corridor");
  EXPECT_EQ(source.id, "corridor");
  EXPECT_EQ(source.sha256, sha256_file(testing::source_dir() / "scenarios" / "corridor.toml"));
}

// With --scenario-dir a name resolves to <dir>/<name>.toml; a missing file is refused with the
// option named.
TEST(StimulusDesign, ScenarioDirNamesFilesAndRefusesMissingOnes) {
  const fs::path dir = testing::temp_dir();
  fs::copy_file(testing::source_dir() / "scenarios" / "narrow_exit.toml", dir / "exit.toml");
  StimulusDesignJob job;
  job.scenario_dir = dir;
  const auto source = resolve_scenario(job, "exit");
  EXPECT_EQ(source.id, "exit");
  EXPECT_EQ(source.sha256, sha256_file(dir / "exit.toml"));
  try {
    resolve_scenario(job, "pass_through");
    FAIL() << "a name without a file in --scenario-dir was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--scenarios"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("pass_through.toml"), std::string::npos) << e.what();
  }
}

// The default job designs the paper's set: 4 scenarios x (12 questions + 1 reference), written
// as manifest.json and manifest.csv.
TEST(StimulusDesign, DefaultJobWritesThePapersSet) {
  StimulusDesignJob job;
  job.out = testing::temp_dir() / "set";
  const study::Manifest m = design_stimulus_set(job);
  EXPECT_EQ(m.entries.size(), 4u * 13u);
  EXPECT_TRUE(fs::is_regular_file(job.out / "manifest.json"));
  EXPECT_TRUE(fs::is_regular_file(job.out / "manifest.csv"));
}

}  // namespace
}  // namespace pdm::pipeline
