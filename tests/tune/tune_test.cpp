// waco tune (docs/tuning.md): the tuning file's loader and its errors, the
// normalized <-> real mapping, list-index overrides, the objective with its
// penalties, the store and resume, and the search end to end through a
// synthetic backend (no simulator: each "run" writes a results.json whose
// figures are a known function of the tuned values).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "waco/common/config.hpp"
#include "waco/common/io.hpp"
#include "waco/runner/input_file.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/tune/local_backend.hpp"
#include "waco/tune/objective.hpp"
#include "waco/tune/override_file.hpp"
#include "waco/tune/space.hpp"
#include "waco/tune/store.hpp"
#include "waco/tune/tune.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace waco::tune;

namespace {

const std::string kSource = WACO_SOURCE_DIR;

// A fresh folder per test under the build's temporary directory.
std::string TestDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("waco_tune_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// A tuning file in `dir` pointing at the shipped mpc_reach_wall scenario; `edit`
// replaces the first occurrence of a line fragment.
const char* const kBaseTuning = R"(name: t
parameters:
  - {path: stack.mpc.terms.ee_terminal.weight, min: 2.0, max: 50.0, scale: log, initial: 10.0}
  - {path: stack.manager.motion.alpha_transition_s, min: 1.0, max: 4.0, scale: linear}
batch:
  scenarios:
    - {file: SCENARIO}
  seeds: [1, 2]
objective:
  terms:
    - {name: time, figure: "task_status[*].t_end_s", reduce: max, weight: 1.0, scale: 10.0}
optimizer: {algorithm: bobyqa, max_evaluations: 5}
validation: {seeds: [7]}
)";

std::string WriteTuning(const std::string& dir, const std::string& from = "", const std::string& to = "") {
  std::string text = kBaseTuning;
  const std::string scenario = kSource + "/scenarios/mpc_reach_wall.yaml";
  text.replace(text.find("SCENARIO"), 8, scenario);
  if (!from.empty()) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  const std::string path = dir + "/tuning.yaml";
  waco::common::WriteFileAtomic(path, text);
  return path;
}

// The message LoadTuning throws for the base file with one edit.
std::string LoadError(const std::string& from, const std::string& to, bool check_scenarios = false) {
  const std::string path = WriteTuning(TestDir("loader"), from, to);
  try {
    (void)LoadTuning(path, check_scenarios);
  } catch (const waco::common::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TuneLoader, ShippedSmokeTuningLoadsWithAbsoluteScenarioPaths) {
  const TuningFile t = LoadTuning(kSource + "/tuning/smoke.yaml");
  ASSERT_EQ(t.parameters.size(), 2u);
  EXPECT_EQ(t.parameters[0].scale, Scale::kLog);
  EXPECT_TRUE(fs::path(t.batch.scenarios[0].file).is_absolute());
  EXPECT_TRUE(fs::exists(t.batch.scenarios[0].file));
  EXPECT_EQ(t.optimizer.algorithm, Algorithm::kBobyqa);
  EXPECT_FALSE(t.validation.seeds.empty());
}

// The shipped mission tuning's hand_tuned baseline, applied after the batch's
// overrides, is the scenario as it runs today: the same MPC and manager
// configuration as the scenario with the batch's overrides alone. The initial
// (paper's) values are not.
TEST(TuneLoader, ShippedMissionTuningsHandTunedBaselineIsTheScenarioAsItRuns) {
  const TuningFile t = LoadTuning(kSource + "/tuning/mission_mpc.yaml");
  const auto hand = std::find_if(t.baselines.begin(), t.baselines.end(),
                                 [](const Baseline& b) { return b.name == "hand_tuned"; });
  ASSERT_NE(hand, t.baselines.end());
  ASSERT_EQ(t.batch.scenarios.size(), 1u);
  const BatchScenario& s = t.batch.scenarios[0];
  const auto stack_text = [&](const std::vector<std::string>& tuned) {
    std::vector<std::string> overrides = s.overrides;
    overrides.insert(overrides.end(), tuned.begin(), tuned.end());
    const waco::runner::Scenario sc = waco::runner::LoadScenario(s.file, overrides);
    return YAML::Dump(waco::common::ParamsToYaml(sc.stack.mpc)) + YAML::Dump(waco::common::ParamsToYaml(sc.stack.manager));
  };
  const std::string today = stack_text({});
  EXPECT_EQ(stack_text(OverridesForValues(t.parameters, BaselineValues(t, *hand))), today);
  EXPECT_NE(stack_text(OverridesFor(t.parameters, InitialPoint(t.parameters))), today);
}

TEST(TuneLoader, ErrorsNameFileLineFieldAndValue) {
  struct Case {
    const char *from, *to;
    std::vector<const char*> expected;   // every one in the message
  };
  const std::vector<Case> cases = {
      {"scale: log", "scale: cubic", {"tuning.yaml:3: parameters[0].scale", "'cubic' is not one of: linear, log"}},
      {"min: 1.0, max: 4.0", "min: 4.0, max: 1.0", {"tuning.yaml:4: parameters[1]", "min (4) must be below max (1)"}},
      {"min: 2.0, max: 50.0", "min: 0.0, max: 50.0", {"scale log needs min > 0, got 0"}},
      {"initial: 10.0", "initial: 99.0", {"initial 99 is outside [2, 50]"}},
      {"algorithm: bobyqa", "algorithm: simplex",
       {"optimizer.algorithm", "bobyqa, cobyla, nelder_mead, sbplx, crs2, esch, isres"}},
      {"seeds: [7]", "seeds: [2]", {"seed 2 is also a batch seed"}},
      {"reduce: max", "reduce: max, wieght: 2", {"objective.terms[0].wieght: unknown key"}},
      {"\"task_status[*].t_end_s\"", "\"task_status[x].t_end_s\"", {"figure 'task_status[x].t_end_s'"}},
      {"max_evaluations: 5", "max_evaluations: 0", {"max_evaluations must be in [1, 100000], got 0"}},
  };
  for (const Case& c : cases) {
    const std::string e = LoadError(c.from, c.to);
    for (const char* x : c.expected) EXPECT_NE(e.find(x), std::string::npos) << c.to << ": " << e;
  }
}

TEST(TuneLoader, AParameterPathTheScenarioRefusesIsNamed) {
  const std::string e = LoadError("ee_terminal.weight", "ee_terminal.wieght", true);
  EXPECT_NE(e.find("batch.scenarios[0].file"), std::string::npos) << e;
  EXPECT_NE(e.find("wieght"), std::string::npos) << e;
}

namespace {

// The base file's validation line with a baselines list after it.
std::string WithBaselines(const std::string& list) {
  return "validation: {seeds: [7]}\nbaselines:\n" + list;
}

const char* const kAlpha = "stack.manager.motion.alpha_transition_s";
const char* const kTerminal = "stack.mpc.terms.ee_terminal.weight";

}  // namespace

TEST(TuneLoader, BaselinesGiveEveryParameterWithinBoundsOrWithAReason) {
  struct Case {
    std::string list;
    std::vector<std::string> expected;
  };
  const std::string term = kTerminal, alpha = kAlpha;
  const std::vector<Case> cases = {
      {"  - {name: hand, values: {" + term + ": 20.0}}\n", {"tuning.yaml:15: baselines[0].values", "'hand': no value for the parameter '" + alpha + "'"}},
      {"  - {name: hand, values: {" + term + ": 20.0, " + alpha + ": 2.0, stack.mpc.horizon_s: 1.0}}\n",
       {"'stack.mpc.horizon_s' is not a tuned parameter's path"}},
      {"  - {name: hand, values: {" + term + ": 60.0, " + alpha + ": 2.0}}\n",
       {term + ": 60 is outside [2, 50]; give outside_bounds_reason to allow it"}},
      {"  - {name: hand, values: {" + term + ": -1.0, " + alpha + ": 2.0}, outside_bounds_reason: x}\n",
       {term + ": -1 must be > 0 (scale log)"}},
      {"  - {name: best, values: {" + term + ": 20.0, " + alpha + ": 2.0}}\n", {"name 'best' is the validation's own"}},
      {"  - {name: Hand-Tuned, values: {" + term + ": 20.0, " + alpha + ": 2.0}}\n", {"name 'Hand-Tuned' must be"}},
      {"  - {name: a, values: {" + term + ": 20.0, " + alpha + ": 2.0}}\n  - {name: a, values: {" + term + ": 3.0, " +
           alpha + ": 2.0}}\n",
       {"the name 'a' is used twice"}},
      {"  - {name: a, values: {" + term + ": 20.0, " + alpha + ": 2.0}, wieght: 1}\n", {"baselines[0].wieght: unknown key"}},
  };
  for (const Case& c : cases) {
    const std::string e = LoadError("validation: {seeds: [7]}\n", WithBaselines(c.list));
    for (const std::string& x : c.expected) EXPECT_NE(e.find(x), std::string::npos) << c.list << ": " << e;
  }
  // Outside the bounds with a reason: loads, values in the parameters' order.
  const std::string path = WriteTuning(TestDir("baseline_ok"), "validation: {seeds: [7]}\n",
                                       WithBaselines("  - {name: wide, values: {" + alpha + ": 2.5, " + term +
                                                     ": 60.0}, outside_bounds_reason: \"today's value\"}\n"));
  const TuningFile t = LoadTuning(path, true);
  ASSERT_EQ(t.baselines.size(), 1u);
  EXPECT_EQ(BaselineValues(t, t.baselines[0]), (std::vector<double>{60.0, 2.5}));
  // Without validation seeds there is nothing to run a baseline on.
  const std::string none = LoadError("validation: {seeds: [7]}\n", "validation: {seeds: []}\nbaselines:\n  - {name: a, "
                                     "values: {" + term + ": 20.0, " + alpha + ": 2.0}}\n");
  EXPECT_NE(none.find("baselines run on validation.seeds, which lists none"), std::string::npos) << none;
}

TEST(TuneSpace, LinearAndLogMapBothWays) {
  Parameter lin;
  lin.min = 1.0;
  lin.max = 4.0;
  EXPECT_DOUBLE_EQ(ToReal(lin, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(ToReal(lin, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(ToReal(lin, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(ToNormalized(lin, 3.25), 0.75);
  Parameter log = lin;
  log.scale = Scale::kLog;
  log.min = 2.0;
  log.max = 50.0;
  EXPECT_NEAR(ToReal(log, 0.5), 10.0, 1e-12);   // the geometric mean
  EXPECT_NEAR(ToNormalized(log, 10.0), 0.5, 1e-12);
  for (double u : {0.0, 0.1, 0.37, 0.9, 1.0}) EXPECT_NEAR(ToNormalized(log, ToReal(log, u)), u, 1e-12);
  // Outside the box: clamped.
  EXPECT_DOUBLE_EQ(ToReal(log, 1.5), 50.0);
  EXPECT_DOUBLE_EQ(ToReal(lin, -0.2), 1.0);
  // The initial value comes back exactly, so the report and the override file print it as written.
  log.initial = 7.3;
  log.path = "stack.mpc.terms.ee_terminal.weight";
  EXPECT_EQ(ToReal(log, ToNormalized(log, 7.3)), 7.3);
  EXPECT_EQ(InitialPoint({log, lin})[1], 0.5);
  EXPECT_EQ(OverridesFor({log}, {ToNormalized(log, 7.3)})[0], "stack.mpc.terms.ee_terminal.weight=7.3");
}

TEST(TuneOverrides, ListIndexSetsOneItemAndRefusesAMissingOne) {
  const std::string scenario = kSource + "/scenarios/mpc_reach_wall.yaml";
  const auto s = waco::runner::LoadScenario(scenario, {"stack.mpc.terms.ee_tracking.weights[3]=7.5"});
  EXPECT_EQ(s.stack.mpc.terms.ee_tracking.weights[3], 7.5);
  EXPECT_EQ(s.stack.mpc.terms.ee_tracking.weights[2], 1.0);
  EXPECT_EQ(s.stack.mpc.terms.ee_tracking.weights[4], 4.0);
  try {
    (void)waco::runner::LoadScenario(scenario, {"stack.mpc.terms.ee_tracking.weights[6]=1"});
    ADD_FAILURE() << "index 6 of a 6-item list was accepted";
  } catch (const waco::common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not a list with an item 6 in the file (6 items)"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)waco::runner::LoadScenario(scenario, {"stack.mpc.terms.input.weights[2]=1"}),
               waco::common::ConfigError);   // the file gives no input weights list
  EXPECT_THROW((void)waco::runner::LoadScenario(scenario, {"stack.mpc.terms.ee_tracking.weights[x]=1"}),
               waco::common::ConfigError);
}

TEST(TuneOverrides, OverrideFileRoundTrips) {
  const std::string path = TestDir("override_file") + "/best.override.yaml";
  WriteOverrideFile(path, {"a comment"}, {{"stack.mpc.terms.ee_tracking.weights[3]", 4.25}, {"duration_s", 40.0}});
  const std::vector<std::string> o = ReadOverrideFile(path);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0], "stack.mpc.terms.ee_tracking.weights[3]=4.25");
  EXPECT_EQ(o[1], "duration_s=40.0");
  const auto s = waco::runner::LoadScenario(kSource + "/scenarios/mpc_reach_wall.yaml", o);
  EXPECT_EQ(s.stack.mpc.terms.ee_tracking.weights[3], 4.25);
  EXPECT_EQ(s.duration_s, 40.0);
}

namespace {
json OkResults() {
  return json::parse(R"({"status": "ok", "contacts": [], "navigation": {"collisions": 0},
    "limits": {"violations": 0, "joint_velocity_max_ratio": 0.9},
    "task_status": [{"status": "done", "t_end_s": 12.0, "ok": true}, {"status": "done", "t_end_s": 20.0}]})");
}
Objective TwoTerms() {
  Objective o;
  ObjectiveTerm time;
  time.name = "time";
  time.figure = "task_status[*].t_end_s";
  time.reduce = Reduce::kMax;
  time.scale = 10.0;
  ObjectiveTerm ratio;
  ratio.name = "ratio";
  ratio.figure = "limits.joint_velocity_max_ratio";
  ratio.weight = 2.0;
  o.terms = {time, ratio};
  return o;
}
RunOutcome Ok() { return RunOutcome{"k", RunState::kOk, 0, "r.json", "", 1.0, 1}; }
}  // namespace

TEST(TuneObjective, FiguresFollowDottedPathsIndicesAndEveryItem) {
  const json r = OkResults();
  EXPECT_EQ(FigureValues(r, "task_status[*].t_end_s"), (std::vector<double>{12.0, 20.0}));
  EXPECT_EQ(FigureValues(r, "task_status[1].t_end_s"), (std::vector<double>{20.0}));
  EXPECT_EQ(FigureValues(r, "task_status[0].ok"), (std::vector<double>{1.0}));
  EXPECT_TRUE(FigureValues(r, "task_status[5].t_end_s").empty());
  EXPECT_TRUE(FigureValues(r, "nothing.here").empty());
  ObjectiveTerm mean;
  mean.figure = "task_status[*].t_end_s";
  mean.reduce = Reduce::kMean;
  EXPECT_EQ(*Figure(r, mean), 16.0);
  EXPECT_THROW(ParseFigurePath("a..b"), std::invalid_argument);
  EXPECT_THROW(ParseFigurePath("a[1"), std::invalid_argument);
}

TEST(TuneObjective, ValueIsWeightedFiguresPlusEachFailuresPenalty) {
  const Objective o = TwoTerms();
  const double clean = 1.0 * 20.0 / 10.0 + 2.0 * 0.9 / 1.0;
  RunScore s = ScoreRun(o, Ok(), OkResults());
  EXPECT_TRUE(s.failures.empty());
  EXPECT_DOUBLE_EQ(s.value, clean);

  json r = OkResults();
  r["contacts"] = json::array({{{"t_s", 3.0}}});
  r["limits"]["violations"] = 2;
  r["status"] = "collision";
  s = ScoreRun(o, RunOutcome{"k", RunState::kFailed, 3, "r.json", "", 1.0, 1}, r);
  EXPECT_EQ(s.failures, (std::vector<Failure>{Failure::kCollision, Failure::kLimitExceeded}));
  EXPECT_DOUBLE_EQ(s.value, clean + o.penalty.collision + o.penalty.limit_exceeded);

  r = OkResults();
  r["status"] = "incomplete";
  r["task_status"][1] = {{"status", "active"}};   // never ended: no t_end_s, still 12 s from the first
  s = ScoreRun(o, RunOutcome{"k", RunState::kFailed, 3, "r.json", "", 1.0, 1}, r);
  EXPECT_EQ(s.failures, (std::vector<Failure>{Failure::kTimeout, Failure::kTaskFailed}));
  EXPECT_DOUBLE_EQ(s.value, 12.0 / 10.0 + 1.8 + o.penalty.timeout + o.penalty.task_failed);

  // A crash: no results, every figure missing.
  s = ScoreRun(o, RunOutcome{"k", RunState::kFailed, 1, "", "exit code 1", 1.0, 1}, json());
  EXPECT_EQ(s.failures, (std::vector<Failure>{Failure::kCrash}));
  EXPECT_DOUBLE_EQ(s.value, 2 * o.penalty.missing_figure + o.penalty.crash);
  // Lost: the same shape with the lost penalty.
  s = ScoreRun(o, RunOutcome{"k", RunState::kLost, -1, "", "timed out", 1.0, 1}, json());
  EXPECT_EQ(s.failures, (std::vector<Failure>{Failure::kLost}));
  EXPECT_DOUBLE_EQ(s.value, 2 * o.penalty.missing_figure + o.penalty.lost);
  // A simulation error is a crash even with figures.
  r = OkResults();
  r["status"] = "sim_error";
  EXPECT_EQ(ScoreRun(o, RunOutcome{"k", RunState::kFailed, 3, "r.json", "", 1.0, 1}, r).failures,
            (std::vector<Failure>{Failure::kCrash}));

  EXPECT_DOUBLE_EQ(AggregateValues(Aggregate::kMean, {1.0, 2.0, 6.0}), 3.0);
  EXPECT_DOUBLE_EQ(AggregateValues(Aggregate::kMax, {1.0, 2.0, 6.0}), 6.0);
}

TEST(TuneStore, RunsAndCandidatesSurviveReopeningAndANewTuningIsRefused) {
  const std::string path = TestDir("store") + "/tuning.sqlite";
  StoredRun run;
  run.spec = RunSpec{RunKey("/s.yaml", 3, {"a=1"}), "/s.yaml", 3, {"a=1"}, "/out/x"};
  run.outcome = RunOutcome{run.spec.key, RunState::kFailed, 3, "/out/x/results.json", "exit code 3", 2.5, 1};
  run.failures = {"collision"};
  run.figures = {{"time", 12.5}, {"ratio", nullptr}};
  run.value = 212.5;
  run.results = R"({"status": "collision"})";
  {
    Store s(path, false);
    s.PutRun(run);
    s.PutCandidate(StoredCandidate{kPhaseTune, 1, {0.25, 0.5}, {3.0, 10.0}, 212.5, 1, 1, {run.spec.key}});
    s.SetMeta("name", "t");
  }
  EXPECT_THROW(Store(path, false), std::runtime_error);
  Store s(path, true);
  const auto back = s.FindRun(run.spec.key);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->spec.overrides, run.spec.overrides);
  EXPECT_EQ(back->spec.seed, 3u);
  EXPECT_EQ(back->outcome.state, RunState::kFailed);
  EXPECT_EQ(back->outcome.exit_code, 3);
  EXPECT_EQ(back->failures, run.failures);
  EXPECT_EQ(back->figures, run.figures);
  EXPECT_EQ(back->results, run.results);
  EXPECT_FALSE(s.FindRun("0000000000000000"));
  const auto c = s.Candidates(kPhaseTune);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].normalized, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(c[0].run_keys, std::vector<std::string>{run.spec.key});
  EXPECT_EQ(*s.Meta("name"), "t");
  // The key depends on every part of the run.
  EXPECT_NE(RunKey("/s.yaml", 3, {"a=1"}), RunKey("/s.yaml", 4, {"a=1"}));
  EXPECT_NE(RunKey("/s.yaml", 3, {"a=1"}), RunKey("/s.yaml", 3, {"a=2"}));
  EXPECT_NE(RunKey("/s.yaml", 3, {"a=1"}), RunKey("/t.yaml", 3, {"a=1"}));
}

namespace {

// A backend without the simulator: each run writes a results.json whose task
// time is a bowl around (weight 20, alpha 3 s) and counts what it ran.
class SyntheticBackend : public Backend {
 public:
  std::vector<RunOutcome> RunBatch(const std::vector<RunSpec>& specs,
                                   const std::function<void(const BatchProgress&)>& progress) override {
    std::vector<RunOutcome> out;
    BatchProgress p{0, 0, specs.size()};
    for (const RunSpec& s : specs) {
      std::map<std::string, double> v;
      for (const auto& o : s.overrides) v[o.substr(0, o.find('='))] = std::stod(o.substr(o.find('=') + 1));
      const double w = v.at("stack.mpc.terms.ee_terminal.weight"), a = v.at("stack.manager.motion.alpha_transition_s");
      const double t_s = 10.0 + std::pow(std::log(w / 20.0), 2) + std::pow(a - 3.0, 2) + 0.01 * static_cast<double>(s.seed);
      json r = {{"status", "ok"}, {"task_status", json::array({{{"status", "done"}, {"t_end_s", t_s}}})}};
      fs::create_directories(s.out_dir);
      waco::common::WriteFileAtomic(s.out_dir + "/results.json", r.dump());
      out.push_back(RunOutcome{s.key, RunState::kOk, 0, s.out_dir + "/results.json", "", 0.0, 1});
      ++started;
      ++p.done;
      p.ended = &out.back();
      if (progress) progress(p);
    }
    return out;
  }
  const char* Name() const override { return "synthetic"; }
  int started = 0;
};

// A quiet tuning of `tuning` into `out_dir` through `backend`.
TuneOptions SyntheticOptions(const std::string& tuning, const std::string& out_dir, Backend& backend) {
  TuneOptions o;
  o.tuning_path = tuning;
  o.out_dir = out_dir;
  o.progress = false;
  o.backend_instance = &backend;
  return o;
}

}  // namespace

TEST(TuneSearch, ImprovesIsDeterministicAndResumeRunsNothingAgain) {
  const std::string dir = TestDir("search");
  const std::string tuning = WriteTuning(dir, "max_evaluations: 5", "max_evaluations: 12");
  SyntheticBackend backend;
  TuneOptions o = SyntheticOptions(tuning, dir + "/a", backend);
  const TuneResult a = RunTuning(o);
  EXPECT_EQ(a.evaluations, 12);
  EXPECT_LT(a.best_objective, a.initial_objective);
  EXPECT_EQ(backend.started, static_cast<int>(a.runs_executed));
  EXPECT_EQ(a.runs_executed, a.runs);
  ASSERT_TRUE(a.validation_initial && a.validation_best);
  EXPECT_LT(*a.validation_best, *a.validation_initial);
  EXPECT_TRUE(fs::exists(o.out_dir + "/report.html"));
  const std::vector<std::string> best = ReadOverrideFile(o.out_dir + "/best.override.yaml");
  ASSERT_EQ(best.size(), 2u);
  EXPECT_EQ(best[0].rfind("stack.mpc.terms.ee_terminal.weight=", 0), 0u);

  // Resumed: the same result, nothing started.
  backend.started = 0;
  o.resume = true;
  const TuneResult again = RunTuning(o);
  EXPECT_EQ(backend.started, 0);
  EXPECT_EQ(again.runs_executed, 0u);
  EXPECT_EQ(again.best_objective, a.best_objective);
  EXPECT_EQ(again.best_values, a.best_values);
  EXPECT_EQ(again.evaluations, a.evaluations);

  // A fresh tuning in another folder: the same numbers (deterministic).
  o.resume = false;
  o.out_dir = dir + "/b";
  const TuneResult b = RunTuning(o);
  EXPECT_EQ(b.best_objective, a.best_objective);
  EXPECT_EQ(b.best_values, a.best_values);
  // Without --resume an existing store is refused.
  EXPECT_THROW(RunTuning(o), std::runtime_error);
}

TEST(TuneSearch, BaselinesRunOnTheValidationSeedsAsGivenAndResumeRunsNothingAgain) {
  const std::string dir = TestDir("baselines");
  const std::string term = kTerminal, alpha = kAlpha;
  // "bowl": the synthetic bowl's bottom (weight 20, alpha 3 s); "wide": a weight past max, kept as given.
  const std::string tuning = WriteTuning(
      dir, "validation: {seeds: [7]}\n",
      WithBaselines("  - {name: bowl, values: {" + term + ": 20.0, " + alpha + ": 3.0}}\n  - {name: wide, values: {" +
                    term + ": 60.0, " + alpha + ": 3.0}, outside_bounds_reason: beyond the search box}\n"));
  SyntheticBackend backend;
  TuneOptions o = SyntheticOptions(tuning, dir + "/a", backend);
  const TuneResult a = RunTuning(o);
  // The synthetic task time at seed 7 is 10 + ln(w / 20)^2 + (alpha - 3)^2 + 0.07; the term's scale is 10 s.
  ASSERT_EQ(a.validation_baselines.size(), 2u);
  EXPECT_EQ(a.validation_baselines[0].first, "bowl");
  EXPECT_NEAR(a.validation_baselines[0].second, 1.007, 1e-12);
  EXPECT_EQ(a.validation_baselines[1].first, "wide");
  EXPECT_NEAR(a.validation_baselines[1].second, (10.07 + std::pow(std::log(3.0), 2)) / 10.0, 1e-12);
  // No candidate of the search beats the bowl's bottom on the same seed.
  EXPECT_GE(*a.validation_best, a.validation_baselines[0].second);

  const json j = a.ToJson(LoadTuning(tuning));
  EXPECT_EQ(j["validation"]["baselines"]["bowl"].get<double>(), a.validation_baselines[0].second);
  const json& table = j["validation"]["table"];
  ASSERT_EQ(table.size(), 4u);
  const std::vector<std::string> order = {"initial", "bowl", "wide", "best"};
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(table[i]["candidate"], order[i]);
  EXPECT_EQ(table[2]["values"][term].get<double>(), 60.0);
  EXPECT_NEAR(table[1]["figures"]["time"].get<double>(), 10.07, 1e-12);
  EXPECT_EQ(table[3]["objective"].get<double>(), *a.validation_best);

  // In the store like every candidate, the value as given (not clamped to max), and in the report.
  {
    Store store(o.out_dir + "/tuning.sqlite", true);
    const auto wide = store.Candidates(std::string(kPhaseValidateBaselinePrefix) + "wide");
    ASSERT_EQ(wide.size(), 1u);
    EXPECT_EQ(wide[0].real, (std::vector<double>{60.0, 3.0}));
    const std::optional<StoredRun> run = store.FindRun(wide[0].run_keys.at(0));
    ASSERT_TRUE(run);
    EXPECT_NE(std::find(run->spec.overrides.begin(), run->spec.overrides.end(), term + "=60.0"),
              run->spec.overrides.end());
  }
  const std::string report = waco::common::ReadInputFile(o.out_dir + "/report.html", 1 << 24);
  EXPECT_NE(report.find("<th>best vs bowl</th>"), std::string::npos);
  EXPECT_NE(report.find("<th>wide</th>"), std::string::npos);

  // Resumed: nothing started, the same baselines' objectives.
  backend.started = 0;
  o.resume = true;
  const TuneResult again = RunTuning(o);
  EXPECT_EQ(backend.started, 0);
  EXPECT_EQ(again.validation_baselines, a.validation_baselines);
}

TEST(TuneSearch, AKilledTuningResumesWhereItStopped) {
  const std::string dir = TestDir("killed");
  const std::string tuning = WriteTuning(dir, "max_evaluations: 5", "max_evaluations: 8");
  // The first attempt dies in its fourth batch (the backend throws after 7 runs).
  class Dying : public SyntheticBackend {
   public:
    std::vector<RunOutcome> RunBatch(const std::vector<RunSpec>& specs,
                                     const std::function<void(const BatchProgress&)>& progress) override {
      if (started + static_cast<int>(specs.size()) > 7) {
        SyntheticBackend::RunBatch({specs.front()}, progress);
        throw std::runtime_error("killed");
      }
      return SyntheticBackend::RunBatch(specs, progress);
    }
  } dying;
  TuneOptions o = SyntheticOptions(tuning, dir + "/a", dying);
  EXPECT_THROW(RunTuning(o), std::runtime_error);
  EXPECT_EQ(dying.started, 7);
  SyntheticBackend rest;
  o.backend_instance = &rest;
  o.resume = true;
  const TuneResult resumed = RunTuning(o);
  SyntheticBackend whole;
  o.backend_instance = &whole;
  o.resume = false;
  o.out_dir = dir + "/b";
  const TuneResult fresh = RunTuning(o);
  EXPECT_EQ(rest.started + 7, whole.started);   // the 7 stored runs, the one that ended before the kill among them
  EXPECT_EQ(resumed.best_objective, fresh.best_objective);
  EXPECT_EQ(resumed.best_values, fresh.best_values);
}

namespace {

// A stand-in for `waco run` (a shell script): by seed, a clean run, a run that
// ends not ok (exit 3 with results), an error without results (exit 1), or one
// that hangs (to be killed at the timeout).
std::string FakeWaco(const std::string& dir) {
  const std::string path = dir + "/fake_waco.sh";
  waco::common::WriteFileAtomic(path, R"(#!/bin/sh
out="" seed=""
while [ $# -gt 0 ]; do
  case "$1" in --out) out="$2"; shift ;; --seed) seed="$2"; shift ;; esac
  shift
done
mkdir -p "$out"
case "$seed" in
  1) echo "waco: error: broken" >&2; exit 1 ;;
  3) echo '{"status": "collision", "contacts": [{"t_s": 1}]}' >"$out/results.json"; exit 3 ;;
  9) exec sleep 60 ;;
esac
echo '{"status": "ok"}' >"$out/results.json"
)");
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

std::vector<RunSpec> SpecsWithSeeds(const std::string& dir, const std::vector<std::uint64_t>& seeds) {
  std::vector<RunSpec> specs;
  for (const auto seed : seeds) {
    const std::string key = RunKey("/s.yaml", seed, {});
    specs.push_back(RunSpec{key, "/s.yaml", seed, {"a=1"}, dir + "/runs/" + key});
  }
  return specs;
}

}  // namespace

TEST(TuneLocalBackend, CollectsExitCodesResultsAndKillsARunPastItsTimeout) {
  const std::string dir = TestDir("local_backend");
  LocalBackendParams p;
  p.waco_exe = FakeWaco(dir);
  p.workers = 2;
  p.run_timeout_s = 5.0;   // far above the fake runs (milliseconds), far below the hanging one (60 s)
  LocalBackend backend(p);
  const std::vector<RunSpec> specs = SpecsWithSeeds(dir, {2, 1, 3, 9, 4});
  std::vector<std::string> ended;
  const std::vector<RunOutcome> out = backend.RunBatch(specs, [&](const BatchProgress& bp) {
    ASSERT_NE(bp.ended, nullptr);
    ended.push_back(bp.ended->key);
    EXPECT_EQ(bp.done, ended.size());
    EXPECT_EQ(bp.total, specs.size());
  });
  ASSERT_EQ(out.size(), specs.size());
  EXPECT_EQ(ended.size(), specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) EXPECT_EQ(out[i].key, specs[i].key);
  EXPECT_EQ(out[0].state, RunState::kOk);
  EXPECT_EQ(out[0].exit_code, 0);
  EXPECT_EQ(out[0].results_path, specs[0].out_dir + "/results.json");
  EXPECT_EQ(out[1].state, RunState::kFailed);
  EXPECT_EQ(out[1].exit_code, 1);
  EXPECT_TRUE(out[1].results_path.empty());
  EXPECT_NE(waco::common::ReadInputFile(RunLogPath(specs[1]), 1 << 20).find("waco: error: broken"), std::string::npos);
  EXPECT_EQ(out[2].state, RunState::kFailed);
  EXPECT_EQ(out[2].exit_code, 3);
  EXPECT_FALSE(out[2].results_path.empty());
  EXPECT_EQ(out[3].state, RunState::kLost);
  EXPECT_NE(out[3].error.find("timed out"), std::string::npos) << out[3].error;
  EXPECT_EQ(out[4].state, RunState::kOk);
  // The scores of the failing ones.
  Objective o;
  o.terms = {ObjectiveTerm{"n", "navigation.collisions", Reduce::kMax, 1.0, 1.0}};
  EXPECT_EQ(ScoreRun(o, out[2], waco::runner::ReadJsonFile(out[2].results_path)).failures,
            (std::vector<Failure>{Failure::kCollision}));
  EXPECT_EQ(ScoreRun(o, out[1], json()).failures, (std::vector<Failure>{Failure::kCrash}));
  EXPECT_EQ(ScoreRun(o, out[3], json()).failures, (std::vector<Failure>{Failure::kLost}));
}

TEST(TuneLocalBackend, AProgramThatCannotStartStopsTheBatchInsteadOfCountingAsACrash) {
  const std::string dir = TestDir("local_backend_noexec");
  const std::string exe = dir + "/not_a_program";
  waco::common::WriteFileAtomic(exe, "not a program\n");   // executable, but execv refuses it (ENOEXEC)
  fs::permissions(exe, fs::perms::owner_all);
  LocalBackendParams p;
  p.waco_exe = exe;
  p.workers = 1;
  LocalBackend backend(p);
  try {
    (void)backend.RunBatch(SpecsWithSeeds(dir, {1}), nullptr);
    ADD_FAILURE() << "a program that cannot start gave outcomes";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start"), std::string::npos) << e.what();
  }
  p.waco_exe = dir + "/missing";
  EXPECT_THROW(LocalBackend{p}, std::invalid_argument);
}
