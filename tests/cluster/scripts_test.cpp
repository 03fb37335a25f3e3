// The generated Slurm scripts, run without Slurm: each array task is executed by bash with
// SLURM_ARRAY_TASK_ID set and a stand-in pdm that records its arguments; submission goes to a
// stand-in sbatch. Also the option checks, the missing-sbatch message and the identify index.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "pdm/cluster/slurm.h"
#include "pdm/common/error.h"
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

void write_executable(const fs::path& path, const std::string& text) {
  write_file_atomic(path, text);
  fs::permissions(path, fs::perms::owner_all);
}

// A stand-in pdm: appends its arguments (one line per call) to calls.txt beside it.
fs::path fake_pdm(const fs::path& dir) {
  const fs::path p = dir / "bin" / "pdm";
  write_executable(p, "#!/bin/bash\necho \"$*\" >> " + (dir / "calls.txt").string() + "\n");
  return p;
}

fs::path designed_set(const fs::path& dir) {
  write_file_atomic(dir / "manifest.json", "{\"entries\": []}\n");
  write_file_atomic(dir / "videos" / "SG-01.mp4", "built video bytes");
  return dir;
}

std::map<std::string, std::string> hashes_under(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& f : fs::recursive_directory_iterator(dir))
    if (f.is_regular_file()) out[fs::relative(f.path(), dir).string()] = sha256_file(f.path());
  return out;
}

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(SlurmScripts, EachArrayTaskBuildsItsOneBasedShardAndMergeRunsAfter) {
  const fs::path root = testing::temp_dir();
  const fs::path set = designed_set(root / "set");
  cluster::SlurmOptions o;
  o.tasks = 3;
  o.cpus = 2;
  o.partition = "short,long";
  o.time = "1:30:00";
  o.mem = "4G";
  o.pdm = fake_pdm(root);
  o.task_args = {"--size", "160x90", "--set", "duration=2", "it's"};
  const auto jobs = cluster::slurm_stimuli(set, o);
  EXPECT_EQ(jobs.array_script, fs::canonical(set) / "slurm" / "stimuli-array.sh");
  EXPECT_TRUE(fs::is_directory(jobs.log_dir));
  EXPECT_FALSE(jobs.array_job_id.has_value());

  const std::string array = read_file(jobs.array_script);
  for (const char* line :
       {"#SBATCH --array=1-3\n", "#SBATCH --cpus-per-task=2\n", "#SBATCH --partition=short,long\n",
        "#SBATCH --time=1:30:00\n", "#SBATCH --mem=4G\n"})
    EXPECT_NE(array.find(line), std::string::npos) << line << "\n" << array;
  EXPECT_NE(array.find("#SBATCH --output=" + jobs.log_dir.string() + "/stimuli-%A_%a.out"),
            std::string::npos);

  // Run every task as Slurm would: task K must build shard K/3 with --jobs 2 and the args.
  for (int k = 1; k <= 3; ++k) {
    const auto r =
        sh("SLURM_ARRAY_TASK_ID=" + std::to_string(k) + " bash " + jobs.array_script.string());
    EXPECT_EQ(r.rc, 0) << r.out;
  }
  const std::string calls = read_file(root / "calls.txt");
  const std::string set_abs = fs::canonical(set).string();
  for (int k = 1; k <= 3; ++k)
    EXPECT_NE(calls.find("stimuli build " + set_abs + " --shard " + std::to_string(k) +
                         "/3 --jobs 2 --size 160x90 --set duration=2 it's\n"),
              std::string::npos)
        << calls;
  // Outside the array: refused, pdm not called.
  for (const char* k : {"0", "4"}) {
    const auto r =
        sh(std::string("SLURM_ARRAY_TASK_ID=") + k + " bash " + jobs.array_script.string());
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.out.find("outside 1..3"), std::string::npos) << r.out;
  }
  EXPECT_NE(sh("env -u SLURM_ARRAY_TASK_ID bash " + jobs.array_script.string()).rc, 0);
  EXPECT_EQ(read_file(root / "calls.txt"), calls);

  const std::string merge = read_file(jobs.merge_script);
  EXPECT_NE(merge.find("#SBATCH --cpus-per-task=1\n"), std::string::npos) << merge;
  EXPECT_NE(merge.find("#SBATCH --kill-on-invalid-dep=yes\n"), std::string::npos) << merge;
  EXPECT_EQ(sh("bash " + jobs.merge_script.string()).rc, 0);
  EXPECT_NE(read_file(root / "calls.txt")
                .find("stimuli merge " + set_abs + "\nstimuli analyse " + set_abs + "\n"),
            std::string::npos);
  // The built video was not touched.
  EXPECT_EQ(read_file(set / "videos" / "SG-01.mp4"), "built video bytes");
}

TEST(SlurmScripts, SubmitSubmitsTheMergeAfterOkOnTheArray) {
  const fs::path root = testing::temp_dir();
  const fs::path set = designed_set(root / "set");
  // A stand-in sbatch: logs its arguments, answers job ids 41 then 42 (with a cluster name, as
  // --parsable does on multi-cluster sites).
  const fs::path bin = root / "sbatch-bin";
  write_executable(bin / "sbatch", "#!/bin/bash\necho \"$*\" >> " + (root / "sbatch.txt").string() +
                                       "\nn=$(wc -l < " + (root / "sbatch.txt").string() +
                                       ")\necho \"$((40 + n));cluster1\"\n");
  ScopedEnv path("PATH", bin.string() + ":/usr/bin:/bin");
  cluster::SlurmOptions o;
  o.pdm = fake_pdm(root);
  o.submit = true;
  const auto jobs = cluster::slurm_stimuli(set, o);
  EXPECT_EQ(jobs.array_job_id.value_or(""), "41");
  EXPECT_EQ(jobs.merge_job_id.value_or(""), "42");
  EXPECT_EQ(read_file(root / "sbatch.txt"), "--parsable " + jobs.array_script.string() +
                                                "\n--parsable --dependency=afterok:41 " +
                                                jobs.merge_script.string() + "\n");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "no error";
  return {};
}

TEST(SlurmScripts, FailingSbatchIsReportedWithItsMessage) {
  const fs::path root = testing::temp_dir();
  const fs::path set = designed_set(root / "set");
  const fs::path bin = root / "sbatch-bin";
  write_executable(bin / "sbatch",
                   "#!/bin/bash\necho 'sbatch: error: Batch job submission failed: Invalid "
                   "partition name specified' >&2\nexit 1\n");
  ScopedEnv path("PATH", bin.string() + ":/usr/bin:/bin");
  const auto before = hashes_under(set);
  cluster::SlurmOptions o;
  o.pdm = fake_pdm(root);
  o.submit = true;
  o.partition = "nosuch";
  const std::string msg = error_of([&] { cluster::slurm_stimuli(set, o); });
  EXPECT_NE(msg.find("sbatch " + (fs::canonical(set) / "slurm" / "stimuli-array.sh").string() +
                     " failed (exit 1): sbatch: error: Batch job submission failed: Invalid "
                     "partition name specified"),
            std::string::npos)
      << msg;
  // Only the scripts were written; everything built is as it was.
  auto after = hashes_under(set);
  std::erase_if(after, [](const auto& kv) { return kv.first.rfind("slurm/", 0) == 0; });
  EXPECT_EQ(after, before);
}

TEST(SlurmScripts, FailedMergeSubmissionSaysTheArrayIsQueued) {
  const fs::path root = testing::temp_dir();
  const fs::path set = designed_set(root / "set");
  const fs::path bin = root / "sbatch-bin";
  // Accepts the array (job 41), refuses the merge.
  write_executable(bin / "sbatch",
                   "#!/bin/bash\nif [[ \"$*\" == *afterok* ]]; then echo "
                   "'sbatch: error: Job dependency problem' >&2; exit 1; fi\n"
                   "echo 41\n");
  ScopedEnv path("PATH", bin.string() + ":/usr/bin:/bin");
  cluster::SlurmOptions o;
  o.pdm = fake_pdm(root);
  o.submit = true;
  const std::string msg = error_of([&] { cluster::slurm_stimuli(set, o); });
  EXPECT_NE(msg.find("sbatch --dependency=afterok:41 "), std::string::npos) << msg;
  EXPECT_NE(msg.find("sbatch: error: Job dependency problem (array job 41 was submitted; submit "
                     "the merge by hand"),
            std::string::npos)
      << msg;
}

TEST(SlurmScripts, AbsentSbatchOrBadOptionsChangeNothing) {
  const fs::path root = testing::temp_dir();
  const fs::path set = designed_set(root / "set");
  const auto before = hashes_under(set);
  cluster::SlurmOptions good;
  good.pdm = fake_pdm(root);
  {
    ScopedEnv path("PATH", (root / "empty").string());
    auto o = good;
    o.submit = true;
    EXPECT_EQ(error_of([&] { cluster::slurm_stimuli(set, o); }),
              "sbatch not found on PATH: install Slurm's client tools or run the script on a "
              "login node");
    EXPECT_NE(error_of([&] {
                cluster::slurm_identify({set / "manifest.json"}, root / "out", o);
              }).find("sbatch not found on PATH"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(root / "out"));
  }
  const std::vector<std::pair<std::function<void(cluster::SlurmOptions&)>, std::string>> bad = {
      {[](auto& o) { o.tasks = 0; }, "--tasks: expected 1..1000, got 0"},
      {[](auto& o) { o.tasks = 1001; }, "--tasks: expected 1..1000, got 1001"},
      {[](auto& o) { o.cpus = 0; }, "--cpus: expected 1..1024, got 0"},
      {[](auto& o) { o.time = "1:75"; }, "--time: expected a Slurm time limit"},
      {[](auto& o) { o.time = "2h"; }, "--time: expected a Slurm time limit"},
      {[](auto& o) { o.time = "1-25"; }, "--time: expected a Slurm time limit"},
      {[](auto& o) { o.mem = "4X"; }, "--mem: expected an amount of memory"},
      {[](auto& o) { o.mem = "-1G"; }, "--mem: expected an amount of memory"},
      {[](auto& o) { o.partition = "a b"; }, "--partition: expected partition names"},
      {[](auto& o) { o.partition = "a,"; }, "--partition: expected partition names"},
      {[](auto& o) { o.pdm = "/no/such/pdm"; }, "--pdm: not an executable file: /no/such/pdm"},
      {[](auto& o) {
         o.task_args = {"--jobs", "3"};
       },
       "--args: '--jobs' is set by the cluster"},
      {[](auto& o) { o.task_args = {"--shard=1/2"}; }, "--args: '--shard=1/2' is set by"},
  };
  for (const auto& [mutate, expected] : bad) {
    auto o = good;
    mutate(o);
    const std::string msg = error_of([&] { cluster::slurm_stimuli(set, o); });
    EXPECT_NE(msg.find(expected), std::string::npos) << msg << " / expected " << expected;
  }
  EXPECT_NE(
      error_of([&] { cluster::slurm_stimuli(root / "no-set", good); }).find("no stimulus manifest"),
      std::string::npos);
  EXPECT_NE(
      error_of([&] { cluster::slurm_stimuli(root / "with space", good); }).find("without spaces"),
      std::string::npos);
  EXPECT_EQ(hashes_under(set), before);
  EXPECT_FALSE(fs::exists(set / "slurm"));
  // Accepted forms of --time and --mem.
  for (const char* t : {"30", "30:00", "2:00:00", "1-12", "1-0:30", "2-00:00:00", "UNLIMITED"})
    EXPECT_NO_THROW(cluster::check_slurm_time(t)) << t;
  for (const char* m : {"4000", "4G", "512M", "1T", "0"})
    EXPECT_NO_THROW(cluster::check_slurm_mem(m)) << m;
}

TEST(SlurmScripts, ShellQuotingSurvivesBash) {
  for (const std::string s : {"plain", "it's", "a b", "$HOME `id` \"q\" \\ *", ""}) {
    const auto r = sh("printf '%s' " + cluster::shell_quote(s));
    EXPECT_EQ(r.out, s);
  }
}

TEST(SlurmScripts, IdentifyTasksTakeEveryNthFileIntoItsOwnFolder) {
  const fs::path root = testing::temp_dir();
  const std::vector<fs::path> files = {root / "eth" / "obsmat.txt", root / "hotel" / "obsmat.txt",
                                       root / "zara.csv"};
  for (const auto& f : files)
    write_file_atomic(f, "1 1 0 0\n");
  EXPECT_EQ(cluster::identify_output_names(files),
            (std::vector<std::string>{"eth_obsmat", "hotel_obsmat", "zara"}));
  EXPECT_NE(error_of([&] {
              cluster::identify_output_names({root / "a" / "x.txt", root / "a" / "x.csv"});
            }).find("would both write a_x/"),
            std::string::npos);

  cluster::SlurmOptions o;
  o.tasks = 2;
  o.pdm = fake_pdm(root);
  o.task_args = {"--format", "xy4"};
  const auto jobs = cluster::slurm_identify(files, root / "out", o);
  EXPECT_EQ(jobs.tasks, 2);
  for (int k = 1; k <= 2; ++k)
    EXPECT_EQ(
        sh("SLURM_ARRAY_TASK_ID=" + std::to_string(k) + " bash " + jobs.array_script.string()).rc,
        0);
  const std::string r = fs::canonical(root).string();
  EXPECT_EQ(read_file(root / "calls.txt"),
            "identify " + r + "/eth/obsmat.txt -o " + r +
                "/out/eth_obsmat --threads 1 --quiet --format xy4\n" + "identify " + r +
                "/zara.csv -o " + r + "/out/zara --threads 1 --quiet --format xy4\n" + "identify " +
                r + "/hotel/obsmat.txt -o " + r +
                "/out/hotel_obsmat --threads 1 --quiet --format xy4\n");
  EXPECT_EQ(read_file(root / "out" / "slurm" / "identify-inputs.tsv"),
            "# name\tinput (written by pdm cluster slurm identify)\neth_obsmat\t" + r +
                "/eth/obsmat.txt\nhotel_obsmat\t" + r + "/hotel/obsmat.txt\nzara\t" + r +
                "/zara.csv\n");
  // More tasks than files: one task per file.
  o.tasks = 10;
  EXPECT_EQ(cluster::slurm_identify(files, root / "out", o).tasks, 3);
  EXPECT_NE(read_file(root / "out" / "slurm" / "identify-array.sh").find("#SBATCH --array=1-3\n"),
            std::string::npos);
}

TEST(SlurmScripts, IdentifyMergeIndexesVerifiedOutputsAndNamesMissingOnes) {
  const fs::path root = testing::temp_dir();
  const std::vector<fs::path> files = {root / "a.txt", root / "b.txt"};
  write_file_atomic(files[0], "1 1 0 0\n");
  write_file_atomic(files[1], "2 1 0 0\n");
  cluster::SlurmOptions o;
  o.pdm = fake_pdm(root);
  const fs::path out = root / "out";
  cluster::slurm_identify(files, out, o);
  auto fake_output = [&](const std::string& name, const fs::path& input) {
    write_file_atomic(out / name / "pedestrians.csv",
                      "# source=x sha256=" + sha256_file(input) + "\nid,d\n1,0.5\n2,0.1\n");
    write_file_atomic(out / name / "frames.csv", "frame\n");
    write_file_atomic(out / name / "tracks.png", "png");
  };
  fake_output("a", files[0]);
  const std::string missing = error_of([&] { cluster::merge_identify(out); });
  EXPECT_NE(
      missing.find(
          "1 of 2 outputs missing or stale: b/ lacks pedestrians.csv, frames.csv, tracks.png"),
      std::string::npos)
      << missing;
  fake_output("b", files[0]);  // made from the wrong input
  EXPECT_NE(
      error_of([&] { cluster::merge_identify(out); }).find("b/pedestrians.csv was not made from"),
      std::string::npos);
  EXPECT_FALSE(fs::exists(out / "index.csv"));
  fake_output("b", files[1]);
  const auto s = cluster::merge_identify(out);
  EXPECT_EQ(s.outputs, 2U);
  EXPECT_EQ(s.pedestrians, 4U);
  const std::string index = read_file(out / "index.csv");
  EXPECT_EQ(index.substr(0, index.find('\n')),
            "name,input,input_sha256,pedestrians,pedestrians_csv_sha256,frames_csv_sha256");
  EXPECT_NE(index.find("\nb," + fs::canonical(files[1]).string() + "," + sha256_file(files[1]) +
                       ",2," + sha256_file(out / "b" / "pedestrians.csv") + ","),
            std::string::npos)
      << index;
}

}  // namespace
}  // namespace pdm
