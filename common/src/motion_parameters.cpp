#include "pdm/common/motion_parameters.h"

#include <string>

#include "pdm/common/error.h"

namespace pdm {

std::size_t require_motion_parameter_index(std::string_view name) {
  if (const auto k = motion_parameter_index(name)) return *k;
  std::string keys;
  for (const auto& info : kMotionParameters) {
    if (!keys.empty()) keys += ", ";
    keys += info.key;
  }
  throw InputError("unknown motion parameter '" + std::string(name) + "' (expected one of " + keys +
                   ")");
}

}  // namespace pdm
