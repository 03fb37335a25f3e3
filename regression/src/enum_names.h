#pragma once
// One table of (value, name) pairs per enum, read both ways, so that an enum's names and its
// parser cannot disagree.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace pdm::regression::detail {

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
};

}  // namespace pdm::regression::detail
