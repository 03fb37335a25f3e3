#pragma once
// File helpers. Outputs are written to a temporary name beside the target and renamed into
// place, so an interrupted run never leaves a half-written file under a final name.
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace pdm {

/// Reads a whole file; throws InputError naming the path when it cannot be read.
std::string read_file(const std::filesystem::path& path);

/// Writes `content` to `path` atomically (temp file + fsync + rename). Creates parent folders.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// A file being written under a temporary name; commit() renames it to its final name.
/// Destroyed without commit(), the temporary file is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  std::ostream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }
  const std::filesystem::path& final_path() const { return final_path_; }
  /// Flushes, closes and renames into place. Throws RuntimeError on failure.
  void commit();

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

/// A temporary path beside `final_path` (same folder, so rename is atomic), unique per process.
std::filesystem::path temp_path_for(const std::filesystem::path& final_path);

/// Ensures `dir` exists and is writable; throws RuntimeError with a one-line cause otherwise.
void ensure_writable_directory(const std::filesystem::path& dir);

}  // namespace pdm
