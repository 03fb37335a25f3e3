// libFuzzer target: parse_scenario must never crash, hang or leak on any input; it may only
// return a scenario or throw pdm::InputError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pdm/common/error.h"
#include "pdm/scenarios/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)pdm::scenarios::parse_scenario(text, "fuzz.toml");
  } catch (const pdm::InputError&) {
    // Expected for bad input: one line naming where and what.
  }
  return 0;
}
