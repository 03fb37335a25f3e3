#pragma once
// Synthetic rater panel (docs/model.md "Synthetic panel"): given the videos' motion parameters,
// a study plan and a truth model, draws every participant's answers. Pure: no files, seeded.
//
// Generative model, per video v, participant r, item j:
//   t_v  = clamp01(truth(P_v))                      true dominance
//   u_v  = clamp01(t_v + e_v),  e_v ~ N(0, video_sd) per-video effect (model error)
//   p_rv = u_v + l_r · 4 u_v (1 - u_v),  l_r ~ N(0, leniency_sd) clipped to ±0.25
//   q_rv ~ Beta(κ p_rv, κ (1 - p_rv))                this rater's impression of this video
//   k_rvj ~ Binomial(4, q_rv);  dominant/confident = 1 + k,  submissive/withdrawn = 5 - k
// so E[item] is exactly linear in u_v on the whole scale (no clipping at 1 and 5) and the
// paper's label formula has E[d_label] = u_v. Careless raters answer uniformly 1..5 and fail
// the attention check.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pdm/common/motion_parameters.h"
#include "pdm/regression/dataset.h"
#include "pdm/regression/model.h"

namespace pdm::regression {

struct RaterModel {
  double video_sd = 0.17;     ///< per-video effect sd (d units); 0 = raters are the only noise
  double leniency_sd = 0.08;  ///< per-rater leniency sd (d units, mid-scale)
  double concentration = 8;  ///< κ of the per-rater-per-video Beta impression (larger = less noise)
  double careless_share = 0.05;  ///< share of participants answering at random
};

struct PanelVideo {
  std::string id;
  std::string scenario;
  MotionParameters parameters;
};

struct PlanSlot {
  int slot = 0;
  std::string scenario;
  std::vector<std::string> videos;  ///< presentation order
};

struct VideoAnswer {
  std::string video;
  std::array<int, 4> items{};  ///< by Item: submissive, withdrawn, dominant, confident (1..5)
  int plays = 1;               ///< times the question video was started
};

struct Participant {
  int slot = 0;
  std::string worker_id;  ///< MTurk-like, e.g. "A1B2C3D4E5F6G7"
  bool careless = false;
  bool attention_passed = true;
  int attention_response = 5;  ///< the check asks for "Strongly agree" (5)
  int age = 35;
  std::string gender;  ///< "male" | "female" | "other"
  int work_time_s = 600;
  std::vector<VideoAnswer> answers;
};

struct Panel {
  std::uint64_t seed = 0;
  std::vector<Participant> participants;    ///< plan order
  std::vector<double> true_dominance;       ///< t_v per input video (input order)
  std::vector<double> perceived_dominance;  ///< u_v per input video (after the video effect)
};

/// Draws the panel. Throws InputError when a plan slot names an unknown video or an option is
/// out of range. Same inputs and seed => identical panel.
Panel simulate_panel(std::span<const PanelVideo> videos, std::span<const PlanSlot> plan,
                     const Model& truth, const RaterModel& raters, std::uint64_t seed);

/// The panel's answers in long form, leaving out participants who failed the attention check
/// when `attentive_only`.
std::vector<Rating> panel_ratings(const Panel& panel, bool attentive_only = true);

/// Labels (the paper's formula on item means) joined with the videos' parameters.
Dataset panel_dataset(std::span<const PanelVideo> videos, std::span<const Rating> ratings);

/// A plan for recovery studies and tests (study/'s make_plan makes the plans of real studies):
/// `participants` slots spread evenly over the scenarios, each seeing `per_participant` of its
/// scenario's videos so that every video is shown equally often (±1), order shuffled.
std::vector<PlanSlot> balanced_plan(std::span<const PanelVideo> videos, int participants,
                                    int per_participant, std::uint64_t seed);

/// `per_scenario` videos per scenario (PT, C, SG, NE) with parameters uniform in the paper's
/// ranges (Max Neighbors rounded), ids "<code>-<NN>".
std::vector<PanelVideo> uniform_design(int per_scenario, std::uint64_t seed);

}  // namespace pdm::regression
