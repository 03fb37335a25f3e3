// `pdm cluster slurm stimuli SET`, `pdm cluster slurm identify FILES... -o OUT` and
// `pdm cluster merge-identify OUT`: Slurm job arrays for stimulus sets and identify batches
// (docs/cluster.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "options.h"
#include "pdm/cluster/slurm.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct SlurmArgs {
  cluster::SlurmOptions options;
  std::string pdm;
  std::string args;
};

void add_slurm_options(CLI::App& cmd, SlurmArgs& a, const std::string& task_verb,
                       const std::string& example) {
  cmd.add_option("--tasks", a.options.tasks, "array tasks (shards / groups of files)")
      ->capture_default_str();
  cmd.add_option("--partition", a.options.partition, "Slurm partition(s); default: the cluster's");
  cmd.add_option("--time", a.options.time,
                 "time limit per task (Slurm syntax: 30, 2:00:00, 1-12); default: partition's");
  cmd.add_option("--cpus", a.options.cpus, "CPUs per task (also the task's --jobs / --threads)")
      ->capture_default_str();
  cmd.add_option("--mem", a.options.mem, "memory per task, e.g. 4G; default: the cluster's");
  cmd.add_option("--pdm", a.pdm,
                 "pdm binary the tasks run (must exist on the compute nodes); default: this one");
  cmd.add_option("--args", a.args,
                 "extra arguments for every `pdm " + task_verb +
                     "`, split at spaces; write --args=\"" + example + "\"");
  cmd.add_flag("--submit", a.options.submit, "submit with sbatch and print the job ids");
}

cluster::SlurmOptions resolved(const SlurmArgs& a) {
  cluster::SlurmOptions o = a.options;
  o.pdm = a.pdm.empty() ? cluster::current_executable() : std::filesystem::path(a.pdm);
  o.task_args = cluster::split_task_args(a.args);
  return o;
}

void print_jobs(const cluster::SlurmJobs& jobs) {
  std::printf("wrote %s (array tasks 1-%d) and %s\n", jobs.array_script.c_str(), jobs.tasks,
              jobs.merge_script.filename().c_str());
  if (jobs.array_job_id)
    std::printf("submitted array job %s (tasks 1-%d) and merge job %s (afterok:%s)\n",
                jobs.array_job_id->c_str(), jobs.tasks, jobs.merge_job_id->c_str(),
                jobs.array_job_id->c_str());
  else
    std::printf("submit with: sbatch %s, then sbatch --dependency=afterok:<id> %s\n",
                jobs.array_script.c_str(), jobs.merge_script.c_str());
}

struct StimuliArgs {
  SlurmArgs slurm;
  std::string set;
  std::string scenario_dir;
};

void run_stimuli(const StimuliArgs& s) {
  std::optional<std::filesystem::path> scen;
  if (!s.scenario_dir.empty()) scen = s.scenario_dir;
  print_jobs(cluster::slurm_stimuli(s.set, resolved(s.slurm), scen));
}

void register_slurm_stimuli(CLI::App& slurm) {
  auto [stimuli, s] = add_verb<StimuliArgs>(slurm, "stimuli", run_stimuli);
  add_set_argument(stimuli, s.set);
  stimuli->add_option("--scenario-dir", s.scenario_dir,
                      "scenario files for build and analyse (default: the embedded ones)");
  add_slurm_options(*stimuli, s.slurm, "stimuli build", "--size 480x270 --set duration=5");
}

struct IdentifyArgs {
  SlurmArgs slurm;
  std::vector<std::string> files;
  std::string out;
};

void run_identify(const IdentifyArgs& i) {
  cluster::SlurmOptions o = resolved(i.slurm);
  if (o.tasks == 0) o.tasks = static_cast<int>(std::min<std::size_t>(i.files.size(), 1000));
  std::vector<std::filesystem::path> files(i.files.begin(), i.files.end());
  print_jobs(cluster::slurm_identify(files, i.out, o));
}

void register_slurm_identify(CLI::App& slurm) {
  auto [identify, i] = add_verb<IdentifyArgs>(slurm, "identify", run_identify);
  identify->add_option("FILES", i.files, "trajectory files")->required();
  identify->add_option("-o,--out", i.out, "output folder")->required();
  i.slurm.options.tasks = 0;
  add_slurm_options(*identify, i.slurm, "identify", "--format xy4 --dt 0.4");
  identify->get_option("--tasks")->description("array tasks (default: one per file)");
}

void run_merge_identify(const std::string& merge_out) {
  const auto m = cluster::merge_identify(merge_out);
  std::printf("indexed %zu outputs (%zu pedestrians) in %s\n", m.outputs, m.pedestrians,
              m.index.c_str());
}

void register_merge_identify(CLI::App& cluster) {
  auto [merge, merge_out] = add_verb<std::string>(cluster, "merge-identify", run_merge_identify);
  merge->add_option("out", merge_out, "the batch's output folder")->required();
}

}  // namespace

void register_cluster(CLI::App& app) {
  CLI::App& cluster = noun(app, "cluster");
  CLI::App& slurm = noun(cluster, "slurm");
  register_slurm_stimuli(slurm);
  register_slurm_identify(slurm);
  register_merge_identify(cluster);
}

}  // namespace pdm::cli
