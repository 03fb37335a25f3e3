#include "reproduce_support.h"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "pdm/common/files.h"
#include "testing.h"

namespace pdm::reproduce_test {

namespace fs = std::filesystem;

fs::path pdm_binary() {
  return testing::binary_dir() / "bin" / "pdm";
}

fs::path eth_file() {
  return *testing::shared_dir() / "data" / "trajectories" / "eth" / "obsmat.txt";
}

std::vector<std::string> quick_args(const fs::path& run) {
  return {"reproduce", "--quick", "-o", run.string(), "--eth", eth_file().string(), "--jobs", "2"};
}

std::pair<int, std::string> run_reproduce_quick(const fs::path& run) {
  std::string command = "'";  // appends: gcc 12 -Wrestrict (GCC bug 105651)
  command += pdm_binary().string();
  command += "'";
  for (const auto& a : quick_args(run))
    command += " '" + a + "'";
  command += " 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

namespace {

std::set<std::string> listing(const fs::path& root, const std::vector<std::string>& ignore) {
  std::set<std::string> out;
  if (!fs::exists(root)) return out;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (name[0] == '.') {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file()) continue;
    const std::string rel = fs::relative(it->path(), root).generic_string();
    if (std::find(ignore.begin(), ignore.end(), rel) == ignore.end()) out.insert(rel);
  }
  return out;
}

}  // namespace

std::string compare_trees(const fs::path& expected, const fs::path& actual,
                          const std::vector<std::string>& ignore) {
  const auto a = listing(expected, ignore), b = listing(actual, ignore);
  std::string diff;
  int shown = 0;
  for (const auto& f : a)
    if (!b.count(f) && shown++ < 10) diff += "missing: " + f + "\n";
  for (const auto& f : b)
    if (!a.count(f) && shown++ < 10) diff += "unexpected: " + f + "\n";
  for (const auto& f : a)
    if (b.count(f) && read_file(expected / f) != read_file(actual / f) && shown++ < 10)
      diff += "differs: " + f + "\n";
  return diff;
}

std::vector<std::string> report_ignored_files() {
  return {"timing.md", "timing.html"};
}

std::map<std::string, std::string> recorded_video_hashes(const fs::path& shard_file) {
  std::map<std::string, std::string> out;
  if (!fs::exists(shard_file)) return out;
  const auto j = nlohmann::json::parse(read_file(shard_file));
  for (const auto& e : j.at("entries"))
    out[e.at("id").get<std::string>()] = e.at("video_sha256").get<std::string>();
  return out;
}

}  // namespace pdm::reproduce_test
