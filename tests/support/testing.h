#pragma once
// Test helpers shared by every library's tests.
#include <filesystem>
#include <optional>
#include <string>

namespace pdm::testing {

/// A fresh, empty folder for the running test, removed when the test passes.
std::filesystem::path temp_dir();
/// The repository checkout (for scenario files and committed fixtures).
std::filesystem::path source_dir();
/// ../shared beside the checkout when present (CI always has it; a user's clone may not).
std::optional<std::filesystem::path> shared_dir();
/// The build tree (for the pdm binary in end-to-end tests).
std::filesystem::path binary_dir();

/// Exit status (-1 when it did not exit normally) and merged stdout+stderr of a shell command.
struct ShellResult {
  int rc = -1;
  std::string out;
};
/// Runs `command` with /bin/sh, stderr redirected into the captured output.
ShellResult run_shell(const std::string& command);

/// True when the environment sets `name` to a value other than "" or "0" (CI's require-knobs:
/// PDM_REQUIRE_SHARED, PDM_REQUIRE_BROWSER, PDM_REQUIRE_SLURM).
bool env_flag(const char* name);

}  // namespace pdm::testing

/// Stops the current test when ../shared is absent: a failure when PDM_REQUIRE_SHARED is set
/// (as in CI), otherwise a skip with a clear message.
#define PDM_REQUIRE_SHARED()                                                              \
  do {                                                                                    \
    if (!::pdm::testing::shared_dir()) {                                                  \
      if (::pdm::testing::env_flag("PDM_REQUIRE_SHARED"))                                 \
        FAIL() << "../shared is not beside this checkout, and PDM_REQUIRE_SHARED is set"; \
      GTEST_SKIP() << "../shared is not beside this checkout; test needs its data";       \
    }                                                                                     \
  } while (0)
