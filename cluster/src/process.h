#pragma once
// Running an external program (sbatch) and collecting what it printed.
#include <filesystem>
#include <string>
#include <vector>

namespace pdm::cluster::detail {

struct ProcessResult {
  int exit_code = -1;  ///< exit status; 128 + N when killed by signal N
  std::string out;     ///< everything written to stdout
  std::string err;     ///< everything written to stderr
};

/// Runs `program args...` (no shell), with this process's environment, and waits for it.
/// Throws RuntimeError when it cannot be started.
ProcessResult run_process(const std::filesystem::path& program,
                          const std::vector<std::string>& args);

}  // namespace pdm::cluster::detail
