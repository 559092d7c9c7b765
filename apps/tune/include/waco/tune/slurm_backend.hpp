#pragma once
// SlurmBackend: each RunBatch is one `sbatch --array=0-(N-1) --parsable` job on
// a Slurm cluster; array task i runs spec i (`waco run ...` in the spec's own
// out_dir). Failed runs that left no results.json (a crash, a signal, a node
// that lost the file system) and lost tasks (no exit marker after the job left
// the queue) are submitted again, as one array of just those indices, up to
// `retries` times. A run that exited non-zero with its results.json (the
// scenario failed its own checks) is a result, not retried: every run is
// deterministic, it would fail the same way.
//
// Exchange is through files only, so nothing assumes shared memory or a
// particular node: under `work_dir` (which, with every out_dir and the waco
// binary, must be on a file system the compute nodes share) each batch gets a
// folder batch-NNNN holding
//   run.sh                 the array task script (written once per batch)
//   spec_<i>.args          task i's `waco run` command line (RunCommand), one argument per line
//   task_<i>.<job>.out/err task i's stdout and stderr in job <job>
//   exit_<i>.<job>         written by the task last: "<exit code> <wall s> <host> <start, Unix s>"
// Markers carry the job id, so a straggler of an earlier attempt never counts
// for a later one. Waiting uses `squeue -h -j JOB` and the markers (no
// accounting: sacct is not needed), polled every `poll_s`; the whole
// RunBatch (every attempt) ends within `batch_timeout_s`: then the job is
// cancelled and what did not report is kLost.
//
// Threads: one thread calls RunBatch (and gets `progress` on it).
#include <string>
#include <vector>

#include "waco/tune/backend.hpp"
#include "waco/tune/tuning.hpp"

namespace waco::tune {

struct SlurmParams {
  std::string waco_binary;               // absolute path of `waco`, the same on every node (shared FS)
  std::string work_dir;                  // absolute; batch folders go here (shared FS)
  std::string partition;                 // sbatch --partition; empty: the cluster's default
  std::string time_limit = "00:30:00";   // sbatch --time per array task ([D-]HH:MM:SS or minutes)
  int cpus_per_task = 1;                 // sbatch --cpus-per-task (a waco run is single-threaded)
  int max_parallel = 0;                  // array throttle (--array=...%K); 0: as many as the cluster gives
  std::string job_name = "waco-tune";    // sbatch --job-name
  std::vector<std::string> sbatch_options;  // more sbatch options, each one argument ("--account=abc", "--qos=low")
  int retries = 2;                       // extra attempts for crashed or lost tasks
  double poll_s = 1.0;                   // squeue and marker polling period
  double batch_timeout_s = 6.0 * 3600;   // whole RunBatch, every attempt included
  // A marker written on a compute node may show on the submit host only after
  // the shared file system's attribute cache expires (NFS: up to 60 s): how
  // long to keep looking after the job left the queue before calling a task lost.
  double marker_grace_s = 10.0;
  double command_timeout_s = 60.0;       // one sbatch / squeue / scancel call

  // Throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

class SlurmBackend : public Backend {
 public:
  // Validates `params`; throws std::invalid_argument when waco_binary is not an
  // executable file or work_dir cannot be created.
  explicit SlurmBackend(const SlurmParams& params);
  // Throws std::invalid_argument for a bad spec (relative path, duplicate key or
  // out_dir, a newline in an argument), std::runtime_error when sbatch fails
  // (with its message). Runs that do not finish in time come back kLost.
  std::vector<RunOutcome> RunBatch(const std::vector<RunSpec>& specs,
                                   const std::function<void(const BatchProgress&)>& progress) override;
  const char* Name() const override { return "slurm"; }

  // The last job id that RunBatch submitted (0 before the first); for tests and logs.
  long last_job_id() const { return last_job_id_; }

 private:
  SlurmParams params_;
  long last_job_id_ = 0;
};

// The tuning file's `backend.slurm` options with the paths only the command knows.
SlurmParams MakeSlurmParams(const SlurmOptions& options, const std::string& waco_binary, const std::string& work_dir);

}  // namespace waco::tune
