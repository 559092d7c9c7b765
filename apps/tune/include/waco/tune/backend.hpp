#pragma once
// Where a tuning's runs execute: a batch of independent `waco run` processes,
// each in its own output directory, on this machine (LocalBackend: a pool of
// worker processes) or on a Slurm cluster (SlurmBackend: one `sbatch --array`
// job per batch). A backend runs what it is given and reports what happened to
// each run; it knows nothing of parameters or objectives (tuning.hpp).
//
// Threads: RunBatch is called from one thread; `progress` is called from that
// same thread, after every run that ends.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace waco::tune {

// One `waco run <scenario> --seed <seed> --set <override>... --out <out_dir>
// --no-render --quiet`.
struct RunSpec {
  std::string key;                     // unique within a batch (the store's run key)
  std::string scenario;                // absolute path of the scenario file
  std::uint64_t seed = 0;
  std::vector<std::string> overrides;  // dotted.key=value, in order
  std::string out_dir;                 // absolute; the backend creates it or replaces a previous attempt
};

enum class RunState { kOk, kFailed, kLost };
// kOk: the process exited 0 and left a readable results.json.
// kFailed: it exited non-zero or crashed (results.json may still exist: a run
// whose scenario failed its checks exits non-zero but has figures).
// kLost: it never reported (a Slurm array task that vanished, a timeout), after
// every retry.
struct RunOutcome {
  std::string key;
  RunState state = RunState::kLost;
  int exit_code = -1;          // the process's exit status; -1 when unknown
  std::string results_path;    // out_dir/results.json when it exists, else empty
  std::string error;           // what went wrong, for the store and the report
  double wall_s = 0.0;         // the run's own wall time, as the backend measured it
  int attempts = 0;            // 1 + retries
};

struct BatchProgress {
  std::size_t done = 0, failed = 0, total = 0;
  // The run that just ended, when the backend reports it (the store then keeps
  // it at once, so a tuning killed mid-batch loses no finished run); else null.
  const RunOutcome* ended = nullptr;
};

class Backend {
 public:
  virtual ~Backend() = default;
  // Runs every spec (in any order, concurrently as the backend allows) and
  // returns one outcome per spec, in the order of `specs`.
  virtual std::vector<RunOutcome> RunBatch(const std::vector<RunSpec>& specs,
                                           const std::function<void(const BatchProgress&)>& progress) = 0;
  virtual const char* Name() const = 0;
};

}  // namespace waco::tune
