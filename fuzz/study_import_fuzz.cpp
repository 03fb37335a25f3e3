// libFuzzer target for the study importers (MTurk batch results CSV, site export JSON): any
// bytes must either parse or throw pdm::InputError (never crash, hang or throw anything else).
// A parsed batch must hold only ratings 1..5, and writing it back with
// format_mturk_batch_results must re-read to the same answers.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pdm/common/error.h"
#include "pdm/study/import.h"
#include "pdm/study/mturk.h"

namespace {

void check_ratings(const pdm::study::SlotResponse& r) {
  for (const auto& a : r.ratings)
    for (const auto& v : a.values)
      if (v && (*v < 1 || *v > 5)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const auto batch = pdm::study::parse_mturk_batch_results(bytes, "fuzz.csv");
    std::vector<pdm::study::SlotResponse> responses;
    for (const auto& row : batch.rows) {
      check_ratings(row.response);
      if (row.response.assignment_id.empty()) __builtin_trap();
      responses.push_back(row.response);
    }
    const auto text = pdm::study::format_mturk_batch_results(responses);
    const auto again = pdm::study::parse_mturk_batch_results(text, "fuzz-rewritten.csv");
    if (again.rows.size() != responses.size()) __builtin_trap();
    for (std::size_t i = 0; i < responses.size(); ++i) {
      const auto& a = responses[i].ratings;
      const auto& b = again.rows[i].response.ratings;
      if (a.size() != b.size()) __builtin_trap();
      for (std::size_t k = 0; k < a.size(); ++k)
        if (a[k].values != b[k].values || a[k].video != b[k].video) __builtin_trap();
    }
  } catch (const pdm::InputError&) {
  }
  try {
    for (const auto& r : pdm::study::parse_site_export(bytes, "fuzz.json"))
      check_ratings(r);
  } catch (const pdm::InputError&) {
  }
  return 0;
}
