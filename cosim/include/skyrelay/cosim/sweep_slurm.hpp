#pragma once
// Sweeps on a Slurm cluster: a job array of shards plus a merge job that runs after them.
//
//   DIR/slurm/sweep.sbatch    the array: task t runs `skyrelay sweep FILE --out DIR
//                             --shard t/N --jobs $SLURM_CPUS_PER_TASK` (+ --mc, --fly, --set)
//   DIR/slurm/merge.sbatch    `skyrelay sweep merge DIR`, submitted --dependency=afterok on
//                             the array (and on tasks of an earlier array still queued)
//   DIR/slurm/submissions.txt every submission: "array ID tasks N shards 0-3" / "merge ID"
//   DIR/slurm/task-<array>_<t>.out, merge-<id>.out   the jobs' output
//
// Submitting again resubmits only the shards with unfinished instances that are not still
// pending or running, and replaces a merge job still waiting: this resumes a sweep after a
// time limit, a node failure or a cancelled task. The array never exceeds the cluster's
// MaxArraySize (from `scontrol show config`, 1001 when it cannot be read: Slurm's default).

#include <filesystem>
#include <string>
#include <vector>

#include "skyrelay/cosim/sweep.hpp"

namespace skyrelay::cosim {

struct SlurmOptions {
  int tasks = 0;          ///< array size N; 0: the last submission's, else min(instances, 100)
  int cpus_per_task = 1;  ///< each task's worker threads
  std::string time;       ///< per task, [D-]HH:MM:SS; empty: the partition's default
  std::string partition, account;      ///< empty: the cluster's default
  bool dry_run = false;                ///< write the scripts, contact no Slurm command
  std::filesystem::path skyrelay_exe;  ///< the binary the jobs run (made absolute)
  std::filesystem::path sweep_file;    ///< the sweep file as given: sweep.h5 records it so
  std::filesystem::path working_dir;   ///< the jobs' --chdir (relative paths resolve here)
};

struct SlurmSubmission {
  std::filesystem::path sweep_script, merge_script;
  int tasks = 0;           ///< N
  int max_array_size = 0;  ///< the cluster's MaxArraySize
  bool max_array_size_read = false;
  std::vector<int> submitted;              ///< shards submitted now
  std::vector<int> queued;                 ///< shards of an earlier array still pending or running
  std::vector<int> unfinished;             ///< shards with instances not in any journal
  std::string array_job_id, merge_job_id;  ///< empty if not submitted (or dry run)
  std::vector<std::string> cancelled;      ///< earlier merge jobs replaced
  bool nothing_to_do = false;              ///< every shard done and sweep.h5 complete
  std::vector<std::string> notes;          ///< what the user should know (clamped N, ...)
};

/// Writes the scripts and (unless dry_run) submits what is unfinished. Throws SweepError for
/// bad options (exit 2 at the CLI) and std::runtime_error when a Slurm command fails.
SlurmSubmission submit_slurm(const SweepSpec& spec, const std::filesystem::path& out_dir,
                             const SlurmOptions& options);

/// "0-3,7,9-10": a Slurm --array list of sorted task ids.
std::string slurm_array_list(const std::vector<int>& ids);

/// The task count N of the folder's last array submission, 0 if none.
int last_slurm_task_count(const std::filesystem::path& out_dir);

}  // namespace skyrelay::cosim
