// libFuzzer target for the study importers (MTurk batch results CSV, site export JSON): any
// bytes must either parse or throw pdm::InputError (never crash, hang or throw anything else).
// A parsed batch must hold only ratings 1..5, and writing it back with
// format_mturk_batch_results must re-read to the same responses (a refused re-parse or any
// difference aborts).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string_view>
#include <tuple>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/study/import.h"
#include "pdm/study/mturk.h"

namespace {

void check_ratings(const pdm::study::SlotResponse& r) {
  for (const auto& a : r.ratings)
    for (const auto& v : a.values)
      if (v && (*v < 1 || *v > 5)) __builtin_trap();
}

bool same_answer(const pdm::study::RatingAnswer& a, const pdm::study::RatingAnswer& b) {
  const auto viewing = [](const pdm::study::ViewingData& v) {
    return std::tie(v.plays_ended, v.time_on_screen_ms, v.response_time_ms, v.seeks, v.duration_ms);
  };
  return a.position == b.position && a.video == b.video && a.values == b.values &&
         a.plays == b.plays && viewing(a.viewing) == viewing(b.viewing);
}

// What the writer keeps: every answer and the assignment's own cells. The times and the HITId
// are compared when present (the writer fills in missing ones).
bool same_response(const pdm::study::SlotResponse& a, const pdm::study::SlotResponse& b) {
  if (std::tie(a.assignment_id, a.participant, a.status, a.slot, a.scenario, a.input_videos,
               a.attention_passed, a.attention_response, a.age, a.gender, a.requester_feedback) !=
      std::tie(b.assignment_id, b.participant, b.status, b.slot, b.scenario, b.input_videos,
               b.attention_passed, b.attention_response, b.age, b.gender, b.requester_feedback))
    return false;
  if (!a.hit_id.empty() && a.hit_id != b.hit_id) return false;
  if (a.accept_time_utc_s && a.accept_time_utc_s != b.accept_time_utc_s) return false;
  if (a.submit_time_utc_s && a.submit_time_utc_s != b.submit_time_utc_s) return false;
  if (a.ratings.size() != b.ratings.size()) return false;
  for (std::size_t k = 0; k < a.ratings.size(); ++k)
    if (!same_answer(a.ratings[k], b.ratings[k])) return false;
  return true;
}

/// Writing a parsed batch back (an empty one included) must re-read to the same responses; a
/// refused re-parse is a bug in the writer or the reader, so it aborts like any other broken
/// invariant.
void check_round_trip(const std::vector<pdm::study::SlotResponse>& responses) {
  const auto text = pdm::study::format_mturk_batch_results(responses);
  std::optional<pdm::study::MturkBatch> again;
  try {
    again = pdm::study::parse_mturk_batch_results(text, "fuzz-rewritten.csv");
  } catch (const pdm::InputError& e) {
    std::fprintf(stderr, "re-parse of the written batch refused: %s\n", e.what());
    __builtin_trap();
  }
  if (again->rows.size() != responses.size()) __builtin_trap();
  for (std::size_t i = 0; i < responses.size(); ++i)
    if (!same_response(responses[i], again->rows[i].response)) {
      std::fprintf(stderr, "row %zu differs after write-back\n", i + 1);
      __builtin_trap();
    }
}

void check_batch(std::string_view bytes) {
  std::vector<pdm::study::SlotResponse> responses;
  try {
    const auto batch = pdm::study::parse_mturk_batch_results(bytes, "fuzz.csv");
    for (const auto& row : batch.rows) {
      check_ratings(row.response);
      if (row.response.assignment_id.empty()) __builtin_trap();
      responses.push_back(row.response);
    }
  } catch (const pdm::InputError&) {
    return;
  }
  check_round_trip(responses);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  check_batch(bytes);
  try {
    for (const auto& r : pdm::study::parse_site_export(bytes, "fuzz.json"))
      check_ratings(r);
  } catch (const pdm::InputError&) {
  }
  return 0;
}
