#include "pdm/common/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "pdm/common/error.h"

namespace pdm {
namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), 0, "", "read error");
  return buffer.str();
}

fs::path temp_path_for(const fs::path& final_path) {
  static std::atomic<unsigned> counter{0};
  // Built by appends: "." + std::string&& trips gcc 12's -Wrestrict false positive (GCC bug
  // 105651).
  std::string name = ".";
  name += final_path.filename().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(counter++);
  return final_path.parent_path() / name;
}

namespace {
void fsync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}
}  // namespace

void ensure_writable_directory(const fs::path& dir) {
  std::error_code ec;
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) throw RuntimeError(dir.string() + ": cannot create folder: " + ec.message());
  const fs::path probe = dir.empty() ? fs::path(".") : dir;
  if (::access(probe.c_str(), W_OK) != 0)
    throw RuntimeError(probe.string() + ": folder is not writable: " + std::strerror(errno));
}

AtomicFile::AtomicFile(fs::path final_path)
    : final_path_(std::move(final_path)), temp_path_(temp_path_for(final_path_)) {
  ensure_writable_directory(final_path_.parent_path());
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw RuntimeError(temp_path_.string() + ": cannot open for writing");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw RuntimeError(temp_path_.string() + ": write failed");
  out_.close();
  fsync_path(temp_path_);
  std::error_code ec;
  fs::rename(temp_path_, final_path_, ec);
  if (ec) throw RuntimeError(final_path_.string() + ": cannot rename into place: " + ec.message());
  committed_ = true;
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  AtomicFile file(path);
  file.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  file.commit();
}

}  // namespace pdm
