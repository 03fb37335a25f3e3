#include "pdm/common/error.h"

#include <cstdio>
#include <exception>

namespace pdm {

namespace {
std::string join_location(const std::string& file, long line, const std::string& field,
                          const std::string& message) {
  std::string out;
  if (!file.empty()) out += file;
  if (line > 0) {
    // Two appends, not ":" + std::to_string(line): gcc 12 warns -Wrestrict on that (GCC bug
    // 105651).
    out += ':';
    out += std::to_string(line);
  }
  if (!out.empty()) out += ": ";
  if (!field.empty()) out += field + ": ";
  out += message;
  return out;
}
}  // namespace

InputError::InputError(const std::string& file, long line, const std::string& field,
                       const std::string& message)
    : std::runtime_error(join_location(file, line, field, message)) {}

int report_errors(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace pdm
