#pragma once
// The local backend: a pool of `waco run` child processes on this machine, at
// most `workers` at once, each in its own output directory (its stdout and
// stderr beside it, in out_dir + ".log": `waco run` makes out_dir itself). A run still going after `run_timeout_s` (wall
// clock) is killed and reported lost; a run that exits is ok when its exit code
// is 0 and its results.json parses, failed otherwise. Children die with the
// tuning (PR_SET_PDEATHSIG), so a killed tuning leaves no run behind.
//
// Threads: RunBatch blocks the calling thread, which also calls `progress`.

#include <chrono>
#include <string>

#include "waco/tune/backend.hpp"

namespace waco::tune {

struct LocalBackendParams {
  std::string waco_exe;          // absolute path of the `waco` binary
  int workers = 0;               // 0: the number of cores
  double run_timeout_s = 1800.0;
  double poll_s = 0.02;          // how often ended children are collected
  void Validate() const;
};

class LocalBackend : public Backend {
 public:
  explicit LocalBackend(const LocalBackendParams& params);
  std::vector<RunOutcome> RunBatch(const std::vector<RunSpec>& specs,
                                   const std::function<void(const BatchProgress&)>& progress) override;
  const char* Name() const override { return "local"; }
  int workers() const { return workers_; }

 private:
  struct Running {
    std::size_t index;
    int pid;
    std::chrono::steady_clock::time_point started;
  };
  void Pool(const std::vector<RunSpec>& specs, const std::function<void(const BatchProgress&)>& progress,
            std::vector<RunOutcome>& out, std::vector<Running>& running);
  LocalBackendParams params_;
  int workers_ = 1;
};

// Where the local backend puts a run's stdout and stderr.
std::string RunLogPath(const RunSpec& spec);

// Every tuning run records no run.mcap: this override comes before the spec's
// own, so a batch can set record.mcap=true again to keep the logs.
inline constexpr const char* kNoLogOverride = "record.mcap=false";
// The `waco run` command line of a spec (shared by the backends).
std::vector<std::string> RunCommand(const std::string& waco_exe, const RunSpec& spec);

}  // namespace waco::tune
