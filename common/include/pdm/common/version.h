#pragma once
#include <string_view>

namespace pdm {
/// pdmkit's version, e.g. "0.1.0". Written into every output file's provenance.
std::string_view version();
/// Schema version of pdmkit's output files; bumped when a format changes incompatibly.
inline constexpr int kFormatVersion = 1;
}  // namespace pdm
