#pragma once
// Number formatting and strict parsing. Floats are written in shortest round-trip form
// (std::to_chars), so text outputs are byte-stable and re-read to the same bits.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdm {

std::string format_float(float value);    ///< shortest text that reads back to the same float
std::string format_double(double value);  ///< shortest text that reads back to the same double
/// Fixed notation with `decimals` digits after the point (for tables meant for people).
std::string format_fixed(double value, int decimals);

/// Whole-string parses; nullopt when the text is not exactly one number (leading/trailing
/// spaces are allowed, anything else is not). Accepts scientific notation.
std::optional<double> parse_double(std::string_view text);
std::optional<long long> parse_int(std::string_view text);

/// Escapes & < > " and ' for HTML text and attribute values (also valid XML).
std::string escape_html(std::string_view text);
/// Escapes & < > and " (not '): for HTML element text, where an apostrophe needs no escape.
std::string escape_html_text(std::string_view text);

std::string_view trim(std::string_view text);
std::vector<std::string_view> split(std::string_view text, char delimiter);
/// Splits on runs of spaces/tabs (whitespace-separated text formats).
std::vector<std::string_view> split_whitespace(std::string_view text);

}  // namespace pdm
