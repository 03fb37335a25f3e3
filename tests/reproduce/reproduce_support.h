#pragma once
// Helpers of the reproduce tests: run `pdm reproduce --quick` as a child, compare folders.
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace pdm::reproduce_test {

std::filesystem::path pdm_binary();
/// The ETH file in ../shared (tests call PDM_REQUIRE_SHARED first).
std::filesystem::path eth_file();
/// Arguments of the default quick run into `run` (ETH from ../shared, quiet).
std::vector<std::string> quick_args(const std::filesystem::path& run);
/// Runs pdm with quick_args(run); returns the exit code and stdout+stderr.
std::pair<int, std::string> run_reproduce_quick(const std::filesystem::path& run);
/// "" when both trees hold the same files (names starting with '.' and `ignore` left out) with
/// the same bytes; otherwise a description of the first differences.
std::string compare_trees(const std::filesystem::path& expected,
                          const std::filesystem::path& actual,
                          const std::vector<std::string>& ignore);
/// Report files compared byte for byte: all but timing.* (wall-clock) and, until the stimulus
/// MP4 bytes are reproducible (docs/stimuli.md, known problem: an MP4 sometimes differs between
/// builds while its frames' inputs are identical), the two files listing MP4 hashes.
std::vector<std::string> report_ignored_files();
/// id -> video_sha256 recorded in a stimulus build's shard file (empty when it does not exist).
std::map<std::string, std::string> recorded_video_hashes(const std::filesystem::path& shard_file);

}  // namespace pdm::reproduce_test
