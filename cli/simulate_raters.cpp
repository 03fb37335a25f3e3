// `pdm study simulate-raters`: a synthetic MTurk batch for a stimulus set and plan, from a
// truth model and the rater model of docs/model.md.
#include <cstdio>
#include <span>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/regression/panel.h"
#include "pdm/study/manifest.h"
#include "pdm/study/mturk.h"
#include "pdm/study/plan.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

static_assert(regression::kItemKeys == study::kRatingItems, "the same four items, same order");

// The panel's answers as the study's MTurk writer takes them (study owns the batch format;
// regression may not use study, so the two meet here).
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

void register_simulate_raters(CLI::App& app) {
  auto& study = noun(app, "study", "perception study: plan, site, imports, labels");
  struct Options {
    std::string set, plan, truth = "paper", out;
    std::uint64_t seed = 1;
    regression::RaterModel raters;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = study.add_subcommand(
      "simulate-raters", "synthetic rater panel: an MTurk batch results CSV for a set and plan");
  cmd->add_option("set", o->set, "stimulus set folder (or its manifest.json)")->required();
  cmd->add_option("--plan", o->plan, "plan.csv (pdm study plan)")->required();
  cmd->add_option("--truth", o->truth, "truth model: paper or a model.json")->capture_default_str();
  cmd->add_option("--seed", o->seed, "panel seed")->capture_default_str();
  cmd->add_option("--careless", o->raters.careless_share,
                  "share of careless participants (random answers, fail the attention check)")
      ->capture_default_str();
  cmd->add_option("--video-sd", o->raters.video_sd,
                  "sd of the per-video effect in dominance units (0 = raters are the only noise)")
      ->capture_default_str();
  cmd->add_option("--leniency-sd", o->raters.leniency_sd,
                  "sd of per-rater leniency (dominance units)")
      ->capture_default_str();
  cmd->add_option("--concentration", o->raters.concentration,
                  "Beta concentration of a rater's impression of a video (larger = less noise)")
      ->capture_default_str();
  cmd->add_option("-o,--out", o->out, "batch results CSV to write")->required();
  cmd->callback([o] {
    const auto manifest = study::read_manifest(o->set);
    const auto plan = study::read_plan(o->plan, manifest);
    std::vector<regression::PanelVideo> videos;
    for (const auto& e : manifest.entries)
      if (e.role == study::VideoRole::question) videos.push_back({e.id, e.scenario, e.parameters});
    std::vector<regression::PlanSlot> slots;
    for (const auto& s : plan.slots)
      slots.push_back({s.slot, s.scenario, s.videos});
    const regression::Panel panel = regression::simulate_panel(
        videos, slots, regression::load_model(o->truth), o->raters, o->seed);
    auto responses = panel_responses(panel, slots);
    study::MturkBatchOptions batch;
    batch.title = "Watch short crowd videos and rate one pedestrian";
    batch.reward = "$1.50";
    batch.creation_time_utc_s = 1583215200;  // Mon Mar 02 22:00:00 PST 2020
    study::make_synthetic_batch(responses, batch, o->seed);
    study::write_mturk_batch_results(o->out, responses, batch);
    int careless = 0;
    for (const auto& p : panel.participants)
      careless += p.careless ? 1 : 0;
    std::printf("simulated %zu participants (%d careless) over %zu videos, seed %llu -> %s\n",
                panel.participants.size(), careless, videos.size(),
                static_cast<unsigned long long>(o->seed), o->out.c_str());
  });
}

}  // namespace pdm::cli
