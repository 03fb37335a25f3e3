// The CI smoke test of the main job: `pdm reproduce --quick` into a fresh folder gives a report
// byte-identical to the committed tests/reproduce/reference/, the MP4 hash lists included (timing.*
// excepted: wall-clock; see report_ignored_files()). When it
// fails after an intended change, regenerate with tools/update-reference.sh and review the diff.
#include <gtest/gtest.h>

#include "reproduce_support.h"
#include "testing.h"

namespace pdm {
namespace {

using namespace reproduce_test;

TEST(Reproduce, QuickRunMatchesTheCommittedReference) {
  PDM_REQUIRE_SHARED();
  const auto run = testing::temp_dir() / "run";
  const auto [rc, out] = run_reproduce_quick(run);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("report: "), std::string::npos) << out;
  EXPECT_EQ(compare_trees(testing::source_dir() / "tests" / "reproduce" / "reference",
                          run / "report", report_ignored_files()),
            "")
      << "the quick run's report differs from tests/reproduce/reference/ "
         "(tools/update-reference.sh "
         "regenerates it)";
}

}  // namespace
}  // namespace pdm
