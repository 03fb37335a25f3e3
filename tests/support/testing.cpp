#include "testing.h"

#include <gtest/gtest.h>

#include <atomic>

namespace pdm::testing {
namespace fs = std::filesystem;

fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (char& c : name)
    if (c == '/') c = '_';
  const fs::path dir = fs::temp_directory_path() / "pdmkit-tests" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path source_dir() { return PDM_SOURCE_DIR; }
fs::path binary_dir() { return PDM_BINARY_DIR; }

std::optional<fs::path> shared_dir() {
  const fs::path dir = PDM_SHARED_DIR;
  if (fs::is_directory(dir / "notes")) return fs::weakly_canonical(dir);
  return std::nullopt;
}

}  // namespace pdm::testing
