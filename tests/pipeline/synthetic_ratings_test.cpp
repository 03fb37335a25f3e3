#include "pdm/pipeline/synthetic_ratings.h"

#include <gtest/gtest.h>

#include "pdm/study/design.h"
#include "pdm/study/mturk.h"

namespace pdm::pipeline {
namespace {

struct Study {
  study::Manifest manifest;
  study::Plan plan;
};

Study small_study() {
  study::DesignOptions d;
  d.per_scenario = 12;
  d.scenarios = {{"pass_through", "0", 1}, {"corridor", "0", 2}};
  Study s;
  s.manifest = study::design_stimuli(d);
  study::PlanOptions p;
  p.participants = 20;
  p.improve_iterations = 1000;
  s.plan = study::make_plan(s.manifest, p);
  return s;
}

TEST(SyntheticRatings, SameSeedSameBytesOtherSeedOtherBytes) {
  const Study s = small_study();
  const auto truth = regression::load_model("paper");
  const auto a = synthetic_mturk_batch(s.manifest, s.plan, truth, {}, 5);
  const auto b = synthetic_mturk_batch(s.manifest, s.plan, truth, {}, 5);
  const auto c = synthetic_mturk_batch(s.manifest, s.plan, truth, {}, 6);
  EXPECT_EQ(a.csv, b.csv);
  EXPECT_NE(a.csv, c.csv);
}

// The file is study's MTurk format: it parses back to one assignment per plan slot, carrying
// the panel's workers and answers and the slot's videos.
TEST(SyntheticRatings, ParsesBackToThePanelsAnswers) {
  const Study s = small_study();
  const auto batch =
      synthetic_mturk_batch(s.manifest, s.plan, regression::load_model("paper"), {}, 3);
  const study::MturkBatch back = study::parse_mturk_batch_results(batch.csv, "batch.csv");
  ASSERT_EQ(back.rows.size(), s.plan.slots.size());
  ASSERT_EQ(batch.panel.participants.size(), s.plan.slots.size());
  int careless = 0;
  for (std::size_t i = 0; i < back.rows.size(); ++i) {
    const study::SlotResponse& r = back.rows[i].response;
    const auto& p = batch.panel.participants[i];
    careless += p.careless ? 1 : 0;
    EXPECT_EQ(r.participant, p.worker_id);
    EXPECT_EQ(r.slot, s.plan.slots[i].slot);
    EXPECT_EQ(r.input_videos, s.plan.slots[i].videos);
    ASSERT_EQ(r.ratings.size(), p.answers.size());
    for (std::size_t k = 0; k < r.ratings.size(); ++k) {
      EXPECT_EQ(r.ratings[k].video, p.answers[k].video);
      for (std::size_t j = 0; j < 4; ++j)
        EXPECT_EQ(r.ratings[k].values[j], p.answers[k].items[j]) << "slot " << i << " item " << j;
    }
    EXPECT_EQ(r.attention_passed, p.attention_passed);
    EXPECT_EQ(r.work_time_s, p.work_time_s);
    ASSERT_TRUE(r.accept_time_utc_s && r.submit_time_utc_s);
    EXPECT_EQ(*r.submit_time_utc_s - *r.accept_time_utc_s, p.work_time_s);
  }
  EXPECT_EQ(batch.careless, careless);
}

}  // namespace
}  // namespace pdm::pipeline
