// `pdm reproduce --quick` as a child process: interrupted with SIGINT and restarted, it skips
// the finished stages and ends with the same report and stage markers as an uninterrupted run;
// no half-written file is left under a final name; a failing stage is named and keeps the
// finished ones.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <set>
#include <thread>

#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "reproduce_support.h"
#include "testing.h"

extern char** environ;

namespace pdm {
namespace {

namespace fs = std::filesystem;
using namespace reproduce_test;

pid_t spawn_pdm(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv{pdm_binary().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> raw;
  for (auto& a : argv)
    raw.push_back(a.data());
  raw.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, raw[0], &actions, nullptr, raw.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

std::set<std::string> markers(const fs::path& run) {
  std::set<std::string> out;
  if (!fs::exists(run / "stages")) return out;
  for (const auto& e : fs::directory_iterator(run / "stages"))
    if (e.path().extension() == ".json" && e.path().filename().string()[0] != '.')
      out.insert(e.path().stem().string());
  return out;
}

TEST(Reproduce, InterruptedRunResumesToTheSameResult) {
  PDM_REQUIRE_SHARED();
  const fs::path dir = testing::temp_dir();
  const fs::path whole = dir / "whole", parted = dir / "parted";

  // Uninterrupted reference run.
  const auto [rc_whole, out_whole] = run_reproduce_quick(whole);
  ASSERT_EQ(rc_whole, 0) << out_whole;

  // Interrupt: SIGINT in the middle of the stimulus build, as soon as its first videos are
  // recorded (the build has 52; on a fast machine it takes seconds).
  const pid_t pid = spawn_pdm(quick_args(parted), dir / "interrupted.log");
  ASSERT_GT(pid, 0);
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(parted / "set" / "shards" / "1-of-1.json") &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(300))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT)
      << "the run finished before it could be interrupted; log:\n"
      << read_file(dir / "interrupted.log");
  const std::set<std::string> done = markers(parted);
  EXPECT_TRUE(done.count("design")) << "the design stage should have finished";
  EXPECT_FALSE(done.count("report")) << "the run should have been interrupted before the end";

  // No half-written file under a final name: every video present is one the build recorded
  // (with its hash) as finished; temporary files are dot-files.
  const fs::path videos = parted / "set" / "videos";
  if (fs::exists(videos)) {
    const auto recorded = recorded_video_hashes(parted / "set" / "shards" / "1-of-1.json");
    for (const auto& e : fs::directory_iterator(videos)) {
      const std::string name = e.path().filename().string();
      if (name[0] == '.') continue;
      const std::string id = e.path().stem().string();
      ASSERT_TRUE(recorded.count(id)) << name << " exists but was not recorded as finished";
      EXPECT_EQ(recorded.at(id), sha256_file(e.path())) << name;
    }
  }

  // Restart: finished stages are reused, the rest done; the result equals the whole run.
  const auto [rc_resumed, out_resumed] = run_reproduce_quick(parted);
  ASSERT_EQ(rc_resumed, 0) << out_resumed;
  for (const auto& stage : done)
    EXPECT_NE(out_resumed.find("  " + stage + std::string(11 - stage.size(), ' ') + " reused"),
              std::string::npos)
        << "stage " << stage << " finished before the interrupt but was run again:\n"
        << out_resumed;
  EXPECT_EQ(compare_trees(whole / "report", parted / "report", report_ignored_files()), "");
  // The stage markers hash every stage's inputs and outputs, the MP4s and study.db among them
  // (study.db records imported files relative to its folder, so two run folders agree).
  EXPECT_EQ(compare_trees(whole / "stages", parted / "stages", {}), "");
  EXPECT_EQ(compare_trees(whole / "labels", parted / "labels", {}), "");

  // A failing stage is named; the stages before it stay done; fixing the cause resumes.
  fs::remove_all(parted / "fit");
  write_file_atomic(parted / "fit", "not a folder\n");
  const auto [rc_fail, out_fail] = run_reproduce_quick(parted);
  EXPECT_EQ(rc_fail, 1) << out_fail;
  EXPECT_NE(out_fail.find("stage 'fit' failed"), std::string::npos) << out_fail;
  for (const char* stage : {"design", "build", "plan", "site", "ratings", "import"})
    EXPECT_TRUE(fs::exists(parted / "stages" / (std::string(stage) + ".json"))) << stage;
  fs::remove(parted / "fit");
  const auto [rc_fixed, out_fixed] = run_reproduce_quick(parted);
  ASSERT_EQ(rc_fixed, 0) << out_fixed;
  EXPECT_NE(out_fixed.find("  import      reused"), std::string::npos) << out_fixed;
  EXPECT_EQ(compare_trees(whole / "report", parted / "report", report_ignored_files()), "");

  // An output changed after its stage finished no longer matches the marker: that stage runs
  // again (and restores it); the others are reused.
  write_file_atomic(parted / "plan.csv", "edited\n");
  const auto [rc_edit, out_edit] = run_reproduce_quick(parted);
  ASSERT_EQ(rc_edit, 0) << out_edit;
  EXPECT_NE(out_edit.find("  plan        done"), std::string::npos) << out_edit;
  EXPECT_NE(out_edit.find("  build       reused"), std::string::npos) << out_edit;
  EXPECT_EQ(read_file(parted / "plan.csv"), read_file(whole / "plan.csv"));
  EXPECT_EQ(compare_trees(whole / "report", parted / "report", report_ignored_files()), "");
}

}  // namespace
}  // namespace pdm
