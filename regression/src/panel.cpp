#include "pdm/regression/panel.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "pdm/common/error.h"
#include "pdm/common/random.h"
#include "pdm/common/text.h"

namespace pdm::regression {

namespace {

constexpr std::uint64_t kStreamVideo = 0x11, kStreamRater = 0x22, kStreamPlan = 0x33,
                        kStreamDesign = 0x44;

void validate(const RaterModel& m) {
  auto bad = [](const char* field, const std::string& what) {
    throw InputError(std::string("rater model: ") + field + ": " + what);
  };
  if (!(m.video_sd >= 0 && std::isfinite(m.video_sd))) bad("video_sd", "expected a finite sd >= 0");
  if (!(m.leniency_sd >= 0 && std::isfinite(m.leniency_sd)))
    bad("leniency_sd", "expected a finite sd >= 0");
  if (!(m.concentration > 0 && std::isfinite(m.concentration)))
    bad("concentration", "expected a finite number > 0");
  if (!(m.careless_share >= 0 && m.careless_share <= 1))
    bad("careless_share", "expected a share in [0, 1]");
}

int binomial4(Rng& rng, double q) {
  int k = 0;
  for (int i = 0; i < 4; ++i)
    k += rng.uniform01() < q ? 1 : 0;
  return k;
}

std::string random_id(Rng& rng, char first, int length) {
  static constexpr std::string_view kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::string id(1, first);
  while (static_cast<int>(id.size()) < length)
    id += kAlphabet[rng.below(kAlphabet.size())];
  return id;
}

/// One participant's draws; the rater's stream is keyed by plan position only.
Participant simulate_participant(const PlanSlot& slot, size_t position,
                                 const std::map<std::string, size_t>& index,
                                 const std::vector<double>& perceived, const RaterModel& model,
                                 std::uint64_t seed) {
  Rng rng(stream_seed(seed, kStreamRater, position));
  Participant p;
  p.slot = slot.slot;
  p.worker_id = random_id(rng, 'A', 14);
  p.careless = rng.uniform01() < model.careless_share;
  p.attention_passed = !p.careless;
  p.attention_response = p.careless ? 1 + static_cast<int>(rng.below(4)) : 5;
  // Demographics in the proportions the dissertation reports (217 m, 172 f, 1 other; 35.3 ± 11.1).
  const double g = rng.uniform01() * 390.0;
  p.gender = g < 217 ? "male" : (g < 389 ? "female" : "other");
  p.age = static_cast<int>(std::clamp(std::lround(35.29 + 11.13 * rng.normal()), 18L, 75L));
  const double leniency = std::clamp(model.leniency_sd * rng.normal(), -0.25, 0.25);
  for (const auto& id : slot.videos) {
    VideoAnswer a;
    a.video = id;
    a.plays = 1 + (rng.uniform01() < 0.3 ? 1 : 0) + (rng.uniform01() < 0.1 ? 1 : 0);
    if (p.careless) {
      for (auto& v : a.items)
        v = 1 + static_cast<int>(rng.below(5));
    } else {
      const double u = perceived[index.at(id)];
      const double mean = u + leniency * 4.0 * u * (1.0 - u);
      const double q = mean <= 0 ? 0.0
                       : mean >= 1
                           ? 1.0
                           : rng.beta(model.concentration * mean, model.concentration * (1 - mean));
      a.items[static_cast<size_t>(Item::submissive)] = 5 - binomial4(rng, q);
      a.items[static_cast<size_t>(Item::withdrawn)] = 5 - binomial4(rng, q);
      a.items[static_cast<size_t>(Item::dominant)] = 1 + binomial4(rng, q);
      a.items[static_cast<size_t>(Item::confident)] = 1 + binomial4(rng, q);
    }
    p.answers.push_back(a);
  }
  const double per_video_s = p.careless ? 12.0 : 45.0;
  p.work_time_s = static_cast<int>(std::lround(
      90.0 + per_video_s * static_cast<double>(slot.videos.size()) * (1.0 + 0.3 * rng.uniform01()) +
      60.0 * std::fabs(rng.normal())));
  return p;
}

}  // namespace

Panel simulate_panel(std::span<const PanelVideo> videos, std::span<const PlanSlot> plan,
                     const Model& truth, const RaterModel& raters, std::uint64_t seed) {
  validate(raters);
  std::map<std::string, size_t> index;
  for (size_t v = 0; v < videos.size(); ++v)
    if (!index.emplace(videos[v].id, v).second)
      throw InputError("videos: duplicate video id '" + videos[v].id + "'");
  for (const auto& slot : plan)
    for (const auto& id : slot.videos)
      if (!index.count(id))
        throw InputError("plan", 0, "slot " + std::to_string(slot.slot),
                         "video '" + id + "' is not in the stimulus set");
  Panel panel;
  panel.seed = seed;
  for (size_t v = 0; v < videos.size(); ++v) {
    Rng rng(stream_seed(seed, kStreamVideo, v));
    const double t = clamp_dominance(truth.predict(videos[v].parameters, videos[v].scenario));
    const double effect = raters.video_sd > 0 ? raters.video_sd * rng.normal() : 0.0;
    panel.true_dominance.push_back(t);
    panel.perceived_dominance.push_back(clamp_dominance(t + effect));
  }
  for (size_t s = 0; s < plan.size(); ++s)
    panel.participants.push_back(
        simulate_participant(plan[s], s, index, panel.perceived_dominance, raters, seed));
  return panel;
}

std::vector<Rating> panel_ratings(const Panel& panel, bool attentive_only) {
  std::vector<Rating> out;
  for (const auto& p : panel.participants) {
    if (attentive_only && !p.attention_passed) continue;
    for (const auto& a : p.answers)
      for (size_t j = 0; j < 4; ++j)
        out.push_back({p.worker_id, a.video, static_cast<Item>(j), a.items[j]});
  }
  return out;
}

Dataset panel_dataset(std::span<const PanelVideo> videos, std::span<const Rating> ratings) {
  const auto means = item_means(ratings);
  Dataset data;
  data.source = "synthetic panel";
  for (const auto& v : videos) {
    auto it = means.find(v.id);
    if (it == means.end()) continue;
    data.rows.push_back({v.id, v.scenario, v.parameters, it->second.d(), 0});
  }
  return data;
}

std::vector<PlanSlot> balanced_plan(std::span<const PanelVideo> videos, int participants,
                                    int per_participant, std::uint64_t seed) {
  std::vector<std::string> scenarios;
  std::map<std::string, std::vector<std::string>> by_scenario;
  for (const auto& v : videos) {
    if (!by_scenario.count(v.scenario)) scenarios.push_back(v.scenario);
    by_scenario[v.scenario].push_back(v.id);
  }
  for (const auto& [scenario, ids] : by_scenario)
    if (static_cast<int>(ids.size()) < per_participant)
      throw InputError("plan: scenario " + scenario + " has fewer than " +
                       std::to_string(per_participant) + " videos");
  std::map<std::string, int> shown;
  Rng rng(stream_seed(seed, kStreamPlan, 0));
  std::vector<PlanSlot> plan;
  for (int s = 0; s < participants; ++s) {
    const auto& scenario = scenarios[static_cast<size_t>(s) % scenarios.size()];
    // Least-shown videos first, random among ties: every video is shown equally often (±1).
    std::vector<std::pair<std::pair<int, std::uint64_t>, std::string>> keyed;
    for (const auto& id : by_scenario[scenario])
      keyed.push_back({{shown[id], rng.next()}, id});
    std::sort(keyed.begin(), keyed.end());
    PlanSlot slot{s + 1, scenario, {}};
    for (int k = 0; k < per_participant; ++k) {
      slot.videos.push_back(keyed[static_cast<size_t>(k)].second);
      ++shown[slot.videos.back()];
    }
    for (size_t i = slot.videos.size(); i > 1; --i)
      std::swap(slot.videos[i - 1], slot.videos[rng.below(i)]);
    plan.push_back(std::move(slot));
  }
  return plan;
}

std::vector<PanelVideo> uniform_design(int per_scenario, std::uint64_t seed) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 4> kScenarios{
      {{"pass_through", "PT"}, {"corridor", "C"}, {"standing_group", "SG"}, {"narrow_exit", "NE"}}};
  std::vector<PanelVideo> out;
  Rng rng(stream_seed(seed, kStreamDesign, 0));
  for (const auto& [scenario, code] : kScenarios)
    for (int i = 1; i <= per_scenario; ++i) {
      PanelVideo v;
      v.id = std::string(code) + "-" + (i < 10 ? "0" : "") + std::to_string(i);
      v.scenario = std::string(scenario);
      for (size_t k = 0; k < kMotionParameterCount; ++k) {
        const auto& info = kMotionParameters[k];
        double value = info.min + (info.max - info.min) * rng.uniform01();
        if (info.integer) value = std::round(value);
        v.parameters[k] = value;
      }
      out.push_back(std::move(v));
    }
  return out;
}

}  // namespace pdm::regression
