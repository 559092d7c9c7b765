#pragma once
// The evaluation store: DIR/tuning.sqlite, the only record of a tuning and the
// report's only source (docs/tuning.md, "The store").
//
//   meta(key, value)                    tuning file, its text, the command's options
//   candidates(phase, evaluation, ...)  normalized and real values (JSON arrays),
//                                       objective, runs, failed runs
//   runs(key, ...)                      scenario, seed, overrides, out_dir, state,
//                                       exit code, error, wall time, attempts,
//                                       failures, the figures the objective used,
//                                       value, results.json's path and whole text
//   candidate_runs(phase, evaluation, key)  which runs made a candidate's objective
//
// A run's key is a hash of scenario, seed and overrides (the candidate's values
// among them), so a resumed tuning finds every run it already has and starts
// none of them again. Every write is one transaction: a tuning killed at any
// point leaves a consistent store.
//
// Threads: one thread uses a Store.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "waco/tune/backend.hpp"

struct sqlite3;

namespace waco::tune {

// The spellings of a run's state in the store, the report and progress.
constexpr std::array<std::pair<RunState, const char*>, 3> EnumValues(RunState) {
  return {{{RunState::kOk, "ok"}, {RunState::kFailed, "failed"}, {RunState::kLost, "lost"}}};
}

// Phases of a tuning; the validation phases run the batch's scenarios on the validation seeds.
inline constexpr const char* kPhaseTune = "tune";
inline constexpr const char* kPhaseValidateInitial = "validate_initial";
inline constexpr const char* kPhaseValidateBest = "validate_best";
// A baseline's phase: this prefix and the baseline's name ("validate_baseline:hand_tuned").
inline constexpr const char* kPhaseValidateBaselinePrefix = "validate_baseline:";

struct StoredRun {
  RunSpec spec;
  RunOutcome outcome;
  std::vector<std::string> failures;   // Failure names (objective.hpp)
  nlohmann::json figures = nlohmann::json::object();   // term name -> number or null
  double value = 0.0;
  std::string results;                 // results.json's text; "" when the run left none
};

struct StoredCandidate {
  std::string phase;
  int evaluation = 0;                  // 1-based within the phase
  std::vector<double> normalized, real;
  double objective = 0.0;
  int runs = 0, failed_runs = 0;
  std::vector<std::string> run_keys;
};

class Store {
 public:
  // Opens (creating) `path`. Throws std::runtime_error naming the file when it
  // cannot, or when it exists and `resume` is false (a second tuning never
  // mixes into a first).
  Store(const std::string& path, bool resume);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  std::optional<StoredRun> FindRun(const std::string& key) const;
  void PutRun(const StoredRun& run);
  void PutCandidate(const StoredCandidate& c);
  // A phase's candidates by evaluation (run_keys filled).
  std::vector<StoredCandidate> Candidates(const std::string& phase) const;
  std::vector<StoredRun> Runs() const;   // by key, results text included
  std::optional<std::string> Meta(const std::string& key) const;
  void SetMeta(const std::string& key, const std::string& value);
  const std::string& path() const { return path_; }

 private:
  void Exec(const std::string& sql) const;
  std::string path_;
  sqlite3* db_ = nullptr;
};

// The mean of objective term `term`'s figure over a candidate's runs (`runs` by
// key; runs without the figure left out) and how many runs lack it.
std::pair<std::optional<double>, int> MeanFigure(const StoredCandidate& c, const std::map<std::string, StoredRun>& runs,
                                                 const std::string& term);

// The validation's candidates as the before/after table shows them: "initial",
// each baseline named in `baseline_names` (in that order), "best"; those the
// store holds (evaluation 1 of each phase).
std::vector<std::pair<std::string, StoredCandidate>> ValidationCandidates(const Store& store,
                                                                          const std::vector<std::string>& baseline_names);

// The run key of a spec without its key and out_dir: 16 hex digits.
std::string RunKey(const std::string& scenario, std::uint64_t seed, const std::vector<std::string>& overrides);

}  // namespace waco::tune
