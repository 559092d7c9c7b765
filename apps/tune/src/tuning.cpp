#include "waco/tune/tuning.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "waco/common/io.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/tune/objective.hpp"
#include "waco/tune/space.hpp"

namespace waco::tune {

using common::ConfigContext;
using common::NumberText;

namespace {
// The longest per-run timeout and the largest budget a tuning file may ask for.
constexpr double kMaxRunTimeoutS = 7 * 24 * 3600.0;
constexpr int kMaxEvaluations = 100000;
constexpr int kMaxWorkers = 1024;
// What a scenario key ("stack.mpc.terms.input.weights[2]") is written with.
constexpr const char* kPathCharacters = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.[]";
// What a baseline's name (part of its store phase and the report's column) is written with.
constexpr const char* kNameCharacters = "abcdefghijklmnopqrstuvwxyz0123456789_";
// The validation candidates' own names, which a baseline cannot take.
constexpr std::array<const char*, 2> kReservedBaselineNames = {"initial", "best"};
}  // namespace

void Parameter::Validate() const {
  if (path.empty()) throw std::invalid_argument("path must name a scenario key, e.g. stack.mpc.terms.input.weight");
  if (path.find_first_not_of(kPathCharacters) != std::string::npos)
    throw std::invalid_argument("path '" + path + "' holds a character other than letters, digits, _ . [ ]");
  if (!min || !max) throw std::invalid_argument("min and max must both be given");
  if (!(*min < *max))
    throw std::invalid_argument("min (" + NumberText(*min) + ") must be below max (" + NumberText(*max) + ")");
  if (scale == Scale::kLog && !(*min > 0.0))
    throw std::invalid_argument("scale log needs min > 0, got " + NumberText(*min));
  if (initial && !(*initial >= *min && *initial <= *max))
    throw std::invalid_argument("initial " + NumberText(*initial) + " is outside [" + NumberText(*min) + ", " +
                                NumberText(*max) + "]");
}

void BatchScenario::Validate() const {
  if (file.empty()) throw std::invalid_argument("file must name a scenario file");
  for (const auto& o : overrides)
    if (o.find('=') == std::string::npos || o.front() == '=')
      throw std::invalid_argument("override '" + o + "' is not dotted.key=value");
}

void Batch::Validate() const {
  if (scenarios.empty()) throw std::invalid_argument("scenarios must list at least one scenario");
  if (seeds.empty()) throw std::invalid_argument("seeds must list at least one seed");
  if (std::set<std::uint64_t>(seeds.begin(), seeds.end()).size() != seeds.size())
    throw std::invalid_argument("seeds must not repeat a seed (a repeated run adds nothing)");
  std::set<std::pair<std::string, std::vector<std::string>>> distinct;
  for (const BatchScenario& s : scenarios)
    if (!distinct.insert({s.file, s.overrides}).second)
      throw std::invalid_argument("scenarios: '" + s.file + "' is listed twice with the same overrides");
}

void ObjectiveTerm::Validate() const {
  if (name.empty()) throw std::invalid_argument("name must be set (the report's row)");
  if (figure.empty()) throw std::invalid_argument("figure must be a dotted path into results.json");
  (void)ParseFigurePath(figure);   // throws naming the path
  common::RequireNonNegative(weight, "weight");
  common::RequirePositive(scale, "scale");
}

void Penalty::Validate() const {
  for (const auto& [name, value] : {std::pair<const char*, double>{"collision", collision},
                                    {"task_failed", task_failed},
                                    {"limit_exceeded", limit_exceeded},
                                    {"timeout", timeout},
                                    {"crash", crash},
                                    {"lost", lost},
                                    {"missing_figure", missing_figure}})
    common::RequireNonNegative(value, name);
}

void Objective::Validate() const {
  if (terms.empty()) throw std::invalid_argument("terms must list at least one term");
  std::set<std::string> names;
  for (const auto& t : terms)
    if (!names.insert(t.name).second) throw std::invalid_argument("terms: the name '" + t.name + "' is used twice");
}

void Optimizer::Validate() const {
  if (max_evaluations < 1 || max_evaluations > kMaxEvaluations)
    throw std::invalid_argument("max_evaluations must be in [1, " + std::to_string(kMaxEvaluations) + "], got " +
                                std::to_string(max_evaluations));
  common::RequireInRange(initial_step, 1e-6, 1.0, "initial_step");
  common::RequireInRange(xtol, 0.0, 1.0, "xtol");
}

void Validation::Validate() const {
  if (std::set<std::uint64_t>(seeds.begin(), seeds.end()).size() != seeds.size())
    throw std::invalid_argument("seeds must not repeat a seed");
}

void Baseline::Validate() const {
  if (name.empty() || name.find_first_not_of(kNameCharacters) != std::string::npos)
    throw std::invalid_argument("name '" + name + "' must be lower-case letters, digits and _ (e.g. hand_tuned)");
  for (const char* reserved : kReservedBaselineNames)
    if (name == reserved)
      throw std::invalid_argument("name '" + name + "' is the validation's own candidate; choose another name");
  if (values.empty()) throw std::invalid_argument("values must give every parameter's value (path: value)");
  for (const auto& [path, value] : values)
    if (!std::isfinite(value)) throw std::invalid_argument("values: " + path + " is not a finite number");
}

void SlurmOptions::Validate() const {
  if (time_limit.empty()) throw std::invalid_argument("time_limit must be set (sbatch --time, e.g. 00:30:00)");
  if (cpus_per_task < 1) throw std::invalid_argument("cpus_per_task must be >= 1, got " + std::to_string(cpus_per_task));
  if (retries < 0) throw std::invalid_argument("retries must be >= 0, got " + std::to_string(retries));
  common::RequirePositive(poll_s, "poll_s");
  common::RequirePositive(batch_timeout_s, "batch_timeout_s");
  common::RequireNonNegative(marker_grace_s, "marker_grace_s");
}

void BackendOptions::Validate() const {
  if (workers < 0 || workers > kMaxWorkers)
    throw std::invalid_argument("workers must be in [0, " + std::to_string(kMaxWorkers) +
                                "] (0: the number of cores), got " + std::to_string(workers));
  common::RequireInRange(run_timeout_s, 1.0, kMaxRunTimeoutS, "run_timeout_s");
}

namespace {

// A baseline against the parameters: every path a tuned one, every parameter
// given, a value outside its bounds only with a reason.
void CheckBaseline(const std::vector<Parameter>& parameters, const Baseline& b) {
  const std::string where = "'" + b.name + "': ";
  for (const auto& [path, value] : b.values) {
    const auto p = std::find_if(parameters.begin(), parameters.end(), [&](const Parameter& q) { return q.path == path; });
    if (p == parameters.end()) throw std::invalid_argument(where + "'" + path + "' is not a tuned parameter's path");
    if (p->scale == Scale::kLog && !(value > 0.0))
      throw std::invalid_argument(where + path + ": " + NumberText(value) + " must be > 0 (scale log)");
    if ((value < *p->min || value > *p->max) && b.outside_bounds_reason.empty())
      throw std::invalid_argument(where + path + ": " + NumberText(value) + " is outside [" + NumberText(*p->min) +
                                  ", " + NumberText(*p->max) + "]; give outside_bounds_reason to allow it");
  }
  for (const Parameter& p : parameters)
    if (!b.values.count(p.path)) throw std::invalid_argument(where + "no value for the parameter '" + p.path + "'");
}

}  // namespace

void TuningFile::Validate() const {
  if (parameters.empty()) throw std::invalid_argument("parameters must list at least one parameter");
  std::set<std::string> paths;
  for (const auto& p : parameters)
    if (!paths.insert(p.path).second) throw std::invalid_argument("parameters: the path '" + p.path + "' is tuned twice");
  std::set<std::string> names;
  for (const Baseline& b : baselines) {
    if (!names.insert(b.name).second) throw std::invalid_argument("baselines: the name '" + b.name + "' is used twice");
  }
  if (!baselines.empty() && validation.seeds.empty())
    throw std::invalid_argument("baselines run on validation.seeds, which lists none");
  for (const auto s : validation.seeds)
    for (const auto b : batch.seeds)
      if (s == b)
        throw std::invalid_argument("validation.seeds: seed " + std::to_string(s) +
                                    " is also a batch seed; validation must use seeds tuning never sees");
}

namespace {

// Loads every scenario of the batch with its overrides and the initial values,
// and with each baseline's values, so that a path or value the scenario refuses
// fails before any run.
void CheckScenarios(const TuningFile& t, const YAML::Node& root, const ConfigContext& ctx) {
  std::vector<std::pair<std::string, std::vector<std::string>>> points = {
      {"the parameters' initial values", OverridesFor(t.parameters, InitialPoint(t.parameters))}};
  for (const Baseline& b : t.baselines)
    points.push_back({"baseline '" + b.name + "'", OverridesForValues(t.parameters, BaselineValues(t, b))});
  for (std::size_t i = 0; i < t.batch.scenarios.size(); ++i) {
    const BatchScenario& s = t.batch.scenarios[i];
    const ConfigContext sc = ctx.Child("batch").Child("scenarios").Index(i).Child("file");
    const YAML::Node node = root["batch"]["scenarios"][i]["file"];
    if (!std::filesystem::is_regular_file(s.file)) common::ThrowConfigError(sc, node, "no scenario file " + s.file);
    for (const auto& [what, values] : points) {
      std::vector<std::string> overrides = s.overrides;
      overrides.insert(overrides.end(), values.begin(), values.end());
      try {
        (void)runner::LoadScenario(s.file, overrides);
      } catch (const std::exception& e) {
        common::ThrowConfigError(sc, node, "the scenario does not load with its overrides and " + what +
                                               " (a parameter path it cannot take?): " + std::string(e.what()));
      }
    }
  }
}

}  // namespace

std::vector<double> BaselineValues(const TuningFile& t, const Baseline& b) {
  std::vector<double> v;
  for (const Parameter& p : t.parameters) v.push_back(b.values.at(p.path));
  return v;
}

TuningFile LoadTuning(const std::string& path, bool check_scenarios) {
  const YAML::Node root = common::LoadYamlFile(path);
  const std::string absolute = std::filesystem::absolute(path).lexically_normal().string();
  const ConfigContext ctx{path, ""};
  if (!root.IsMap()) common::ThrowConfigError(ctx, root, "a tuning file must be a mapping");
  TuningFile t;
  common::LoadParams(root, ctx, t);
  t.file = absolute;
  for (BatchScenario& s : t.batch.scenarios)
    s.file = std::filesystem::path(common::ResolvePath(absolute, s.file)).lexically_normal().string();
  for (std::size_t i = 0; i < t.baselines.size(); ++i) try {
      CheckBaseline(t.parameters, t.baselines[i]);
    } catch (const std::invalid_argument& e) {
      common::ThrowConfigError(ctx.Child("baselines").Index(i).Child("values"), root["baselines"][i]["values"], e.what());
    }
  if (check_scenarios) CheckScenarios(t, root, ctx);
  return t;
}

}  // namespace waco::tune
