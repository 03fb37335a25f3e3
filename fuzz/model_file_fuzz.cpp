// libFuzzer target for regression's model files (model_from_json) and the parameter lists the
// CLI reads beside them: any bytes must either parse or throw pdm::InputError (never crash, hang
// or throw anything else). A parsed model must write back (model_to_json) to text that re-reads
// to the same bytes, and predict a finite dominance at its own defaults.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "pdm/common/error.h"
#include "pdm/regression/model.h"

namespace {

std::optional<pdm::regression::Model> parse_model(std::string_view bytes) {
  try {
    return pdm::regression::model_from_json(bytes, "fuzz.json");
  } catch (const pdm::InputError&) {
    return std::nullopt;
  }
}

/// Written back and re-read, a model is a fixed point of model_to_json; a refused re-read is a
/// bug in the writer or the reader.
void check_round_trip(const pdm::regression::Model& model) {
  const std::string text = pdm::regression::model_to_json(model);
  const auto again = parse_model(text);
  if (!again) __builtin_trap();
  if (pdm::regression::model_to_json(*again) != text) __builtin_trap();
}

void check_parameter_lists(std::string_view bytes, const pdm::regression::Model& model) {
  try {
    (void)pdm::regression::parse_parameter_list(bytes);
  } catch (const pdm::InputError&) {
  }
  try {
    (void)pdm::regression::parse_parameter_assignments(bytes, model);
  } catch (const pdm::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (const auto model = parse_model(bytes)) {
    check_round_trip(*model);
    if (!std::isfinite(model->predict(model->defaults))) __builtin_trap();
    check_parameter_lists(bytes, *model);
  } else {
    check_parameter_lists(bytes, pdm::regression::paper_model());
  }
  return 0;
}
