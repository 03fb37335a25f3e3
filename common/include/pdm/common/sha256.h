#pragma once
#include <filesystem>
#include <string>
#include <string_view>

namespace pdm {

/// Lower-case hex SHA-256 of a byte string.
std::string sha256_hex(std::string_view bytes);
/// Lower-case hex SHA-256 of a file's contents (streamed); throws InputError if unreadable.
std::string sha256_file(const std::filesystem::path& path);

}  // namespace pdm
