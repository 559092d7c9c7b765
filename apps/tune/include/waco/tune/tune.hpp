#pragma once
// `waco tune`: the optimizer over batches of runs (docs/tuning.md).
//
// NLopt searches the normalized box [0, 1]^n (space.hpp) for the lowest
// objective (objective.hpp); every evaluation is one batch (every scenario of
// the tuning file x every batch seed) run by a Backend. Seeds are fixed and the
// algorithms deterministic (the global ones draw from optimizer.seed), so the
// same tuning gives the same result. Every run and candidate goes to the store
// (store.hpp) as it ends; with `resume` a stored run is never started again.
// After the search the initial values, each baseline and the best values run on
// the validation seeds.
//
// Writes into out_dir: tuning.sqlite, runs/<key>/ (one folder per run),
// best.override.yaml (override_file.hpp) and report.html (report.hpp).
// Progress goes to stderr: evaluation, runs done / total, failed, best so far,
// time left.
//
// Threads: the calling thread only.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "waco/tune/backend.hpp"
#include "waco/tune/tuning.hpp"

namespace waco::tune {

enum class BackendKind { kLocal, kSlurm };
constexpr std::array<std::pair<BackendKind, const char*>, 2> EnumValues(BackendKind) {
  return {{{BackendKind::kLocal, "local"}, {BackendKind::kSlurm, "slurm"}}};
}

struct TuneOptions {
  std::string tuning_path, out_dir;
  BackendKind backend = BackendKind::kLocal;
  std::optional<int> workers;     // replaces backend.workers of the tuning file
  // Replace backend.slurm.partition / time_limit; sbatch_options are appended.
  std::optional<std::string> slurm_partition, slurm_time_limit;
  std::vector<std::string> slurm_sbatch_options;
  bool resume = false;
  bool progress = true;           // progress lines on stderr
  std::string waco_exe;           // the `waco` the runs use; "" = this executable
  Backend* backend_instance = nullptr;   // tests: run through this one instead of `backend`
};

struct TuneResult {
  double best_objective = 0.0, initial_objective = 0.0;
  int evaluations = 0, best_evaluation = 0;
  std::vector<double> best_values;                 // real values, in the tuning file's order
  std::size_t runs = 0;                            // distinct runs this tuning used
  std::size_t runs_executed = 0;                   // started by this invocation (0 on a full resume)
  std::size_t runs_failed = 0;                     // runs with a hard failure
  std::optional<double> validation_initial, validation_best;   // objectives on the validation seeds
  std::vector<std::pair<std::string, double>> validation_baselines;   // each baseline's, in the file's order
  // initial, baselines, best: objective, runs, failed runs, values, each term's mean figure
  nlohmann::json validation_table = nlohmann::json::array();
  std::string stop_reason;                         // NLopt's
  nlohmann::json ToJson(const TuningFile& t) const;
};

TuneResult RunTuning(const TuneOptions& options);

// The backend `kind` with the tuning file's options (and the command line's workers).
std::unique_ptr<Backend> MakeBackend(BackendKind kind, const TuningFile& t, const TuneOptions& options);

// `waco bench tune`: the same batch of short runs through the local backend with
// 1 and 2 workers; runs per minute and the speed-up. With SLURM_CONF set, the
// same batch through the Slurm backend too ("slurm": its overhead per run).
nlohmann::json BenchTune(const std::string& waco_exe, int runs);

}  // namespace waco::tune
