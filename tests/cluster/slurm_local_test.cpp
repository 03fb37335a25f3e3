// The real thing: a one-node Slurm cluster on loopback (tools/slurm-local.sh), a tiny stimulus
// set built as a job array of 4 shards plus the dependent merge, compared byte for byte with a
// local build made by the same pdm binary. Skipped (with a message) when Slurm is not installed
// or we are not root; with PDM_REQUIRE_SLURM=1 (CI) that is a failure instead.
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "pdm/cluster/slurm.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "testing.h"

namespace pdm {
namespace {
namespace fs = std::filesystem;

using Shell = testing::ShellResult;
Shell sh(const std::string& cmd) {
  return testing::run_shell(cmd);
}

bool slurm_required() {
  const char* v = std::getenv("PDM_REQUIRE_SLURM");
  return v && std::string(v) == "1";
}

std::string pdm_bin() {
  return (testing::binary_dir() / "bin" / "pdm").string();
}

// One cluster per test process, started on first use and stopped at exit. ctest runs test
// processes in parallel; an exclusive lock keeps two clusters from starting at once on one host.
class LocalSlurm {
 public:
  static LocalSlurm& get() {
    static LocalSlurm instance;
    return instance;
  }
  /// Why there is no cluster (empty when there is one).
  const std::string& unavailable() const { return unavailable_; }
  const fs::path& dir() const { return dir_; }

  ~LocalSlurm() {
    if (started_) sh(script_ + " stop " + dir_.string());
    if (lock_fd_ >= 0) ::close(lock_fd_);
  }
  LocalSlurm(const LocalSlurm&) = delete;
  LocalSlurm& operator=(const LocalSlurm&) = delete;

 private:
  LocalSlurm() {
    script_ = (testing::source_dir() / "tools" / "slurm-local.sh").string();
    if (!cluster::find_on_path("sbatch") || !fs::exists("/usr/sbin/slurmctld") ||
        !fs::exists("/usr/sbin/munged")) {
      unavailable_ = "Slurm is not installed (Debian packages slurm-wlm and munge)";
      return;
    }
    if (::geteuid() != 0) {
      unavailable_ = "a local Slurm cluster needs root (SlurmUser=root)";
      return;
    }
    lock_fd_ = ::open("/tmp/pdmkit-slurm-local.lock", O_CREAT | O_RDWR, 0644);
    if (lock_fd_ >= 0) ::flock(lock_fd_, LOCK_EX);
    dir_ = fs::temp_directory_path() / "pdmkit-tests" / ("slurm-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    const auto r = sh(script_ + " start " + dir_.string());
    const auto at = r.out.rfind("SLURM_CONF=");
    if (r.rc != 0 || at == std::string::npos) {
      start_error_ =
          "tools/slurm-local.sh start failed (exit " + std::to_string(r.rc) + "): " + r.out;
      return;
    }
    started_ = true;
    std::string conf = r.out.substr(at + 11);
    conf = conf.substr(0, conf.find('\n'));
    ::setenv("SLURM_CONF", conf.c_str(), 1);
  }

 public:
  const std::string& start_error() const { return start_error_; }

 private:
  std::string script_;
  fs::path dir_;
  std::string unavailable_;
  std::string start_error_;
  bool started_ = false;
  int lock_fd_ = -1;
};

#define PDM_REQUIRE_LOCAL_SLURM()                                                        \
  do {                                                                                   \
    const auto& slurm = LocalSlurm::get();                                               \
    if (!slurm.unavailable().empty()) {                                                  \
      if (slurm_required()) FAIL() << slurm.unavailable() << " but PDM_REQUIRE_SLURM=1"; \
      GTEST_SKIP() << slurm.unavailable() << "; not testing on a real cluster";          \
    }                                                                                    \
    ASSERT_TRUE(slurm.start_error().empty()) << slurm.start_error();                     \
  } while (0)

// The tiny set of tests/stimuli_build, through the CLI: 2 question variants + 1 reference of
// each of two scenarios, 160x90 halves, 2 s runs.
const char* kDesign = " stimuli design --per-scenario 2 --seed 11 --scenarios ";
const char* kScenarios = "narrow_exit,standing_group";
const char* kBuildArgs = "--size 160x90 --set duration=2";

fs::path designed(const fs::path& set) {
  const auto r = sh(pdm_bin() + kDesign + kScenarios + " -o " + set.string());
  EXPECT_EQ(r.rc, 0) << r.out;
  return set;
}

fs::path local_build(const fs::path& set) {
  designed(set);
  const auto r = sh(pdm_bin() + " stimuli build " + set.string() + " --jobs 1 " + kBuildArgs);
  EXPECT_EQ(r.rc, 0) << r.out;
  return set;
}

// Every file a build leaves in the set except the per-run records (shards/, slurm/).
std::map<std::string, std::string> built_files(const fs::path& set) {
  std::map<std::string, std::string> out;
  for (const auto& f : fs::recursive_directory_iterator(set)) {
    if (!f.is_regular_file()) continue;
    const std::string rel = fs::relative(f.path(), set).string();
    if (rel.rfind("shards/", 0) == 0 || rel.rfind("slurm/", 0) == 0) continue;
    if (fs::path(rel).filename().string().front() == '.') continue;  // stale temporaries
    out[rel] = sha256_file(f.path());
  }
  return out;
}

struct Submitted {
  std::string array_id;
  std::string merge_id;
};

Submitted submit(const std::string& cmd) {
  const auto r = sh(cmd);
  EXPECT_EQ(r.rc, 0) << cmd << "\n" << r.out;
  std::smatch m;
  const std::regex re("submitted array job ([0-9]+) \\(tasks 1-[0-9]+\\) and merge job ([0-9]+)");
  if (!std::regex_search(r.out, m, re)) {
    ADD_FAILURE() << "no job ids in: " << r.out;
    return {};
  }
  return {m[1], m[2]};
}

// Job states of a job (all tasks of an array), once none is pending or running any more.
std::vector<std::string> wait_for(const std::string& id, int timeout_s = 150) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  std::vector<std::string> states;
  while (std::chrono::steady_clock::now() < until) {
    const auto r = sh("scontrol -o show job " + id);
    states.clear();
    const std::regex re("JobState=([A-Z_]+)");
    for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), re);
         it != std::sregex_iterator(); ++it)
      states.push_back((*it)[1]);
    const bool busy =
        states.empty() || std::any_of(states.begin(), states.end(), [](const auto& s) {
          return s == "PENDING" || s == "RUNNING" || s == "CONFIGURING" || s == "COMPLETING" ||
                 s == "SUSPENDED" || s == "REQUEUED";
        });
    if (!busy) return states;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ADD_FAILURE() << "job " << id << " still not finished after " << timeout_s
                << " s: " << sh("squeue; scontrol -o show job " + id).out;
  return states;
}

std::string logs(const fs::path& set) {
  return sh("tail -n 5 " + (set / "slurm" / "logs").string() + "/*.out").out;
}

void expect_identical_to_local(const fs::path& cluster_set, const fs::path& local_set) {
  const auto local = built_files(local_set);
  const auto remote = built_files(cluster_set);
  EXPECT_EQ(remote.size(), local.size());
  for (const auto& [rel, hash] : local) {
    const auto it = remote.find(rel);
    if (it == remote.end())
      ADD_FAILURE() << rel << " missing from the cluster build";
    else
      EXPECT_EQ(it->second, hash) << rel << " differs from the local build";
  }
  EXPECT_EQ(read_file(cluster_set / "manifest.json"), read_file(local_set / "manifest.json"));
}

TEST(SlurmLocal, ArrayOfFourShardsAndMergeEqualTheLocalBuild) {
  PDM_REQUIRE_LOCAL_SLURM();
  const fs::path root = testing::temp_dir();
  const fs::path local = local_build(root / "local");
  const fs::path set = designed(root / "cluster");
  const auto jobs = submit(pdm_bin() + " cluster slurm stimuli " + set.string() +
                           " --tasks 4 --time 10 --args=\"" + kBuildArgs + "\" --submit");
  ASSERT_FALSE(jobs.merge_id.empty());
  const auto array = wait_for(jobs.array_id);
  EXPECT_EQ(array, std::vector<std::string>(4, "COMPLETED")) << logs(set);
  EXPECT_EQ(wait_for(jobs.merge_id), std::vector<std::string>{"COMPLETED"}) << logs(set);
  for (int k = 1; k <= 4; ++k)
    EXPECT_TRUE(fs::is_regular_file(set / "shards" / (std::to_string(k) + "-of-4.json"))) << k;
  expect_identical_to_local(set, local);
  // Every video of the merged manifest was verified against its shard record.
  EXPECT_NE(read_file(set / "slurm" / "logs" / ("stimuli-merge-" + jobs.merge_id + ".out"))
                .find("merged 6 entries from 4 shard files"),
            std::string::npos)
      << logs(set);
}

TEST(SlurmLocal, TaskKilledMidwayIsResubmittedAloneAndTheResultIsTheSame) {
  PDM_REQUIRE_LOCAL_SLURM();
  const fs::path root = testing::temp_dir();
  const fs::path local = local_build(root / "local");
  const fs::path set = designed(root / "cluster");
  // The pdm of array task 2 is killed (SIGKILL) once its first video is recorded, the first
  // time only: a node lost in the middle of a shard.
  const fs::path marker = root / "kill-task-2-once";
  write_file_atomic(marker, "");
  const fs::path wrapper = root / "bin" / "pdm";
  write_file_atomic(wrapper,
                    "#!/bin/bash\n"
                    "if [ \"${SLURM_ARRAY_TASK_ID:-}\" = 2 ] && rm " +
                        marker.string() +
                        " 2>/dev/null; then\n"
                        "  " +
                        pdm_bin() +
                        " \"$@\" & pid=$!\n"
                        "  for _ in $(seq 1 1200); do\n"
                        "    [ -e " +
                        (set / "shards" / "2-of-4.json").string() +
                        " ] && break\n"
                        "    kill -0 $pid 2>/dev/null || break\n"
                        "    sleep 0.05\n"
                        "  done\n"
                        "  kill -9 $pid; echo 'test: killed pdm midway' >&2; exit 137\n"
                        "fi\n"
                        "exec " +
                        pdm_bin() + " \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  const auto jobs =
      submit(pdm_bin() + " cluster slurm stimuli " + set.string() + " --tasks 4 --pdm " +
             wrapper.string() + " --args=\"" + kBuildArgs + "\" --submit");
  ASSERT_FALSE(jobs.array_id.empty());
  const auto first = wait_for(jobs.array_id);
  EXPECT_EQ(std::count(first.begin(), first.end(), "COMPLETED"), 3) << logs(set);
  EXPECT_EQ(std::count(first.begin(), first.end(), "FAILED"), 1) << logs(set);
  // The merge never ran: its dependency can no longer be satisfied (cancelled, or pending
  // with DependencyNeverSatisfied on older Slurm).
  const auto merge_state = sh("scontrol -o show job " + jobs.merge_id).out;
  EXPECT_EQ(merge_state.find("JobState=COMPLETED"), std::string::npos) << merge_state;
  sh("scancel " + jobs.merge_id);
  // Midway: shard 2 (entries 1 and 5) has one video recorded, not both.
  const std::string record = read_file(set / "shards" / "2-of-4.json");
  EXPECT_FALSE(fs::exists(marker));
  const auto local_manifest = read_file(local / "manifest.json");
  int built_of_shard2 = 0;
  for (const auto& [rel, hash] : built_files(set))
    if (rel.rfind("videos/", 0) == 0 && record.find(hash) != std::string::npos) ++built_of_shard2;
  EXPECT_EQ(built_of_shard2, 1) << record;

  // Resubmit only task 2, then the merge after it (docs/cluster.md).
  const fs::path array_script = set / "slurm" / "stimuli-array.sh";
  const auto again = sh("sbatch --parsable --array=2 " + array_script.string());
  ASSERT_EQ(again.rc, 0) << again.out;
  const std::string again_id = again.out.substr(0, again.out.find_first_of(";\n"));
  const auto merge = sh("sbatch --parsable --dependency=afterok:" + again_id + " " +
                        (set / "slurm" / "stimuli-merge.sh").string());
  ASSERT_EQ(merge.rc, 0) << merge.out;
  const std::string merge_id = merge.out.substr(0, merge.out.find_first_of(";\n"));
  EXPECT_EQ(wait_for(again_id), std::vector<std::string>{"COMPLETED"}) << logs(set);
  EXPECT_EQ(wait_for(merge_id), std::vector<std::string>{"COMPLETED"}) << logs(set);
  // The rerun built only what the killed task had not finished.
  EXPECT_NE(read_file(set / "slurm" / "logs" / ("stimuli-" + again_id + "_2.out"))
                .find("stimuli build 2/4: 2 entries, 1 built, 1 already done"),
            std::string::npos)
      << logs(set);
  expect_identical_to_local(set, local);
  EXPECT_EQ(read_file(set / "manifest.json"), local_manifest);
}

TEST(SlurmLocal, IdentifyBatchEqualsLocalRunsAndIsIndexed) {
  PDM_REQUIRE_LOCAL_SLURM();
  const fs::path root = testing::temp_dir();
  const std::string scenario = (testing::source_dir() / "scenarios" / "pass_through.toml").string();
  std::vector<fs::path> inputs;
  std::string files;
  for (const char* seed : {"1", "2", "3"}) {
    inputs.push_back(root / "in" / (std::string("pt_seed") + seed + ".csv"));
    fs::create_directories(inputs.back().parent_path());
    const auto r = sh(pdm_bin() + " simulate " + scenario + " --set duration=2 --seed " + seed +
                      " -o " + inputs.back().string());
    ASSERT_EQ(r.rc, 0) << r.out;
    const auto l = sh(pdm_bin() + " identify " + inputs.back().string() + " -q -o " +
                      (root / "local" / inputs.back().stem()).string());
    ASSERT_EQ(l.rc, 0) << l.out;
    files += " " + inputs.back().string();
  }
  const fs::path out = root / "out";
  const auto jobs = submit(pdm_bin() + " cluster slurm identify" + files + " -o " + out.string() +
                           " --tasks 2 --submit");
  ASSERT_FALSE(jobs.merge_id.empty());
  EXPECT_EQ(wait_for(jobs.array_id), std::vector<std::string>(2, "COMPLETED")) << logs(out);
  EXPECT_EQ(wait_for(jobs.merge_id), std::vector<std::string>{"COMPLETED"}) << logs(out);
  for (const auto& in : inputs)
    for (const char* f : {"pedestrians.csv", "frames.csv", "tracks.png"}) {
      const fs::path got = out / in.stem() / f;
      ASSERT_TRUE(fs::is_regular_file(got)) << got << "\n" << logs(out);
      EXPECT_EQ(sha256_file(got), sha256_file(root / "local" / in.stem() / f)) << got;
    }
  const std::string index = read_file(out / "index.csv");
  EXPECT_EQ(std::count(index.begin(), index.end(), '\n'), 4) << index;
  for (const auto& in : inputs)
    EXPECT_NE(index.find("\n" + in.stem().string() + "," + fs::canonical(in).string() + "," +
                         sha256_file(in) + ","),
              std::string::npos)
        << index;
}

TEST(SlurmLocal, MalformedClusterConfigurationIsReportedAndNothingBuiltIsTouched) {
  if (!cluster::find_on_path("sbatch")) {
    if (slurm_required()) FAIL() << "sbatch is not installed but PDM_REQUIRE_SLURM=1";
    GTEST_SKIP() << "Slurm is not installed (Debian package slurm-wlm); not testing real sbatch";
  }
  const fs::path root = testing::temp_dir();
  const fs::path set = designed(root / "set");
  write_file_atomic(set / "videos" / "NE-ref.mp4", "a video built earlier");
  const auto before = built_files(set);
  write_file_atomic(root / "bad.conf",
                    "ClusterName=x\nSlurmctldHost=\nNodeName=[\nthis is not slurm.conf\n");
  const auto r = sh("SLURM_CONF=" + (root / "bad.conf").string() + " " + pdm_bin() +
                    " cluster slurm stimuli " + set.string() + " --tasks 4 --submit");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_EQ(
      r.out.rfind("pdm: error: sbatch " +
                      (fs::canonical(set) / "slurm" / "stimuli-array.sh").string() + " failed",
                  0),
      0U)
      << r.out;
  EXPECT_NE(r.out.find("sbatch: error"), std::string::npos) << r.out;  // sbatch's own words
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(built_files(set), before);

  // sbatch absent from PATH: the clear message, and not even the scripts are written.
  fs::remove_all(set / "slurm");
  const auto none =
      sh("PATH=/nonexistent " + pdm_bin() + " cluster slurm stimuli " + set.string() + " --submit");
  EXPECT_EQ(none.rc, 1);
  EXPECT_EQ(none.out,
            "pdm: error: sbatch not found on PATH: install Slurm's client tools or run the script "
            "on a login node\n");
  EXPECT_FALSE(fs::exists(set / "slurm"));
  EXPECT_EQ(built_files(set), before);
}

}  // namespace
}  // namespace pdm
