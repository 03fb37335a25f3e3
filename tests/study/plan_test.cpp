#include "pdm/study/plan.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "study_fixtures.h"

namespace pdm::study {
namespace {

TEST(Plan, PaperSizeIsBalanced) {
  const Manifest m = test::fixture_manifest(1);
  PlanOptions o;  // 390 x 6
  const Plan plan = make_plan(m, o);
  ASSERT_EQ(plan.slots.size(), 390u);
  const PlanBalance b = plan_balance(plan, m);
  EXPECT_EQ(b.videos, 48);
  EXPECT_EQ(b.min_ratings, 48);
  EXPECT_EQ(b.max_ratings, 49);
  // 97 or 98 blocks of 6 over 12 videos give 22.0-22.3 pairs on average; a BIBD does not
  // exist at these sizes, so allow a spread of 2 around it.
  EXPECT_EQ(b.pairs, 4 * 66);
  EXPECT_GE(b.min_pair, 21);
  EXPECT_LE(b.max_pair, 24);
  EXPECT_LT(b.pair_sd, 0.8);
  std::map<std::string, int> per_scenario;
  for (const auto& s : plan.slots) {
    ++per_scenario[s.scenario];
    ASSERT_EQ(s.videos.size(), 6u);
    std::set<std::string> unique(s.videos.begin(), s.videos.end());
    EXPECT_EQ(unique.size(), 6u);
    for (const auto& v : s.videos)
      EXPECT_EQ(m.find(v)->scenario, s.scenario);
  }
  EXPECT_EQ(per_scenario["pass_through"], 98);
  EXPECT_EQ(per_scenario["narrow_exit"], 97);
}

TEST(Plan, PolishingLowersPairSpreadAgainstGreedyOnly) {
  const Manifest m = test::fixture_manifest(1);
  PlanOptions greedy;
  greedy.improve_iterations = 0;
  const PlanBalance g = plan_balance(make_plan(m, greedy), m);
  const PlanBalance p = plan_balance(make_plan(m, PlanOptions{}), m);
  EXPECT_LE(p.pair_sd, g.pair_sd);
  EXPECT_EQ(g.max_ratings - g.min_ratings, 1);
}

TEST(Plan, DeterministicAndOrderRandomised) {
  const Manifest m = test::fixture_manifest(1);
  PlanOptions o;
  o.seed = 4;
  EXPECT_EQ(plan_csv_text(make_plan(m, o)), plan_csv_text(make_plan(m, o)));
  PlanOptions o2 = o;
  o2.seed = 5;
  EXPECT_NE(plan_csv_text(make_plan(m, o)), plan_csv_text(make_plan(m, o2)));
  // Presentation order is shuffled: not every slot lists its videos in sorted order.
  int sorted = 0;
  const Plan plan = make_plan(m, o);
  for (const auto& s : plan.slots)
    sorted += std::is_sorted(s.videos.begin(), s.videos.end());
  EXPECT_LT(sorted, 40);
}

TEST(Plan, WritesAndReadsBackWithValidation) {
  const auto dir = pdm::testing::temp_dir();
  const Manifest m = test::fixture_manifest(1);
  PlanOptions o;
  o.participants = 20;
  const Plan plan = make_plan(m, o);
  write_plan(dir / "plan.csv", plan);
  const Plan back = read_plan(dir / "plan.csv", m);
  ASSERT_EQ(back.slots.size(), 20u);
  EXPECT_EQ(back.seed, 1u);
  for (size_t i = 0; i < plan.slots.size(); ++i)
    EXPECT_EQ(back.slots[i].videos, plan.slots[i].videos);

  write_file_atomic(dir / "bad.csv", "slot,scenario,videos\n1,corridor,C-01;PT-02\n");
  try {
    read_plan(dir / "bad.csv", m);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("PT-02 belongs to pass_through"), std::string::npos)
        << e.what();
  }
  write_file_atomic(dir / "bad2.csv", "slot,scenario,videos\n1,corridor,C-01\nx,corridor,C-02\n");
  try {
    read_plan(dir / "bad2.csv");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad2.csv:3: slot"), std::string::npos) << e.what();
  }
  write_file_atomic(dir / "bad3.csv", "slot,scenario\n1,corridor\n");
  EXPECT_THROW(read_plan(dir / "bad3.csv"), InputError);
}

}  // namespace
}  // namespace pdm::study
