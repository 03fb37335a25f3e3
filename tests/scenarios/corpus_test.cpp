// Regression run of the fuzz corpus (fuzz/corpus/scenario/) and the scenario files through
// parse_scenario in the normal build: each input parses or throws pdm::InputError, nothing else.
#include <gtest/gtest.h>

#include <filesystem>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/scenarios/scenario.h"
#include "testing.h"

namespace pdm::scenarios {
namespace {

TEST(FuzzCorpus, EveryInputParsesOrGivesOneLineError) {
  const auto root = pdm::testing::source_dir();
  int inputs = 0;
  for (const auto* folder : {"fuzz/corpus/scenario", "scenarios", "scenarios/examples"}) {
    for (const auto& entry : std::filesystem::directory_iterator(root / folder)) {
      if (!entry.is_regular_file()) continue;
      SCOPED_TRACE(entry.path().string());
      ++inputs;
      const std::string text = read_file(entry.path());
      try {
        (void)parse_scenario(text, entry.path().filename().string());
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not an InputError: " << e.what();
      }
    }
  }
  EXPECT_GE(inputs, 9);
}

}  // namespace
}  // namespace pdm::scenarios
