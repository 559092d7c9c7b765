#pragma once
// The tuning file (docs/tuning.md): which scenario values to tune (dotted paths
// as `waco run --set` takes them, with bounds and a linear or log scale), the
// batch every candidate runs (scenario files x seeds), the objective built from
// results.json figures, the hard-failure penalty, the optimizer and its budget,
// the validation seeds tuning never sees, the baselines (named parameter
// vectors compared on those seeds), and the backends' options.
//
// Units: SI; figures keep the units results.json gives them (a term's `scale`
// is in the figure's unit, so weight * figure / scale has none).
// Threads: plain data, loaded once.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "waco/common/config.hpp"

namespace waco::tune {

enum class Scale { kLinear, kLog };
constexpr std::array<std::pair<Scale, const char*>, 2> EnumValues(Scale) {
  return {{{Scale::kLinear, "linear"}, {Scale::kLog, "log"}}};
}

// One tuned value: `path` is a scenario key ("stack.mpc.terms.input.weights[2]").
struct Parameter {
  std::string path;
  std::optional<double> min, max;     // bounds, required; log scale: min > 0
  Scale scale = Scale::kLinear;
  std::optional<double> initial;      // the starting point; default: the middle of the normalized range
  template <class V>
  void VisitFields(V& v) {
    v("path", path);
    v("min", min);
    v("max", max);
    v("scale", scale);
    v("initial", initial);
  }
  void Validate() const;
};

// One scenario of the batch, with overrides applied before the tuned values.
struct BatchScenario {
  std::string file;                    // relative to the tuning file
  std::vector<std::string> overrides;  // dotted.key=value
  template <class V>
  void VisitFields(V& v) {
    v("file", file);
    v("overrides", overrides);
  }
  void Validate() const;
};

// Every candidate runs every scenario with every seed.
struct Batch {
  std::vector<BatchScenario> scenarios;
  std::vector<std::uint64_t> seeds;
  template <class V>
  void VisitFields(V& v) {
    v("scenarios", scenarios);
    v("seeds", seeds);
  }
  void Validate() const;
};

// How a figure path that matches several numbers ("task_status[*].t_end_s") becomes one.
enum class Reduce { kMax, kMin, kMean, kSum };
constexpr std::array<std::pair<Reduce, const char*>, 4> EnumValues(Reduce) {
  return {{{Reduce::kMax, "max"}, {Reduce::kMin, "min"}, {Reduce::kMean, "mean"}, {Reduce::kSum, "sum"}}};
}

// weight * figure / scale, where `figure` is a dotted path into results.json
// ("limits.joint_velocity_max_ratio", "task_status[0].t_end_s", "task_status[*].t_end_s").
struct ObjectiveTerm {
  std::string name;
  std::string figure;
  Reduce reduce = Reduce::kMax;
  double weight = 1.0;
  double scale = 1.0;   // in the figure's unit
  template <class V>
  void VisitFields(V& v) {
    v("name", name);
    v("figure", figure);
    v("reduce", reduce);
    v("weight", weight);
    v("scale", scale);
  }
  void Validate() const;
};

// What a run's hard failures add to its value (objective.hpp). The defaults
// dwarf any sensible sum of terms, so a failing candidate never looks best.
struct Penalty {
  double collision = 100.0;        // contact with the world
  double task_failed = 100.0;      // a task failed, was rejected or a dot is missing; a mission stop
  double limit_exceeded = 100.0;   // a joint or speed limit exceeded (limits.violations > 0)
  double timeout = 100.0;          // the mission did not end within the scenario's duration_s
  double crash = 1000.0;           // exit code other than 0 or 3, no readable results.json, a simulation error
  double lost = 1000.0;            // the backend lost the run (a per-run timeout, a vanished Slurm task)
  double missing_figure = 100.0;   // per objective term whose figure the run lacks
  template <class V>
  void VisitFields(V& v) {
    v("collision", collision);
    v("task_failed", task_failed);
    v("limit_exceeded", limit_exceeded);
    v("timeout", timeout);
    v("crash", crash);
    v("lost", lost);
    v("missing_figure", missing_figure);
  }
  void Validate() const;
};

enum class Aggregate { kMean, kMax };
constexpr std::array<std::pair<Aggregate, const char*>, 2> EnumValues(Aggregate) {
  return {{{Aggregate::kMean, "mean"}, {Aggregate::kMax, "max"}}};
}

struct Objective {
  std::vector<ObjectiveTerm> terms;
  Aggregate aggregate = Aggregate::kMean;   // over the batch's runs
  Penalty penalty;
  template <class V>
  void VisitFields(V& v) {
    v("terms", terms);
    v("aggregate", aggregate);
    v("penalty", penalty);
  }
  void Validate() const;
};

// NLopt's derivative-free algorithms: local (BOBYQA for a few smooth
// parameters, COBYLA, Nelder-Mead, Sbplx) and global (CRS2-LM, ESCH, ISRES).
enum class Algorithm { kBobyqa, kCobyla, kNelderMead, kSbplx, kCrs2, kEsch, kIsres };
constexpr std::array<std::pair<Algorithm, const char*>, 7> EnumValues(Algorithm) {
  return {{{Algorithm::kBobyqa, "bobyqa"},
           {Algorithm::kCobyla, "cobyla"},
           {Algorithm::kNelderMead, "nelder_mead"},
           {Algorithm::kSbplx, "sbplx"},
           {Algorithm::kCrs2, "crs2"},
           {Algorithm::kEsch, "esch"},
           {Algorithm::kIsres, "isres"}}};
}

struct Optimizer {
  Algorithm algorithm = Algorithm::kBobyqa;
  int max_evaluations = 20;     // the budget: candidates evaluated (each one batch)
  double initial_step = 0.15;   // local algorithms' first step, in normalized [0, 1] units
  double xtol = 1e-3;           // stop when a step changes every normalized value by less
  std::uint64_t seed = 1;       // the global algorithms' random stream (nlopt::srand)
  template <class V>
  void VisitFields(V& v) {
    v("algorithm", algorithm);
    v("max_evaluations", max_evaluations);
    v("initial_step", initial_step);
    v("xtol", xtol);
    v("seed", seed);
  }
  void Validate() const;
};

// The initial and the best values both run the batch's scenarios with these seeds.
struct Validation {
  std::vector<std::uint64_t> seeds;
  template <class V>
  void VisitFields(V& v) {
    v("seeds", seeds);
  }
  void Validate() const;
};

// A named parameter vector (the values a scenario runs with today, say) that
// runs on the validation seeds beside the initial and the best values, as one
// more column of the before/after table. Every parameter is given; a value
// outside its parameter's bounds needs `outside_bounds_reason` (the optimizer
// could never propose it, so the comparison says so).
struct Baseline {
  std::string name;                       // [a-z0-9_]+, not "initial" or "best"
  std::map<std::string, double> values;   // parameter path -> value (the parameter's unit)
  std::string outside_bounds_reason;      // why a value may lie outside [min, max]
  template <class V>
  void VisitFields(V& v) {
    v("name", name);
    v("values", values);
    v("outside_bounds_reason", outside_bounds_reason);
  }
  void Validate() const;
};

// The Slurm backend's options (its engineer's SlurmParams takes them).
struct SlurmOptions {
  std::string partition;                   // "" = the cluster's default
  std::string time_limit = "00:30:00";     // per array task, sbatch --time
  int cpus_per_task = 1;
  std::vector<std::string> sbatch_options; // extra sbatch arguments, in order
  int retries = 2;                         // failed or lost tasks are resubmitted at most this often
  double poll_s = 1.0;                     // squeue polling period
  double batch_timeout_s = 6.0 * 3600;     // a whole batch (queue wait and every retry); then cancelled, lost
  double marker_grace_s = 10.0;            // after the job left the queue, how long a run's marker may take to show (NFS)
  template <class V>
  void VisitFields(V& v) {
    v("partition", partition);
    v("time_limit", time_limit);
    v("cpus_per_task", cpus_per_task);
    v("sbatch_options", sbatch_options);
    v("retries", retries);
    v("poll_s", poll_s);
    v("batch_timeout_s", batch_timeout_s);
    v("marker_grace_s", marker_grace_s);
  }
  void Validate() const;
};

struct BackendOptions {
  int workers = 0;              // local: parallel runs; 0 = the number of cores
  double run_timeout_s = 1800;  // local: a run still going after this is killed and counted lost
  SlurmOptions slurm;
  template <class V>
  void VisitFields(V& v) {
    v("workers", workers);
    v("run_timeout_s", run_timeout_s);
    v("slurm", slurm);
  }
  void Validate() const;
};

struct TuningFile {
  std::string file;   // the file it was loaded from (absolute); not a field
  std::string name, description;
  std::vector<Parameter> parameters;
  Batch batch;
  Objective objective;
  Optimizer optimizer;
  Validation validation;
  std::vector<Baseline> baselines;   // optional; run on the validation seeds
  BackendOptions backend;
  template <class V>
  void VisitFields(V& v) {
    v("name", name);
    v("description", description);
    v("parameters", parameters);
    v("batch", batch);
    v("objective", objective);
    v("optimizer", optimizer);
    v("validation", validation);
    v("baselines", baselines);
    v("backend", backend);
  }
  void Validate() const;
};

// A baseline's values in the order of `parameters` (Validate has checked that
// every parameter is given).
std::vector<double> BaselineValues(const TuningFile& t, const Baseline& b);

// Loads and checks a tuning file: every field as above, scenario paths made
// absolute, validation seeds disjoint from the batch's, and every scenario
// loaded once with its overrides and the initial values, and once with each
// baseline's values (so a parameter path
// the scenario cannot take fails here, naming the tuning file, the parameter
// and the scenario). Throws common::ConfigError "<file>:<line>: <field>: ...".
// `check_scenarios` = false skips the scenario loads (unit tests of the loader).
TuningFile LoadTuning(const std::string& path, bool check_scenarios = true);

}  // namespace waco::tune
