// libFuzzer target: model_from_json (every model.json form, including the mixed and ordinal
// members) must never crash, hang or leak on any input; it may only return a model or throw
// pdm::InputError. A returned model must predict a finite value or NaN, never trap.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pdm/common/error.h"
#include "pdm/regression/model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto model = pdm::regression::model_from_json(text, "fuzz.json");
    (void)model.predict(model.defaults);
  } catch (const pdm::InputError&) {
    // Expected for bad input: one line naming the file and the field.
  }
  return 0;
}
