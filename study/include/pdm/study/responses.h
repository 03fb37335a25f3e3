#pragma once
// One participant slot's answers as the importers read them and the MTurk writer writes them:
// the same record whether it came from an MTurk batch results CSV or the study site's export.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdm::study {

/// The paper's four adjectives, in docs/formats.md order; values 1..5 (Strongly Disagree ..
/// Strongly Agree). Submissive and Withdrawn are the reversed items of the dominance scale.
inline constexpr std::array<std::string_view, 4> kRatingItems{"submissive", "withdrawn", "dominant",
                                                              "confident"};

/// How a video was watched (site pages and the server; absent for MTurk batch CSVs).
struct ViewingData {
  std::optional<std::int64_t> plays_ended;        ///< `ended` events of the question video
  std::optional<std::int64_t> time_on_screen_ms;  ///< trial start to submit
  std::optional<std::int64_t> response_time_ms;   ///< first rating click to submit
  std::optional<std::int64_t> seeks;              ///< `seeking` events
  std::optional<std::int64_t> duration_ms;        ///< the question video's length
};

/// The answers given for the video at one position of a slot.
struct RatingAnswer {
  int position = 0;                          ///< 1-based presentation position
  std::string video;                         ///< video id shown ("" when missing)
  std::array<std::optional<int>, 4> values;  ///< kRatingItems order; nullopt = not answered
  std::optional<int> plays;  ///< plays the participant started (site exports before viewing:
                             ///< every start, the autoplay included)
  ViewingData viewing{};
  bool complete() const {
    if (video.empty()) return false;
    for (const auto& v : values)
      if (!v) return false;
    return true;
  }
};

/// One assignment (MTurk) or one site session (lab / Prolific).
struct SlotResponse {
  std::string assignment_id;  ///< MTurk AssignmentId; site: "site:<session_id or participant:slot>"
  std::string participant;    ///< MTurk WorkerId, Prolific PID or lab participant id
  std::string hit_id;         ///< MTurk HITId (empty for site exports)
  std::string status = "Submitted";       ///< Submitted, Approved or Rejected
  std::string source = "mturk";           ///< mturk, lab, prolific, local
  int slot = 0;                           ///< plan slot (0 = unknown)
  std::string scenario;                   ///< Input.scenario / export scenario ("" when absent)
  std::vector<std::string> input_videos;  ///< Input.videos (the slot's plan as shown to MTurk)
  std::vector<RatingAnswer> ratings;      ///< by position
  std::optional<bool> attention_passed;
  std::string attention_response;
  std::string age;  ///< as entered (free text is kept; not validated here)
  std::string gender;
  std::optional<std::int64_t> accept_time_utc_s;  ///< Unix seconds
  std::optional<std::int64_t> submit_time_utc_s;
  std::optional<long> work_time_s;
  std::string requester_feedback;
  std::string study_id;    ///< Prolific STUDY_ID, MTurk HITId
  std::string session_id;  ///< Prolific SESSION_ID, MTurk AssignmentId
};

}  // namespace pdm::study
