#pragma once
// One table of (value, name) pairs per enum, read both ways, so that an enum's names and its
// parser cannot disagree.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "pdm/common/error.h"

namespace pdm {

template <typename Enum, std::size_t N>
struct EnumNames {
  std::array<std::pair<Enum, std::string_view>, N> entries;

  /// The value's name; "?" for a value outside the table.
  constexpr std::string_view name(Enum value) const {
    for (const auto& [v, n] : entries)
      if (v == value) return n;
    return "?";
  }
  constexpr std::optional<Enum> parse(std::string_view text) const {
    for (const auto& [v, n] : entries)
      if (n == text) return v;
    return std::nullopt;
  }
  /// The names joined with '|' in table order ("a|b|c"), for error messages.
  std::string choices() const {
    std::string out;
    for (const auto& [v, n] : entries)
      out.append(out.empty() ? "" : "|").append(n);
    return out;
  }
  /// The value named `text`; InputError "<field>: expected a|b|c, got '<text>'" otherwise.
  Enum parse_or_throw(std::string_view text, std::string_view field) const {
    if (const auto value = parse(text)) return *value;
    throw InputError(std::string(field) + ": expected " + choices() + ", got '" +
                     std::string(text) + "'");
  }
};

}  // namespace pdm
