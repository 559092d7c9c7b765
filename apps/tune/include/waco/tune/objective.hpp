#pragma once
// The objective (docs/tuning.md, "Objective and penalty"). A run's value is
//
//   value = sum over terms of  weight * figure / scale      (a figure the run lacks: penalty.missing_figure)
//         + sum over the run's hard failures of  penalty.<failure>
//
// and a candidate's objective is the mean (or max, `aggregate`) of its runs'
// values. Figures are dotted paths into results.json: "a.b", "a[2].b" and
// "a[*].b" (every item; `reduce` makes the numbers one); booleans count 0/1.
//
// Hard failures, from the backend's outcome and results.json:
//   lost            the backend lost the run (RunState::kLost)
//   crash           no readable results.json, an exit code other than 0 or 3
//                   (3: the run ended with a status other than ok), or status
//                   sim_error / interrupted / link_lost
//   collision       status collision, contacts listed, or navigation.collisions > 0
//   timeout         status incomplete (the mission outlasted duration_s)
//   task_failed     status tasks_failed or dots_missing, any other non-ok status
//                   (a mission stop), or a task_status entry not done
//   limit_exceeded  limits.violations > 0
//
// Threads: pure functions.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "waco/tune/backend.hpp"
#include "waco/tune/tuning.hpp"

namespace waco::tune {

enum class Failure { kLost, kCrash, kCollision, kTimeout, kTaskFailed, kLimitExceeded };
constexpr std::array<std::pair<Failure, const char*>, 6> EnumValues(Failure) {
  return {{{Failure::kLost, "lost"},
           {Failure::kCrash, "crash"},
           {Failure::kCollision, "collision"},
           {Failure::kTimeout, "timeout"},
           {Failure::kTaskFailed, "task_failed"},
           {Failure::kLimitExceeded, "limit_exceeded"}}};
}

// One step of a figure path: a key, then an optional index (-1: every item, [*]).
struct FigureStep {
  std::string key;
  std::optional<long> index;
};
inline constexpr long kEveryItem = -1;
// Throws std::invalid_argument naming the path when it is not key(.key|[N]|[*])*.
std::vector<FigureStep> ParseFigurePath(const std::string& path);

// The numbers at `path` in `results` (empty when the path leads nowhere).
std::vector<double> FigureValues(const nlohmann::json& results, const std::string& path);
// The term's figure, reduced; nullopt when the run lacks it.
std::optional<double> Figure(const nlohmann::json& results, const ObjectiveTerm& term);

// `results` is null when the run left no readable results.json.
std::vector<Failure> Failures(const RunOutcome& outcome, const nlohmann::json& results);

struct RunScore {
  std::vector<std::optional<double>> figures;   // one per objective term
  std::vector<Failure> failures;
  double value = 0.0;
};
RunScore ScoreRun(const Objective& objective, const RunOutcome& outcome, const nlohmann::json& results);

// The mean or max of the values; throws std::invalid_argument for none.
double AggregateValues(Aggregate aggregate, const std::vector<double>& values);

}  // namespace waco::tune
