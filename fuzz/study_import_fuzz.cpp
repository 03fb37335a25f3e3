// libFuzzer target for the study importers (MTurk batch results CSV, site export JSON): any
// bytes must either parse or throw pdm::InputError (never crash, hang or throw anything else).
// A parsed batch must hold only ratings 1..5, and writing it back with
// format_mturk_batch_results must re-read to the same answers (a refused re-parse aborts).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string_view>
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

/// Writing a parsed batch back must re-read to the same answers; a refused re-parse is a bug in
/// the writer or the reader, so it aborts like any other broken invariant.
void check_round_trip(const std::vector<pdm::study::SlotResponse>& responses) {
  // A batch without assignments is left out: the writer then emits no Answer.r<k>_* columns
  // (it derives them from the rows) and the reader requires Answer.r1_video.
  if (responses.empty()) return;
  const auto text = pdm::study::format_mturk_batch_results(responses);
  std::optional<pdm::study::MturkBatch> again;
  try {
    again = pdm::study::parse_mturk_batch_results(text, "fuzz-rewritten.csv");
  } catch (const pdm::InputError& e) {
    std::fprintf(stderr, "re-parse of the written batch refused: %s\n", e.what());
    __builtin_trap();
  }
  if (again->rows.size() != responses.size()) __builtin_trap();
  for (std::size_t i = 0; i < responses.size(); ++i) {
    const auto& a = responses[i].ratings;
    const auto& b = again->rows[i].response.ratings;
    if (a.size() != b.size()) __builtin_trap();
    for (std::size_t k = 0; k < a.size(); ++k)
      if (a[k].values != b[k].values || a[k].video != b[k].video) __builtin_trap();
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
