#include "pdm/cluster/slurm.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <initializer_list>
#include <map>
#include <sstream>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "process.h"

namespace pdm::cluster {
namespace fs = std::filesystem;
namespace {

// Slurm's default MaxArraySize is 1001 (task ids 0..1000); ours run 1..tasks.
constexpr int kMaxTasks = 1000;
constexpr const char* kNoSbatch =
    "sbatch not found on PATH: install Slurm's client tools or run the script on a login node";

bool all_digits(std::string_view s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Paths go into #SBATCH lines, which Slurm splits at spaces and expands % in, and into the
// scripts; keep them to characters that need no quoting anywhere.
std::string sbatch_safe_path(const fs::path& path, const std::string& field) {
  const std::string s = path.string();
  for (const char c : s)
    if (std::isspace(static_cast<unsigned char>(c)) ||
        std::string_view("'\"%\\$`;&|<>*?").find(c) != std::string_view::npos)
      throw InputError("", 0, field,
                       "cluster scripts need a path without spaces, quotes or any of %\\$`;&|<>*?, "
                       "got '" +
                           s + "'");
  return s;
}

fs::path absolute_clean(const fs::path& p) {
  return fs::weakly_canonical(fs::absolute(p));
}

void check_options(const SlurmOptions& o) {
  if (o.tasks < 1 || o.tasks > kMaxTasks)
    throw InputError(
        "", 0, "--tasks",
        "expected 1.." + std::to_string(kMaxTasks) + ", got " + std::to_string(o.tasks));
  if (o.cpus < 1 || o.cpus > 1024)
    throw InputError("", 0, "--cpus", "expected 1..1024, got " + std::to_string(o.cpus));
  if (!o.partition.empty()) {
    for (auto part : split(o.partition, ','))
      if (part.empty() || !std::all_of(part.begin(), part.end(), [](unsigned char c) {
            return std::isalnum(c) || c == '_' || c == '-' || c == '.';
          }))
        throw InputError("", 0, "--partition",
                         "expected partition names (letters, digits, _ - .) separated by commas, "
                         "got '" +
                             o.partition + "'");
  }
  if (!o.time.empty()) check_slurm_time(o.time);
  if (!o.mem.empty()) check_slurm_mem(o.mem);
  for (const auto& a : o.task_args)
    if (a.find('\0') != std::string::npos || a.find('\n') != std::string::npos)
      throw InputError("", 0, "--args", "arguments may not hold newlines");
}

fs::path checked_pdm(const fs::path& pdm) {
  if (pdm.empty()) throw InputError("", 0, "--pdm", "no pdm binary given");
  const fs::path abs = absolute_clean(pdm);
  if (!fs::is_regular_file(abs) || ::access(abs.c_str(), X_OK) != 0)
    throw InputError("", 0, "--pdm", "not an executable file: " + abs.string());
  return fs::path(sbatch_safe_path(abs, "--pdm"));
}

std::string sbatch_header(const SlurmOptions& o, const std::string& job_name, int cpus,
                          const std::string& output) {
  std::ostringstream s;
  s << "#SBATCH --job-name=" << job_name << "\n";
  s << "#SBATCH --cpus-per-task=" << cpus << "\n";
  s << "#SBATCH --output=" << output << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  if (!o.mem.empty()) s << "#SBATCH --mem=" << o.mem << "\n";
  return s.str();
}

std::string quoted_args(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) {
    s += ' ';
    s += shell_quote(a);
  }
  return s;
}

void write_script(const fs::path& path, const std::string& text) {
  write_file_atomic(path, text);
  std::error_code ec;
  fs::permissions(path,
                  fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                      fs::perms::others_read | fs::perms::others_exec,
                  ec);
  if (ec) throw RuntimeError(path.string() + ": cannot make it executable: " + ec.message());
}

fs::path sbatch_or_throw() {
  const auto sbatch = find_on_path("sbatch");
  if (!sbatch) throw InputError(kNoSbatch);
  return *sbatch;
}

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return std::string(trim(text));
}

// `sbatch --parsable` prints "<id>" or "<id>;<cluster>".
std::string submit(const fs::path& sbatch, std::vector<std::string> args) {
  std::string cmd = "sbatch";
  for (const auto& a : args) {
    cmd += ' ';
    cmd += a;
  }
  args.insert(args.begin(), "--parsable");
  const auto r = detail::run_process(sbatch, args);
  if (r.exit_code != 0)
    throw RuntimeError(cmd + " failed (exit " + std::to_string(r.exit_code) +
                       "): " + (trim(r.err).empty() ? std::string("no message") : one_line(r.err)));
  const std::string out(trim(r.out));
  const std::string id = out.substr(0, out.find(';'));
  if (!all_digits(id))
    throw RuntimeError(cmd + ": expected a job id from --parsable, got '" + one_line(r.out) + "'");
  return id;
}

void submit_both(SlurmJobs& jobs, const fs::path& sbatch) {
  jobs.array_job_id = submit(sbatch, {jobs.array_script.string()});
  try {
    jobs.merge_job_id =
        submit(sbatch, {"--dependency=afterok:" + *jobs.array_job_id, jobs.merge_script.string()});
  } catch (const RuntimeError& e) {
    // The array runs anyway; say so, so that nobody submits it twice.
    throw RuntimeError(std::string(e.what()) + " (array job " + *jobs.array_job_id +
                       " was submitted; submit the merge by hand once it is fixed)");
  }
}

std::string script_preamble(const std::string& what) {
  return "#!/bin/bash\n# Written by pdm " + std::string(version()) + " (`pdm cluster slurm " +
         what + "`, docs/cluster.md).\n";
}

// The job's paths under `dir`/slurm/ for `kind` (stimuli or identify).
SlurmJobs job_paths(const fs::path& dir, const std::string& kind, int tasks) {
  SlurmJobs jobs;
  jobs.tasks = tasks;
  const fs::path slurm = dir / "slurm";
  jobs.array_script = slurm / (kind + "-array.sh");
  jobs.merge_script = slurm / (kind + "-merge.sh");
  jobs.log_dir = slurm / "logs";
  return jobs;
}

// An array script's lines from the resubmit hint to the check of the task number: the array
// 1..tasks, the #SBATCH header, `<count_var>=<tasks>` and k = the array task (1..tasks).
std::string array_task_header(const SlurmJobs& jobs, const SlurmOptions& o, const std::string& kind,
                              const std::string& count_var) {
  const std::string n = std::to_string(jobs.tasks);
  std::ostringstream a;
  a << "#   sbatch --array=K " << jobs.array_script.string() << "\n"
    << "#   sbatch --dependency=afterok:<that job id> " << jobs.merge_script.string() << "\n"
    << "#SBATCH --array=1-" << n << "\n"
    << sbatch_header(o, "pdm-" + kind, o.cpus, jobs.log_dir.string() + "/" + kind + "-%A_%a.out")
    << "set -euo pipefail\n"
    << count_var << "=" << n << "\n"
    << "k=${SLURM_ARRAY_TASK_ID:?submit this script with sbatch: it is a job array}\n"
    << "if [ \"$k\" -lt 1 ] || [ \"$k\" -gt \"$" << count_var << "\" ]; then\n"
    << "  echo \"array task $k is outside 1..$" << count_var << "\" >&2\n"
    << "  exit 2\n"
    << "fi\n";
  return a.str();
}

// A merge script's #SBATCH header (one CPU, killed when the array fails) and shell options.
std::string merge_header(const SlurmJobs& jobs, const SlurmOptions& o, const std::string& kind) {
  return sbatch_header(o, "pdm-" + kind + "-merge", 1,
                       jobs.log_dir.string() + "/" + kind + "-merge-%j.out") +
         "#SBATCH --kill-on-invalid-dep=yes\n"
         "set -euo pipefail\n";
}

// Arguments the cluster script sets itself may not come through --args.
void refuse_task_args(const SlurmOptions& o, std::initializer_list<std::string_view> flags,
                      std::initializer_list<std::string_view> prefixes, const std::string& why) {
  for (const auto& a : o.task_args) {
    const bool flag = std::find(flags.begin(), flags.end(), a) != flags.end();
    const bool prefixed = std::any_of(prefixes.begin(), prefixes.end(),
                                      [&a](std::string_view p) { return a.rfind(p, 0) == 0; });
    if (flag || prefixed)
      throw InputError("", 0, "--args", "'" + a + "' is set by the cluster script (" + why + ")");
  }
}

// Writes the log folder and both scripts, then submits them when `sbatch` is set.
void write_jobs(SlurmJobs& jobs, const std::string& array_text, const std::string& merge_text,
                const std::optional<fs::path>& sbatch) {
  fs::create_directories(jobs.log_dir);
  write_script(jobs.array_script, array_text);
  write_script(jobs.merge_script, merge_text);
  if (sbatch) submit_both(jobs, *sbatch);
}

}  // namespace

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (const char c : text) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

std::optional<fs::path> find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  for (auto dir : split(path, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(std::string(dir)) / program;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
  }
  return std::nullopt;
}

void check_slurm_time(const std::string& time) {
  const auto bad = [&] {
    return InputError("", 0, "--time",
                      "expected a Slurm time limit (minutes, M:S, H:M:S, D-H, D-H:M or D-H:M:S, "
                      "e.g. 30 or 2:00:00), got '" +
                          time + "'");
  };
  if (time == "UNLIMITED" || time == "INFINITE") return;
  std::string_view rest = time;
  bool days = false;
  if (const auto dash = rest.find('-'); dash != std::string_view::npos) {
    if (!all_digits(rest.substr(0, dash))) throw bad();
    rest = rest.substr(dash + 1);
    days = true;
  }
  const auto fields = split(rest, ':');
  if (fields.size() > 3) throw bad();
  for (auto f : fields)
    if (!all_digits(f) || f.size() > 6) throw bad();
  // Without days the fields are M, M:S or H:M:S; seconds and minutes after hours stay below 60.
  if (fields.size() >= 2 && std::stoi(std::string(fields.back())) >= 60) throw bad();
  if (fields.size() == 3 && std::stoi(std::string(fields[1])) >= 60) throw bad();
  if (days && fields.size() >= 2 && std::stoi(std::string(fields[1])) >= 60) throw bad();
  if (days && std::stoi(std::string(fields[0])) >= 24) throw bad();
  const bool all_zero = std::all_of(fields.begin(), fields.end(), [](auto f) {
    return std::all_of(f.begin(), f.end(), [](char c) { return c == '0'; });
  });
  if (all_zero && !days) throw bad();
}

void check_slurm_mem(const std::string& mem) {
  std::string_view digits = mem;
  if (!digits.empty() && std::string_view("KMGTkmgt").find(digits.back()) != std::string_view::npos)
    digits.remove_suffix(1);
  if (!all_digits(digits) || digits.size() > 12)
    throw InputError("", 0, "--mem",
                     "expected an amount of memory per task: an integer with an optional K, M, G "
                     "or T suffix (default M), e.g. 4G, got '" +
                         mem + "'");
}

namespace {

// The stimulus set folder (with a manifest) as an sbatch-safe absolute path.
std::string checked_set_dir(const fs::path& set) {
  const std::string set_s = sbatch_safe_path(set, "set");
  if (!fs::is_regular_file(set / "manifest.json"))
    throw InputError(set_s + "/manifest.json", 0, "",
                     "no stimulus manifest (run `pdm stimuli design -o " + set_s + "` first)");
  return set_s;
}

std::string stimuli_array_script(const SlurmJobs& jobs, const SlurmOptions& o, const fs::path& pdm,
                                 const std::string& set_s, const std::string& scen_arg) {
  const std::string n = std::to_string(jobs.tasks);
  std::ostringstream a;
  a << script_preamble("stimuli") << "# Array task K (1.." << n << ") builds shard K/" << n
    << " of " << set_s << ".\n"
    << "# Shards are independent and idempotent; resubmit failed ones alone, then the merge:\n"
    << array_task_header(jobs, o, "stimuli", "shards")
    << "echo \"pdm stimuli build shard $k/$shards on $(hostname) (job ${SLURM_JOB_ID:-?})\"\n"
    << "exec " << shell_quote(pdm.string()) << " stimuli build " << shell_quote(set_s)
    << " --shard \"$k/$shards\" --jobs " << o.cpus << scen_arg << quoted_args(o.task_args) << "\n";
  return a.str();
}

std::string stimuli_merge_script(const SlurmJobs& jobs, const SlurmOptions& o, const fs::path& pdm,
                                 const std::string& set_s, const std::string& scen_arg) {
  std::ostringstream m;
  m << script_preamble("stimuli")
    << "# After every array task succeeded: verify each entry's video hash against the shard\n"
    << "# records and write the final manifest, then the analyses.\n"
    << merge_header(jobs, o, "stimuli") << shell_quote(pdm.string()) << " stimuli merge "
    << shell_quote(set_s) << "\n"
    << shell_quote(pdm.string()) << " stimuli analyse " << shell_quote(set_s) << scen_arg << "\n";
  return m.str();
}

}  // namespace

SlurmJobs slurm_stimuli(const fs::path& set_dir_in, const SlurmOptions& o,
                        const std::optional<fs::path>& scenario_dir) {
  check_options(o);
  refuse_task_args(o, {"--jobs", "-j", "--shard"}, {"--jobs=", "--shard="},
                   "--cpus gives --jobs, the array task gives --shard");
  const fs::path pdm = checked_pdm(o.pdm);
  const fs::path set = absolute_clean(set_dir_in);
  const std::string set_s = checked_set_dir(set);
  std::string scen_arg;
  if (scenario_dir) {
    const fs::path d = absolute_clean(*scenario_dir);
    if (!fs::is_directory(d))
      throw InputError("", 0, "--scenario-dir", "not a folder: " + d.string());
    scen_arg = " --scenario-dir " + shell_quote(sbatch_safe_path(d, "--scenario-dir"));
  }
  const std::optional<fs::path> sbatch = o.submit ? std::optional(sbatch_or_throw()) : std::nullopt;
  SlurmJobs jobs = job_paths(set, "stimuli", o.tasks);
  write_jobs(jobs, stimuli_array_script(jobs, o, pdm, set_s, scen_arg),
             stimuli_merge_script(jobs, o, pdm, set_s, scen_arg), sbatch);
  return jobs;
}

std::vector<std::string> identify_output_names(const std::vector<fs::path>& files) {
  std::map<std::string, int> stem_count;
  for (const auto& f : files)
    ++stem_count[f.stem().string()];
  std::vector<std::string> names;
  std::map<std::string, std::size_t> owner;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const fs::path abs = absolute_clean(files[i]);
    std::string name = abs.stem().string();
    if (stem_count[name] > 1) name = abs.parent_path().filename().string() + "_" + name;
    if (name.empty() || name == "slurm" || name == "." || name == "..")
      throw InputError("", 0, "FILES",
                       "cannot name an output folder after '" + files[i].string() + "'");
    if (const auto it = owner.find(name); it != owner.end())
      throw InputError("", 0, "FILES",
                       "'" + files[it->second].string() + "' and '" + files[i].string() +
                           "' would both write " + name + "/ (rename one)");
    owner[name] = i;
    names.push_back(name);
  }
  return names;
}

namespace {

std::string identify_array_script(const SlurmJobs& jobs, const SlurmOptions& o, const fs::path& pdm,
                                  const std::string& out_s, const std::vector<std::string>& inputs,
                                  const std::vector<std::string>& names) {
  const std::string n = std::to_string(jobs.tasks);
  std::ostringstream a;
  a << script_preamble("identify") << "# Array task K (1.." << n
    << ") identifies the files with index % " << n << " == K-1, each into " << out_s
    << "/<name>/.\n"
    << "# Resubmit failed tasks alone, then the merge:\n"
    << array_task_header(jobs, o, "identify", "tasks") << "inputs=(\n";
  for (const auto& in : inputs)
    a << "  " << shell_quote(in) << "\n";
  a << ")\nnames=(\n";
  for (const auto& name : names)
    a << "  " << shell_quote(name) << "\n";
  a << ")\n"
    << "for ((i = k - 1; i < ${#inputs[@]}; i += tasks)); do\n"
    << "  echo \"pdm identify ${inputs[i]} -> " << out_s << "/${names[i]}/\"\n"
    << "  " << shell_quote(pdm.string()) << " identify \"${inputs[i]}\" -o " << shell_quote(out_s)
    << "/\"${names[i]}\" --threads " << std::min(o.cpus, 256) << " --quiet"
    << quoted_args(o.task_args) << "\n"
    << "done\n";
  return a.str();
}

std::string identify_merge_script(const SlurmJobs& jobs, const SlurmOptions& o, const fs::path& pdm,
                                  const std::string& out_s) {
  std::ostringstream m;
  m << script_preamble("identify")
    << "# After every array task succeeded: check every output, write " << out_s << "/index.csv.\n"
    << merge_header(jobs, o, "identify") << shell_quote(pdm.string()) << " cluster merge-identify "
    << shell_quote(out_s) << "\n";
  return m.str();
}

}  // namespace

SlurmJobs slurm_identify(const std::vector<fs::path>& files, const fs::path& out_in,
                         const SlurmOptions& o) {
  check_options(o);
  refuse_task_args(o, {"-o", "--out", "--threads"}, {"--out=", "--threads="},
                   "-o OUT/<name>, --threads from --cpus");
  if (files.empty()) throw InputError("", 0, "FILES", "no trajectory files given");
  const fs::path pdm = checked_pdm(o.pdm);
  const fs::path out = absolute_clean(out_in);
  const std::string out_s = sbatch_safe_path(out, "--out");
  std::vector<std::string> inputs;
  for (const auto& f : files) {
    const fs::path abs = absolute_clean(f);
    if (!fs::is_regular_file(abs)) throw InputError(f.string(), 0, "", "no such trajectory file");
    inputs.push_back(sbatch_safe_path(abs, "FILES"));
  }
  const auto names = identify_output_names(files);
  const std::optional<fs::path> sbatch = o.submit ? std::optional(sbatch_or_throw()) : std::nullopt;
  SlurmJobs jobs =
      job_paths(out, "identify", std::min<int>(o.tasks, static_cast<int>(files.size())));
  std::ostringstream list;
  list << "# name\tinput (written by pdm cluster slurm identify)\n";
  for (std::size_t i = 0; i < inputs.size(); ++i)
    list << names[i] << "\t" << inputs[i] << "\n";
  fs::create_directories(jobs.log_dir);
  write_file_atomic(out / "slurm" / "identify-inputs.tsv", list.str());
  write_jobs(jobs, identify_array_script(jobs, o, pdm, out_s, inputs, names),
             identify_merge_script(jobs, o, pdm, out_s), sbatch);
  return jobs;
}

std::vector<std::string> split_task_args(const std::string& text) {
  std::vector<std::string> args;
  for (auto word : split_whitespace(text)) {
    if (word.find_first_of("'\"") != std::string_view::npos)
      throw InputError(
          "", 0, "--args",
          "arguments are split at spaces; quotes are not supported, got '" + text + "'");
    args.emplace_back(word);
  }
  return args;
}

fs::path current_executable() {
  return fs::read_symlink("/proc/self/exe");
}

}  // namespace pdm::cluster
