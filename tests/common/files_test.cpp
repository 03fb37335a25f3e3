#include "pdm/common/files.h"

#include <gtest/gtest.h>

#include "pdm/common/error.h"
#include "pdm/common/sha256.h"
#include "testing.h"

namespace pdm {
namespace {
namespace fs = std::filesystem;

TEST(Files, AtomicWriteReplacesWholeFile) {
  const auto dir = testing::temp_dir();
  write_file_atomic(dir / "sub" / "a.txt", "first");
  write_file_atomic(dir / "sub" / "a.txt", "second");
  EXPECT_EQ(read_file(dir / "sub" / "a.txt"), "second");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "sub"))
    ++entries;
  EXPECT_EQ(entries, 1) << "no temporary file may be left behind";
}

TEST(Files, UncommittedAtomicFileLeavesTargetUntouched) {
  const auto dir = testing::temp_dir();
  write_file_atomic(dir / "a.txt", "kept");
  {
    AtomicFile file(dir / "a.txt");
    file.stream() << "half-written";
  }  // destroyed without commit, e.g. by an exception
  EXPECT_EQ(read_file(dir / "a.txt"), "kept");
}

TEST(Files, MissingFileNamesPath) {
  try {
    read_file("/nonexistent/x.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.toml: cannot open file for reading");
  }
}

TEST(Sha256, KnownVector) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

}  // namespace
}  // namespace pdm
