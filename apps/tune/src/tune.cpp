#include "waco/tune/tune.hpp"

#include <nlopt.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "waco/common/io.hpp"
#include "waco/runner/child_process.hpp"
#include "waco/tune/local_backend.hpp"
#include "waco/tune/objective.hpp"
#include "waco/tune/override_file.hpp"
#include "waco/tune/report.hpp"
#include "waco/tune/slurm_backend.hpp"
#include "waco/tune/space.hpp"
#include "waco/tune/store.hpp"

namespace waco::tune {

using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

nlopt::algorithm NloptAlgorithm(Algorithm a) {
  switch (a) {
    case Algorithm::kBobyqa: return nlopt::LN_BOBYQA;
    case Algorithm::kCobyla: return nlopt::LN_COBYLA;
    case Algorithm::kNelderMead: return nlopt::LN_NELDERMEAD;
    case Algorithm::kSbplx: return nlopt::LN_SBPLX;
    case Algorithm::kCrs2: return nlopt::GN_CRS2_LM;
    case Algorithm::kEsch: return nlopt::GN_ESCH;
    case Algorithm::kIsres: return nlopt::GN_ISRES;
  }
  return nlopt::LN_BOBYQA;
}

std::string StopReason(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "max_evaluations reached";
    case nlopt::MAXTIME_REACHED: return "max time reached";
    default: return "nlopt result " + std::to_string(static_cast<int>(r));
  }
}

std::string Duration(double s) {
  char buf[32];
  if (!std::isfinite(s)) return "?";
  if (s >= 3600) std::snprintf(buf, sizeof(buf), "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  else std::snprintf(buf, sizeof(buf), "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return buf;
}

// Runs candidates (one batch each) through the backend and the store.
class Evaluator {
 public:
  Evaluator(const TuningFile& t, Store& store, Backend& backend, const std::string& out_dir, bool progress)
      : t_(t), store_(store), backend_(backend), runs_dir_((std::filesystem::path(out_dir) / "runs").string()),
        progress_(progress) {
    const std::size_t validation = t.validation.seeds.size() * t.batch.scenarios.size();
    planned_ = static_cast<std::size_t>(t.optimizer.max_evaluations) * t.batch.seeds.size() *
                   t.batch.scenarios.size() + (2 + t.baselines.size()) * validation;
  }

  // The candidate at the normalized point `u`.
  StoredCandidate Evaluate(const std::string& phase, int evaluation, const std::vector<double>& u,
                           const std::vector<std::uint64_t>& seeds) {
    return EvaluatePoint(phase, evaluation, u, ToReal(t_.parameters, u), seeds);
  }
  // The candidate with the real `values` as given (a baseline; possibly outside the bounds).
  StoredCandidate EvaluateValues(const std::string& phase, const std::vector<double>& values,
                                 const std::vector<std::uint64_t>& seeds) {
    std::vector<double> u;
    for (std::size_t i = 0; i < values.size(); ++i) u.push_back(ToNormalized(t_.parameters.at(i), values[i]));
    return EvaluatePoint(phase, 1, u, values, seeds);
  }
  double best() const { return best_; }
  std::size_t executed() const { return executed_; }
  std::size_t failed_runs() const { return failed_keys_.size(); }
  std::size_t distinct_runs() const { return used_keys_.size(); }

 private:
  StoredCandidate EvaluatePoint(const std::string& phase, int evaluation, const std::vector<double>& u,
                                const std::vector<double>& real, const std::vector<std::uint64_t>& seeds);
  std::vector<RunSpec> Specs(const std::vector<double>& real, const std::vector<std::uint64_t>& seeds) const;
  StoredRun Score(const RunSpec& spec, const RunOutcome& o, const std::string& results_text) const;
  void Keep(const RunSpec& spec, const RunOutcome& o);
  void Report(const std::string& phase, int evaluation, std::size_t batch_done, std::size_t batch_total);

  const TuningFile& t_;
  Store& store_;
  Backend& backend_;
  std::string runs_dir_;
  bool progress_;
  std::size_t planned_ = 0, done_ = 0, executed_ = 0;
  std::set<std::string> used_keys_, failed_keys_;
  double best_ = std::numeric_limits<double>::infinity();
  std::optional<Clock::time_point> first_start_;
};

std::vector<RunSpec> Evaluator::Specs(const std::vector<double>& real, const std::vector<std::uint64_t>& seeds) const {
  const std::vector<std::string> tuned = OverridesForValues(t_.parameters, real);
  std::vector<RunSpec> specs;
  for (const BatchScenario& s : t_.batch.scenarios)
    for (const std::uint64_t seed : seeds) {
      RunSpec spec;
      spec.scenario = s.file;
      spec.seed = seed;
      spec.overrides = s.overrides;
      spec.overrides.insert(spec.overrides.end(), tuned.begin(), tuned.end());
      spec.key = RunKey(spec.scenario, spec.seed, spec.overrides);
      spec.out_dir = (std::filesystem::path(runs_dir_) / spec.key).string();
      specs.push_back(std::move(spec));
    }
  return specs;
}

StoredRun Evaluator::Score(const RunSpec& spec, const RunOutcome& o, const std::string& results_text) const {
  StoredRun r;
  r.spec = spec;
  r.outcome = o;
  r.results = results_text;
  json results;
  if (!results_text.empty()) results = json::parse(results_text, nullptr, false);
  if (results.is_discarded()) results = json();
  const RunScore score = ScoreRun(t_.objective, o, results);
  for (const Failure f : score.failures) r.failures.emplace_back(common::EnumName(f));
  for (std::size_t i = 0; i < t_.objective.terms.size(); ++i)
    r.figures[t_.objective.terms[i].name] = score.figures[i] ? json(*score.figures[i]) : json();
  r.value = score.value;
  return r;
}

// A run that just ended: scored and stored at once.
void Evaluator::Keep(const RunSpec& spec, const RunOutcome& o) {
  std::string text;
  if (!o.results_path.empty()) try {
      text = common::ReadInputFile(o.results_path, common::kMaxConfigFileBytes);
    } catch (const std::exception&) {
      text.clear();   // unreadable: scored as a crash
    }
  const StoredRun run = Score(spec, o, text);
  store_.PutRun(run);
  ++executed_;
  if (!run.failures.empty()) failed_keys_.insert(spec.key);
}

void Evaluator::Report(const std::string& phase, int evaluation, std::size_t batch_done, std::size_t batch_total) {
  if (!progress_) return;
  double left_s = std::numeric_limits<double>::quiet_NaN();
  if (first_start_ && executed_ > 0) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - *first_start_).count();
    left_s = elapsed / static_cast<double>(executed_) * static_cast<double>(planned_ > done_ ? planned_ - done_ : 0);
  }
  const std::string best = std::isfinite(best_) ? common::NumberText(best_) : "-";
  std::fprintf(stderr, "tune: %s %d: batch %zu/%zu | runs %zu/%zu done, %zu failed | best %s | ~%s left\n",
               phase.c_str(), evaluation, batch_done, batch_total, done_, planned_, failed_keys_.size(),
               best.c_str(), Duration(left_s).c_str());
}

StoredCandidate Evaluator::EvaluatePoint(const std::string& phase, int evaluation, const std::vector<double>& u,
                                         const std::vector<double>& real, const std::vector<std::uint64_t>& seeds) {
  const std::vector<RunSpec> specs = Specs(real, seeds);
  std::vector<RunSpec> pending;
  for (const RunSpec& s : specs)
    if (!store_.FindRun(s.key)) pending.push_back(s);
  std::size_t batch_done = specs.size() - pending.size();
  done_ += batch_done;
  if (!pending.empty()) {
    if (!first_start_) first_start_ = Clock::now();
    std::map<std::string, const RunSpec*> by_key;
    for (const RunSpec& s : pending) by_key[s.key] = &s;
    std::set<std::string> kept;
    const auto outcomes = backend_.RunBatch(pending, [&](const BatchProgress& p) {
      if (p.ended && by_key.count(p.ended->key) && kept.insert(p.ended->key).second) Keep(*by_key[p.ended->key], *p.ended);
      ++done_;
      if (++batch_done < specs.size()) Report(phase, evaluation, batch_done, specs.size());   // the last: below
    });
    for (std::size_t i = 0; i < pending.size(); ++i)
      if (!kept.count(pending[i].key)) Keep(pending[i], outcomes.at(i));
  }
  StoredCandidate c{phase, evaluation, u, real, 0.0, 0, 0, {}};
  std::vector<double> values;
  for (const RunSpec& s : specs) {
    // Scored again from the stored results.json: the objective is always the file's current one.
    const StoredRun stored = *store_.FindRun(s.key);
    const StoredRun r = Score(s, stored.outcome, stored.results);
    values.push_back(r.value);
    c.run_keys.push_back(s.key);
    used_keys_.insert(s.key);
    if (!r.failures.empty()) {
      ++c.failed_runs;
      failed_keys_.insert(s.key);
    }
  }
  c.runs = static_cast<int>(specs.size());
  c.objective = AggregateValues(t_.objective.aggregate, values);
  store_.PutCandidate(c);
  if (phase == kPhaseTune && c.objective < best_) best_ = c.objective;
  Report(phase, evaluation, specs.size(), specs.size());
  return c;
}

struct SearchState {
  const TuningFile* t;
  Evaluator* ev;
  std::vector<StoredCandidate> evaluations;
  std::exception_ptr error;   // NLopt's wrapper would swallow the message
};

double SearchObjective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto* st = static_cast<SearchState*>(data);
  try {
    const int evaluation = static_cast<int>(st->evaluations.size()) + 1;
    st->evaluations.push_back(st->ev->Evaluate(kPhaseTune, evaluation, x, st->t->batch.seeds));
    return st->evaluations.back().objective;
  } catch (...) {
    st->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

// The search; returns the evaluations in order.
std::vector<StoredCandidate> Search(const TuningFile& t, Evaluator& ev, std::string& stop_reason) {
  const std::size_t n = t.parameters.size();
  nlopt::opt opt(NloptAlgorithm(t.optimizer.algorithm), static_cast<unsigned>(n));
  nlopt::srand(t.optimizer.seed);
  opt.set_lower_bounds(0.0);
  opt.set_upper_bounds(1.0);
  opt.set_maxeval(t.optimizer.max_evaluations);
  if (t.optimizer.xtol > 0) opt.set_xtol_abs(t.optimizer.xtol);
  opt.set_initial_step(t.optimizer.initial_step);
  SearchState st{&t, &ev, {}, nullptr};
  opt.set_min_objective(SearchObjective, &st);
  std::vector<double> x = InitialPoint(t.parameters);
  double f = 0.0;
  try {
    stop_reason = StopReason(opt.optimize(x, f));
  } catch (const nlopt::forced_stop&) {
    if (st.error) std::rethrow_exception(st.error);
    throw;
  } catch (const nlopt::roundoff_limited&) {
    stop_reason = "roundoff limited";
  }
  if (st.error) std::rethrow_exception(st.error);
  if (st.evaluations.empty()) throw std::runtime_error(t.file + ": the optimizer evaluated nothing");
  return std::move(st.evaluations);
}

// The lowest objective; the earliest of equals.
const StoredCandidate& Best(const std::vector<StoredCandidate>& evaluations) {
  const StoredCandidate* best = &evaluations.front();
  for (const StoredCandidate& c : evaluations)
    if (c.objective < best->objective) best = &c;
  return *best;
}

void WriteBestOverrides(const TuningFile& t, const StoredCandidate& best, int evaluations, const std::string& out_dir) {
  std::vector<std::pair<std::string, double>> values;
  for (std::size_t i = 0; i < t.parameters.size(); ++i) values.emplace_back(t.parameters[i].path, best.real[i]);
  const std::vector<std::string> comment = {
      "waco tune " + t.file + ": the best of " + std::to_string(evaluations) + " evaluations (evaluation " +
          std::to_string(best.evaluation) + "), objective " + common::NumberText(best.objective),
      "Use: waco run SCENARIO --set-file best.override.yaml (docs/tuning.md); the batch's own overrides",
      "are not in this file."};
  WriteOverrideFile((std::filesystem::path(out_dir) / "best.override.yaml").string(), comment, values);
}

// The validation candidates (initial, baselines, best) with their objective,
// failing runs and each term's mean figure: the report's before/after table.
json ValidationTable(const Store& store, const TuningFile& t) {
  std::vector<std::string> names;
  for (const Baseline& b : t.baselines) names.push_back(b.name);
  std::map<std::string, StoredRun> runs;
  for (StoredRun& r : store.Runs()) runs.emplace(r.spec.key, std::move(r));
  json table = json::array();
  for (const auto& [name, c] : ValidationCandidates(store, names)) {
    json figures = json::object(), lacking = json::object();
    for (const ObjectiveTerm& term : t.objective.terms) {
      const auto [mean, missing] = MeanFigure(c, runs, term.name);
      figures[term.name] = mean ? json(*mean) : json();
      lacking[term.name] = missing;
    }
    json values = json::object();
    for (std::size_t i = 0; i < t.parameters.size(); ++i) values[t.parameters[i].path] = c.real.at(i);
    table.push_back({{"candidate", name}, {"objective", c.objective}, {"runs", c.runs}, {"failed_runs", c.failed_runs},
                     {"values", values}, {"figures", figures}, {"runs_lacking", lacking}});
  }
  return table;
}

// Records what this tuning is; a resumed store keeps the first record.
void RecordMeta(Store& store, const TuningFile& t, const TuneOptions& o, const Backend& backend) {
  if (!store.Meta("tuning_file")) {
    store.SetMeta("tuning_file", t.file);
    store.SetMeta("tuning_text", common::ReadInputFile(t.file, common::kMaxConfigFileBytes));
  } else if (*store.Meta("tuning_text") != common::ReadInputFile(t.file, common::kMaxConfigFileBytes) && o.progress) {
    std::fprintf(stderr, "tune: note: %s changed since the store was made; runs are reused by key, objectives "
                         "recomputed from their stored results\n", t.file.c_str());
  }
  store.SetMeta("backend", backend.Name());
  json parameters = json::array(), terms = json::array();
  for (const Parameter& p : t.parameters)
    parameters.push_back({{"path", p.path}, {"min", *p.min}, {"max", *p.max}, {"scale", common::EnumName(p.scale)}});
  for (const ObjectiveTerm& term : t.objective.terms)
    terms.push_back({{"name", term.name}, {"figure", term.figure}, {"reduce", common::EnumName(term.reduce)},
                     {"weight", term.weight}, {"scale", term.scale}});
  json baselines = json::array();
  for (const Baseline& b : t.baselines) baselines.push_back({{"name", b.name}, {"values", BaselineValues(t, b)}});
  store.SetMeta("parameters", parameters.dump());
  store.SetMeta("baselines", baselines.dump());
  store.SetMeta("terms", terms.dump());
  store.SetMeta("name", t.name);
}

}  // namespace

std::unique_ptr<Backend> MakeBackend(BackendKind kind, const TuningFile& t, const TuneOptions& o) {
  const std::string exe = o.waco_exe.empty() ? runner::SelfExecutable() : o.waco_exe;
  if (kind == BackendKind::kSlurm) {
    SlurmOptions slurm = t.backend.slurm;
    if (o.slurm_partition) slurm.partition = *o.slurm_partition;
    if (o.slurm_time_limit) slurm.time_limit = *o.slurm_time_limit;
    slurm.sbatch_options.insert(slurm.sbatch_options.end(), o.slurm_sbatch_options.begin(),
                                o.slurm_sbatch_options.end());
    SlurmParams p = MakeSlurmParams(slurm, exe, (std::filesystem::path(o.out_dir) / "slurm").string());
    if (o.workers) p.max_parallel = *o.workers;
    return std::make_unique<SlurmBackend>(p);
  }
  LocalBackendParams p;
  p.waco_exe = exe;
  p.workers = o.workers.value_or(t.backend.workers);
  p.run_timeout_s = t.backend.run_timeout_s;
  return std::make_unique<LocalBackend>(p);
}

TuneResult RunTuning(const TuneOptions& options) {
  TuneOptions o = options;
  // Absolute: the runs' folders are handed to other processes (and Slurm nodes).
  o.out_dir = std::filesystem::absolute(o.out_dir).lexically_normal().string();
  const TuningFile t = LoadTuning(o.tuning_path);
  const std::string store_path = (std::filesystem::path(o.out_dir) / "tuning.sqlite").string();
  if (!o.resume && std::filesystem::exists(store_path))   // a usage error: exit code 2
    throw common::ConfigError("--out " + o.out_dir + ": holds a tuning already (" + store_path +
                              "); pass --resume to continue it, or choose another --out");
  common::MakeDirectories(o.out_dir);
  Store store(store_path, o.resume);
  const std::unique_ptr<Backend> made = o.backend_instance ? nullptr : MakeBackend(o.backend, t, o);
  Backend& backend = o.backend_instance ? *o.backend_instance : *made;
  RecordMeta(store, t, o, backend);
  Evaluator ev(t, store, backend, o.out_dir, o.progress);
  TuneResult r;
  const std::vector<StoredCandidate> evaluations = Search(t, ev, r.stop_reason);
  const StoredCandidate& best = Best(evaluations);
  r.best_objective = best.objective;
  r.best_evaluation = best.evaluation;
  r.best_values = best.real;
  r.initial_objective = evaluations.front().objective;
  r.evaluations = static_cast<int>(evaluations.size());
  if (!t.validation.seeds.empty()) {
    r.validation_initial = ev.Evaluate(kPhaseValidateInitial, 1, InitialPoint(t.parameters), t.validation.seeds).objective;
    for (const Baseline& b : t.baselines)
      r.validation_baselines.emplace_back(
          b.name, ev.EvaluateValues(kPhaseValidateBaselinePrefix + b.name, BaselineValues(t, b), t.validation.seeds)
                      .objective);
    r.validation_best = ev.Evaluate(kPhaseValidateBest, 1, best.normalized, t.validation.seeds).objective;
    r.validation_table = ValidationTable(store, t);
  }
  r.runs = ev.distinct_runs();
  r.runs_executed = ev.executed();
  r.runs_failed = ev.failed_runs();
  store.SetMeta("result", r.ToJson(t).dump());
  WriteBestOverrides(t, best, r.evaluations, o.out_dir);
  WriteTuningReport(store, (std::filesystem::path(o.out_dir) / "report.html").string());
  return r;
}

json TuneResult::ToJson(const TuningFile& t) const {
  json best = json::object();
  for (std::size_t i = 0; i < t.parameters.size() && i < best_values.size(); ++i) best[t.parameters[i].path] = best_values[i];
  json j = {{"tuning", t.file},
            {"best_objective", best_objective},
            {"initial_objective", initial_objective},
            {"best_evaluation", best_evaluation},
            {"evaluations", evaluations},
            {"runs", runs},
            {"runs_executed", runs_executed},
            {"runs_failed", runs_failed},
            {"best", best},
            {"stop_reason", stop_reason}};
  json baselines = json::object();
  for (const auto& [name, objective] : validation_baselines) baselines[name] = objective;
  j["validation"] = {{"initial_objective", validation_initial ? json(*validation_initial) : json()},
                     {"best_objective", validation_best ? json(*validation_best) : json()},
                     {"baselines", baselines},
                     {"table", validation_table}};
  return j;
}

}  // namespace waco::tune
