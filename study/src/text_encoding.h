#pragma once
// Byte-level text fixes for files that passed through spreadsheets.
#include <string>
#include <string_view>

namespace pdm::study::detail {

/// True when `bytes` is well-formed UTF-8 (no overlongs, no surrogates, <= U+10FFFF).
bool is_valid_utf8(std::string_view bytes);

/// Windows-1252 to UTF-8 (0x80-0x9F per the code page; its five unassigned bytes and all of
/// 0xA0-0xFF as Latin-1).
std::string windows1252_to_utf8(std::string_view bytes);

}  // namespace pdm::study::detail
