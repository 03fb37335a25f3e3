// The synthetic rater panel: unbiased labels across the whole scale, the configured noise,
// careless raters, balance of the helper plan, determinism, and the MTurk CSV's shape.
#include "pdm/regression/panel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"

namespace pdm::regression {
namespace {

/// A truth model whose prediction is a chosen constant: intercept form with D = 0.
Model constant_truth(double d) {
  Model m = paper_model();
  m.form = FitForm::intercept;
  m.coefficients.d = {};
  m.coefficients.intercept = d;
  return m;
}

/// One video watched by `raters` participants.
Panel one_video_panel(double d, int raters, const RaterModel& model, std::uint64_t seed) {
  const std::vector<PanelVideo> videos{{"PT-01", "pass_through", default_motion_parameters()}};
  std::vector<PlanSlot> plan;
  for (int s = 1; s <= raters; ++s)
    plan.push_back({s, "pass_through", {"PT-01"}});
  return simulate_panel(videos, plan, constant_truth(d), model, seed);
}

TEST(Panel, LabelFormulaRecoversTruthWithoutEndOfScaleBias) {
  RaterModel model;
  model.video_sd = 0;
  model.careless_share = 0;
  for (double d : {0.0, 0.03, 0.25, 0.5, 0.8, 0.97, 1.0}) {
    const auto panel = one_video_panel(d, 20000, model, 9);
    const auto means = item_means(panel_ratings(panel));
    const double label = means.at("PT-01").d();
    // 20000 raters: the label's sd is below 0.002, so 0.006 is a 3-sigma bound on any bias.
    EXPECT_NEAR(label, d, 0.006) << "truth " << d;
  }
}

TEST(Panel, LeniencySpreadsRatersButNotTheMean) {
  RaterModel lenient;
  lenient.video_sd = 0;
  lenient.careless_share = 0;
  lenient.leniency_sd = 0.2;
  const auto wide = item_means(panel_ratings(one_video_panel(0.3, 20000, lenient, 4)));
  EXPECT_NEAR(wide.at("PT-01").d(), 0.3, 0.006);
}

TEST(Panel, ItemsAreOnTheScaleAndReversedItemsGoTheOtherWay) {
  RaterModel model;
  model.careless_share = 0;
  model.video_sd = 0;
  const auto high = item_means(panel_ratings(one_video_panel(0.9, 2000, model, 2))).at("PT-01");
  const auto low = item_means(panel_ratings(one_video_panel(0.1, 2000, model, 2))).at("PT-01");
  EXPECT_GT(high.mean[static_cast<int>(Item::dominant)], 4.0);
  EXPECT_LT(high.mean[static_cast<int>(Item::submissive)], 2.0);
  EXPECT_LT(low.mean[static_cast<int>(Item::confident)], 2.0);
  EXPECT_GT(low.mean[static_cast<int>(Item::withdrawn)], 4.0);
  for (const auto& p : one_video_panel(0.5, 500, model, 3).participants)
    for (const auto& a : p.answers)
      for (int v : a.items) {
        EXPECT_GE(v, 1);
        EXPECT_LE(v, 5);
      }
}

TEST(Panel, CarelessRatersFailTheAttentionCheckAndAnswerAtRandom) {
  RaterModel model;
  model.careless_share = 0.3;
  const auto panel = one_video_panel(0.9, 4000, model, 5);
  int careless = 0;
  std::vector<Rating> random_answers;
  for (const auto& p : panel.participants) {
    EXPECT_EQ(p.careless, !p.attention_passed);
    EXPECT_EQ(p.attention_passed, p.attention_response == 5);
    if (!p.careless) continue;
    ++careless;
    for (size_t j = 0; j < 4; ++j)
      random_answers.push_back({p.worker_id, "PT-01", static_cast<Item>(j), p.answers[0].items[j]});
  }
  EXPECT_NEAR(careless / 4000.0, 0.3, 0.03);
  // Uniform answers average 3 on every item, so their label is 0.5 whatever the truth.
  EXPECT_NEAR(item_means(random_answers).at("PT-01").d(), 0.5, 0.02);
  EXPECT_LT(panel_ratings(panel, true).size(), panel_ratings(panel, false).size());
}

TEST(Panel, VideoEffectsHaveTheConfiguredSpread) {
  RaterModel model;
  model.video_sd = 0.1;
  std::vector<PanelVideo> videos;
  for (int i = 0; i < 4000; ++i) {
    std::string id = "V";  // not "V" + std::to_string(i): gcc 12 -Wrestrict (GCC bug 105651)
    id += std::to_string(i);
    videos.push_back({id, "pass_through", default_motion_parameters()});
  }
  const auto panel = simulate_panel(videos, {}, constant_truth(0.5), model, 1);
  double sum = 0, sq = 0;
  for (double u : panel.perceived_dominance) {
    sum += u - 0.5;
    sq += (u - 0.5) * (u - 0.5);
  }
  EXPECT_NEAR(sum / 4000, 0.0, 0.006);
  EXPECT_NEAR(std::sqrt(sq / 4000), 0.1, 0.005);
}

TEST(Panel, SameSeedSameAnswersOtherSeedOtherAnswers) {
  const auto videos = uniform_design(12, 1);
  const auto plan = balanced_plan(videos, 60, 6, 1);
  // Every answer of every participant, in plan order.
  auto answers = [&](std::uint64_t seed) {
    std::vector<int> out;
    for (const auto& p : simulate_panel(videos, plan, paper_model(), {}, seed).participants)
      for (const auto& a : p.answers)
        out.insert(out.end(), a.items.begin(), a.items.end());
    return out;
  };
  const auto a = answers(8), b = answers(8), c = answers(9);
  ASSERT_EQ(a.size(), 60u * 6u * 4u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Panel, BalancedPlanShowsEveryVideoEquallyOften) {
  const auto videos = uniform_design(12, 2);
  const auto plan = balanced_plan(videos, 390, 6, 2);
  ASSERT_EQ(plan.size(), 390u);
  std::map<std::string, int> shown;
  for (const auto& slot : plan) {
    std::set<std::string> distinct(slot.videos.begin(), slot.videos.end());
    EXPECT_EQ(distinct.size(), 6u);
    for (const auto& v : slot.videos) {
      ++shown[v];
      const auto& video = *std::find_if(videos.begin(), videos.end(),
                                        [&](const PanelVideo& pv) { return pv.id == v; });
      EXPECT_EQ(video.scenario, slot.scenario);
    }
  }
  ASSERT_EQ(shown.size(), 48u);
  int lo = 1000, hi = 0;
  for (const auto& [id, n] : shown)
    lo = std::min(lo, n), hi = std::max(hi, n);
  // 98 or 97 participants per scenario x 6 / 12 videos.
  EXPECT_GE(lo, 48);
  EXPECT_LE(hi, 49);
}

TEST(Panel, RefusesUnknownVideosAndBadSettings) {
  const auto videos = uniform_design(12, 2);
  std::vector<PlanSlot> plan{{7, "pass_through", {"PT-01", "PT-77"}}};
  try {
    (void)simulate_panel(videos, plan, paper_model(), {}, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "plan: slot 7: video 'PT-77' is not in the stimulus set");
  }
  RaterModel bad;
  bad.careless_share = 1.5;
  EXPECT_THROW((void)simulate_panel(videos, {}, paper_model(), bad, 1), InputError);
}

}  // namespace
}  // namespace pdm::regression
