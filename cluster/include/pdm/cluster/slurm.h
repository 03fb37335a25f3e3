#pragma once
// Slurm job arrays for the two batch workloads of pdmkit (docs/cluster.md): building a stimulus
// set shard by shard (`pdm stimuli build --shard K/N`, then `pdm stimuli merge`) and identifying
// dominance over many trajectory files (`pdm identify`, then an index of the outputs). pdmkit
// writes the sbatch scripts and optionally submits them; Slurm does the scheduling.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pdm::cluster {

/// Resources and submission settings of the generated jobs. Empty strings leave the choice to
/// the cluster's defaults (no #SBATCH line is written).
struct SlurmOptions {
  int tasks = 4;          ///< array tasks (stimulus shards or trajectory-file groups), 1..1000
  std::string partition;  ///< e.g. "short" or "a,b"; empty: the default partition
  std::string time;       ///< per-task limit in Slurm syntax: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S
  int cpus = 1;           ///< CPUs per array task, 1..1024 (stimuli: also `--jobs`)
  std::string mem;        ///< memory per task: an integer with optional K/M/G/T suffix (MiB)
  std::filesystem::path pdm;           ///< the pdm binary every task runs (made absolute)
  std::vector<std::string> task_args;  ///< appended to every task's pdm command, shell-quoted
  bool submit = false;                 ///< run `sbatch --parsable` on both scripts
};

/// What was written (and submitted).
struct SlurmJobs {
  std::filesystem::path array_script;       ///< <dir>/slurm/<kind>-array.sh
  std::filesystem::path merge_script;       ///< <dir>/slurm/<kind>-merge.sh
  std::filesystem::path log_dir;            ///< <dir>/slurm/logs (Slurm does not create it)
  int tasks = 0;                            ///< array tasks 1..tasks
  std::optional<std::string> array_job_id;  ///< set when submitted
  std::optional<std::string> merge_job_id;  ///< set when submitted (afterok on the array)
};

/// The extra arguments every task's pdm command gets, from one string split at spaces (the
/// --args value). Throws InputError naming --args when it holds quotes (no shell parsing).
std::vector<std::string> split_task_args(const std::string& text);

/// The running program (/proc/self/exe): the pdm the tasks run unless another is named.
std::filesystem::path current_executable();

/// A stimulus set on the cluster: array task K (1..tasks) runs
/// `pdm stimuli build SET --shard K/tasks --jobs cpus ARGS`; the merge job (afterok on the whole
/// array) runs `pdm stimuli merge SET` (verifies every video's hash) and `pdm stimuli analyse`.
/// Validates everything before writing; writes only SET/slurm/. Throws InputError (bad options,
/// no manifest, sbatch absent with submit) or RuntimeError (sbatch failed, with its stderr).
SlurmJobs slurm_stimuli(const std::filesystem::path& set_dir, const SlurmOptions& options,
                        const std::optional<std::filesystem::path>& scenario_dir = std::nullopt);

/// `pdm identify` over trajectory files: file i (0-based, input order) goes to array task
/// i % tasks + 1 and writes OUT/<name>/ (name: the file's stem; `<parent>_<stem>` when stems
/// collide); the merge job runs `pdm cluster merge-identify OUT`. tasks is capped at the number of
/// files. The file list is recorded in OUT/slurm/identify-inputs.tsv. Same errors as above.
SlurmJobs slurm_identify(const std::vector<std::filesystem::path>& files,
                         const std::filesystem::path& out_dir, const SlurmOptions& options);

/// The output folder name of each trajectory file (same order), as slurm_identify assigns them.
/// Throws InputError when two files would share a folder.
std::vector<std::string> identify_output_names(const std::vector<std::filesystem::path>& files);

struct IdentifyIndexSummary {
  std::size_t outputs = 0;      ///< trajectory files indexed
  std::size_t pedestrians = 0;  ///< rows of all pedestrians.csv together
  std::filesystem::path index;  ///< OUT/index.csv
};

/// The identify merge: checks that every file of OUT/slurm/identify-inputs.tsv has its
/// OUT/<name>/pedestrians.csv, frames.csv and tracks.png, that pedestrians.csv was made from that
/// input (its provenance holds the input's SHA-256), and writes OUT/index.csv atomically
/// (`name,input,input_sha256,pedestrians,pedestrians_csv_sha256,frames_csv_sha256`). Throws
/// InputError listing what is missing or stale.
IdentifyIndexSummary merge_identify(const std::filesystem::path& out_dir);

/// Checks a Slurm time limit (see SlurmOptions::time); throws InputError naming --time.
void check_slurm_time(const std::string& time);
/// Checks a memory request (see SlurmOptions::mem); throws InputError naming --mem.
void check_slurm_mem(const std::string& mem);

/// `program` found in the folders of $PATH (executable regular file), or nothing.
std::optional<std::filesystem::path> find_on_path(const std::string& program);

/// `text` single-quoted for bash (safe for any bytes except NUL).
std::string shell_quote(const std::string& text);

}  // namespace pdm::cluster
