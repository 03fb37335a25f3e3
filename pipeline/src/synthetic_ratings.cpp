#include "pdm/pipeline/synthetic_ratings.h"

#include <span>
#include <vector>

#include "pdm/study/mturk.h"

namespace pdm::pipeline {
namespace {

static_assert(regression::kItemKeys == study::kRatingItems, "the same four items, same order");

// The panel's answers as the study's MTurk writer takes them.
std::vector<study::SlotResponse> panel_responses(const regression::Panel& panel,
                                                 std::span<const regression::PlanSlot> plan) {
  std::vector<study::SlotResponse> out;
  for (size_t s = 0; s < plan.size() && s < panel.participants.size(); ++s) {
    const auto& p = panel.participants[s];
    study::SlotResponse r;
    r.participant = p.worker_id;
    r.slot = plan[s].slot;
    r.scenario = plan[s].scenario;
    r.input_videos = plan[s].videos;
    for (size_t k = 0; k < p.answers.size(); ++k) {
      study::RatingAnswer a;
      a.position = static_cast<int>(k) + 1;
      a.video = p.answers[k].video;
      for (size_t j = 0; j < a.values.size(); ++j)
        a.values[j] = p.answers[k].items[j];
      a.plays = p.answers[k].plays;
      r.ratings.push_back(std::move(a));
    }
    r.attention_passed = p.attention_passed;
    r.attention_response = std::to_string(p.attention_response);
    r.age = std::to_string(p.age);
    r.gender = p.gender;
    r.work_time_s = p.work_time_s;
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

SyntheticBatch synthetic_mturk_batch(const study::Manifest& manifest, const study::Plan& plan,
                                     const regression::Model& truth,
                                     const regression::RaterModel& raters, std::uint64_t seed) {
  std::vector<regression::PanelVideo> videos;
  for (const auto& e : manifest.entries)
    if (e.role == study::VideoRole::question) videos.push_back({e.id, e.scenario, e.parameters});
  std::vector<regression::PlanSlot> slots;
  for (const auto& s : plan.slots)
    slots.push_back({s.slot, s.scenario, s.videos});
  SyntheticBatch out;
  out.panel = regression::simulate_panel(videos, slots, truth, raters, seed);
  auto responses = panel_responses(out.panel, slots);
  study::MturkBatchOptions batch;
  batch.title = "Watch short crowd videos and rate one pedestrian";
  batch.reward = "$1.50";
  batch.creation_time_utc_s = 1583215200;  // Mon Mar 02 22:00:00 PST 2020
  study::make_synthetic_batch(responses, batch, seed);
  out.csv = study::format_mturk_batch_results(responses, batch);
  for (const auto& p : out.panel.participants)
    out.careless += p.careless ? 1 : 0;
  return out;
}

}  // namespace pdm::pipeline
