// waco: the command-line front end of waco-twin.
//   waco run <scenario.yaml> --out DIR [--robot sim|hil]   run a scenario headless (lockstep, or
//                                          in real time over the wire against the device emulator);
//                                          --live [--live-port N]: a Foxglove WebSocket view of it
//   waco emulate <scenario.yaml>           serve the scenario's simulated devices over their wire
//                                          protocols (docs/hil_wire.md); prints a JSON ready line
//   waco validate <scenario.yaml>          load and check a scenario, print what it would run
//   waco site info <site.yaml> [--json]    what a site loaded as: components, storeys, doors, warnings
//   waco bench sim|localization|hal|planning|mpc|hil [--json]   speed figures
//   waco export-mjcf <scenario.yaml> -o F  write the generated MuJoCo model (for MuJoCo's viewer)
//   waco check <results.json> -r REF       compare a run with a committed reference
//   waco report DIR                        write DIR/report.html from DIR/results.json
//   waco tune <tuning.yaml> --out DIR      tune scenario values over batches of runs (docs/tuning.md)
//   waco replay <run.mcap> --out DIR       re-run the estimator on a run's recorded hal streams (docs/logs.md)
// Exit codes: 0 ok, 1 runtime error, 2 usage or configuration error (the message
// names file, field and value), 3 the run ended in a simulation fault, 4 a
// regression check failed.

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>

#include "waco/common/config.hpp"
#include "waco/sim/drives.hpp"
#include "waco/common/io.hpp"
#include "waco/live/server.hpp"
#include "waco/runner/bench.hpp"
#include "waco/common/data_path.hpp"
#include "waco/runner/check.hpp"
#include "waco/runner/child_process.hpp"
#include "waco/runner/hil.hpp"
#include "waco/runner/input_file.hpp"
#include "waco/runner/replay.hpp"
#include "waco/runner/report.hpp"
#include "waco/runner/run.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/site_info.hpp"
#include "waco/runner/task_journal.hpp"
#include "waco/sim/physics.hpp"
#include "waco/runner/world.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/tune/override_file.hpp"
#include "waco/tune/tune.hpp"

namespace {

int CmdRun(const std::string& scenario_path, const std::string& out, bool no_render, bool quiet,
           const std::optional<std::uint64_t>& seed, const std::vector<std::string>& overrides,
           waco::runner::RobotKind robot, const std::vector<std::string>& cuts, double crash_at_s, bool resume,
           const std::optional<int>& live_port) {
  waco::runner::Scenario s = waco::runner::LoadScenario(scenario_path, overrides);
  if (seed) s.seed = *seed;   // the scenario's own seed otherwise
  waco::runner::RunOptions opt;
  if (resume) {
    if (robot == waco::runner::RobotKind::kHil)
      throw waco::common::ConfigError("--resume: --robot hil starts the emulator at the scenario's start; "
                                      "resume with --robot sim or hardware");
    auto r = std::make_shared<waco::runner::Resume>(waco::runner::ReadJournal(waco::runner::FindJournal(out), s));
    s.start = waco::runner::ResumeStart(*r, s.start);
    if (!quiet)
      std::printf("resuming %s: %zu task(s) ended before, starting at (%.3f, %.3f) m from the %s\n", r->file.c_str(),
                  r->ended.size(), s.start.x_m, s.start.y_m, r->last_pose ? r->last_pose_source.c_str() : "scenario");
    opt.resume = std::move(r);
  }
  opt.out_dir = out;
  opt.render = !no_render;
  opt.progress = !quiet;
  opt.robot = robot;
  for (const auto& c : cuts) opt.hil_cuts.push_back(waco::runner::ParseStreamCut(c));
  opt.hil_crash_at_s = crash_at_s;
  if (live_port) {
    opt.live.emplace();
    opt.live->port = *live_port;
  }
  const auto r = waco::runner::RunScenario(s, opt);
  // The report is a view of results.json: a failure to write it is reported,
  // never allowed to change the run's result.
  try {
    waco::runner::WriteReport(out);
    if (!quiet) std::printf("report: %s/report.html\n", out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "waco: warning: no report: %s\n", e.what());
  }
  if (!quiet && r.contains("summary")) {
    std::printf("%-20s %-9s %12s %14s %14s %5s\n", "group", "location", "reference_m", "mean_abs_mm", "mean_rel_mm", "dots");
    for (const auto& row : r["summary"])
      std::printf("%-20s %-9s %12.1f %14.2f %14.2f %5d\n", row["group"].get<std::string>().c_str(),
                  row["location"].get<std::string>().c_str(), row["lateral_reference_distance_m"].get<double>(),
                  row["mean_abs_error_mm"].get<double>(), row["mean_rel_error_mm"].get<double>(), row["dots"].get<int>());
  }
  if (!quiet)
    std::printf("%s: %.1f s simulated in %.1f s (real-time factor %.1f), %s; results in %s/results.json\n",
                s.name.c_str(), r["sim_time_s"].get<double>(), r["wall_time_s"].get<double>(),
                r["real_time_factor"].get<double>(), r["status"].get<std::string>().c_str(), out.c_str());
  return r["status"] == "ok" ? 0 : 3;
}

struct EmulateArgs {
  std::string vlp16 = "127.0.0.1:2368", vlp16_position = "127.0.0.1:8308", arm_state = "127.0.0.1:7502",
              arm_cmd = "127.0.0.1:7501", truth = "127.0.0.1:7500";
  std::string imu_link, base_link, laser_link;
  double rate = 1.0, duration_s = 0.0;
  double crash_at_s = std::numeric_limits<double>::infinity();
  double vlp16_clock_offset_s = 3590.0, mti_clock_offset_s = 86390.0;   // docs/hil_wire.md, "Clocks"
  bool free_run = false;
  std::vector<std::string> cuts;
};

int CmdEmulate(const std::string& scenario_path, const std::optional<std::uint64_t>& seed,
               const std::vector<std::string>& overrides, const EmulateArgs& a) {
  waco::runner::Scenario s = waco::runner::LoadScenario(scenario_path, overrides);
  if (seed) s.seed = *seed;
  waco::emulator::EmulatorParams p;
  using waco::common::Endpoint;
  p.endpoints.vlp16_data = Endpoint::Parse(a.vlp16, "--vlp16-udp");
  p.endpoints.vlp16_position = Endpoint::Parse(a.vlp16_position, "--vlp16-position-udp");
  p.endpoints.arm_state = Endpoint::Parse(a.arm_state, "--arm-state-udp");
  p.endpoints.arm_cmd = Endpoint::Parse(a.arm_cmd, "--arm-cmd-udp");
  p.endpoints.truth = Endpoint::Parse(a.truth, "--truth-tcp");
  p.endpoints.imu_link = a.imu_link;
  p.endpoints.base_link = a.base_link;
  p.endpoints.laser_link = a.laser_link;
  p.rate = a.rate;
  p.crash_at_s = a.crash_at_s;
  p.vlp16_clock_offset_s = a.vlp16_clock_offset_s;
  p.mti_clock_offset_s = a.mti_clock_offset_s;
  p.wait_for_truth = !a.free_run;
  p.duration_s = a.duration_s > 0 ? a.duration_s : s.duration_s;
  for (const auto& c : a.cuts) p.cuts.push_back(waco::runner::ParseStreamCut(c));
  return waco::runner::Emulate(s, p);
}

// Loads the scenario and builds what a run builds before its first step: the
// as-built world (collision pieces) and the physics model (MuJoCo compiles
// every convex hull), so a site that cannot run fails here.
int CmdValidate(const std::string& scenario_path) {
  const waco::runner::Scenario s = waco::runner::LoadScenario(scenario_path);
  std::optional<waco::runner::World> world;
  try {
    world.emplace(waco::runner::LoadWorld(s));   // the collision pieces: a part that cannot be built is named
  } catch (const std::runtime_error& e) {
    throw waco::common::ConfigError(scenario_path + ": site " + s.site.yaml_path + ": " + e.what());
  }
  const waco::runner::World& w = *world;
  try {
    const waco::sim::Physics physics(waco::sim::BuildMjcf(w.robot, w.drives, *w.as_built, s.sim.physics).xml);
  } catch (const std::exception& e) {
    throw waco::common::ConfigError(scenario_path + ": site " + s.site.yaml_path +
                                    ": the physics model does not compile: " + e.what());
  }
  // The robot at its start pose: placed, settled, its sensors set up (a start
  // in a wall is named). Stations park the base themselves.
  if (s.stations.empty()) try {
      const waco::sim::SimRobot probe(w.robot, w.drives, w.as_built, s.sim, s.start, s.seed);
    } catch (const std::exception& e) {
      throw waco::common::ConfigError(scenario_path + ": " + e.what());
    }
  const std::string storey = s.working_storey >= 0 ? s.site.model.storeys()[s.working_storey].name : "-";
  std::printf("%s: ok (site %s with %zu components, storey %s, %zu driver steps, %.1f s, seed %llu; data from %s)\n",
              scenario_path.c_str(), s.site.name.c_str(), s.site.model.components().size(), storey.c_str(),
              s.driver.size(), s.duration_s, static_cast<unsigned long long>(s.seed), waco::common::DataRoot().c_str());
  for (const auto& warning : s.site.model.warnings()) std::printf("warning: %s\n", warning.c_str());
  return 0;
}

int CmdSiteInfo(const std::string& site_path, bool json) {
  std::optional<waco::sim::Site> loaded;
  std::optional<waco::sim::AsBuiltWorld> built;
  try {   // a mesh that cannot be read or built is the site's configuration, as in `validate`
    loaded.emplace(waco::sim::LoadSite(site_path));
    built.emplace(*loaded, waco::sim::AsBuiltSpec{}, 1);
  } catch (const waco::common::ConfigError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw waco::common::ConfigError(site_path + ": mesh: " + e.what());
  }
  const waco::sim::Site& site = *loaded;
  const waco::sim::AsBuiltWorld& world = *built;
  const nlohmann::json info = waco::runner::SiteInfo(site, world);
  if (json) std::printf("%s\n", info.dump(2).c_str());
  else std::fputs(waco::runner::SiteInfoText(info).c_str(), stdout);
  return 0;
}

int CmdCheck(const std::string& results_path, const std::string& reference_path) {
  const auto results = waco::runner::ReadJsonFile(results_path);
  if (!results.is_object())
    throw std::runtime_error(results_path + ": not a JSON object (a run's results.json is one), but a " +
                             std::string(results.type_name()));
  nlohmann::json reference;
  try {
    reference = waco::runner::ReadJsonFile(reference_path);
  } catch (const waco::runner::InputFileError& e) {
    throw waco::common::ConfigError(e.what());  // a committed reference that cannot be read is configuration
  }
  std::vector<std::string> failures;
  try {
    failures = waco::runner::CheckResults(results, reference);
  } catch (const waco::runner::ReferenceError& e) {
    throw waco::common::ConfigError(reference_path + ": " + e.what());
  }
  for (const auto& f : failures) std::fprintf(stderr, "FAIL %s\n", f.c_str());
  std::printf("%s: %zu of %zu checks passed against %s\n", results_path.c_str(),
              reference["checks"].size() - failures.size(), reference["checks"].size(), reference_path.c_str());
  return failures.empty() ? 0 : 4;
}

int CmdExportMjcf(const std::string& scenario_path, const std::string& out) {
  const waco::runner::Scenario s = waco::runner::LoadScenario(scenario_path);
  const waco::runner::World w = waco::runner::LoadWorld(s.site, s.as_built, 1);
  waco::common::WriteFileAtomic(out, waco::sim::BuildMjcf(w.robot, w.drives, *w.as_built, s.sim.physics).xml);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int CmdBench(const std::string& what, const waco::runner::BenchOptions& opt, bool json, int tune_runs) {
  if (json) spdlog::set_level(spdlog::level::warn);
  if (what == "tune") {   // whole `waco run` processes through the local backend
    const auto r = waco::tune::BenchTune(waco::runner::SelfExecutable(), tune_runs);
    std::cout << (json ? r.dump() : r.dump(2)) << std::endl;
    return 0;
  }
  const auto r = what == "sim"            ? waco::runner::BenchSim(opt)
                 : what == "localization" ? waco::runner::BenchLocalization(opt)
                 : what == "planning"     ? waco::runner::BenchPlanning(opt)
                 : what == "mpc"          ? waco::runner::BenchMpc(opt)
                 : what == "hil"          ? waco::runner::BenchHil(opt)
                                          : waco::runner::BenchHal(opt);
  if (json) std::cout << r.dump() << std::endl;
  else std::cout << r.dump(2) << std::endl;
  return 0;
}

// `waco tune`: runs the tuning; with --json one JSON object on stdout at the end.
int CmdTune(const waco::tune::TuneOptions& o, bool json) {
  if (json) spdlog::set_level(spdlog::level::warn);
  const waco::tune::TuneResult r = waco::tune::RunTuning(o);
  const nlohmann::json j = r.ToJson(waco::tune::LoadTuning(o.tuning_path, false));
  if (json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("best objective %s at evaluation %d of %d (initial %s); %zu runs, %zu started now, %zu with failures\n"
                "%s/best.override.yaml, %s/report.html\n",
                waco::common::NumberText(r.best_objective).c_str(), r.best_evaluation, r.evaluations,
                waco::common::NumberText(r.initial_objective).c_str(), r.runs, r.runs_executed, r.runs_failed,
                o.out_dir.c_str(), o.out_dir.c_str());
  }
  return 0;
}

// Every value the command line sets, and the subcommands.
struct Args {
  std::string scenario, out, what, reference, report_dir;
  bool no_render = false, quiet = false, json = false, resume = false, live = false;
  int live_port = waco::live::ServerParams{}.port;
  double sim_seconds = 20.0;
  int queries = 20, ipopt_samples = 5;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides, cuts;
  waco::runner::RobotKind robot = waco::runner::RobotKind::kSim;
  double hil_crash_at_s = std::numeric_limits<double>::infinity();
  EmulateArgs emulate;
  CLI::App *run = nullptr, *emu = nullptr, *validate = nullptr, *bench = nullptr, *check = nullptr,
           *report = nullptr, *mjcf = nullptr, *site = nullptr, *site_info = nullptr;
  std::string site_file;
  std::vector<std::string> set_files;
  CLI::App* tune = nullptr;
  waco::tune::TuneOptions tune_options;
  CLI::App* replay = nullptr;
  waco::runner::ReplayOptions replay_options;
  int tune_workers = 0, tune_runs = 6;
};

// A duration on the command line: a finite number of seconds in (0, max_s]
// (NaN, 0 and negative values would time nothing and report a real-time factor of 0).
// The whole of `text` as a number ("nan" and "inf" included), or nullopt.
std::optional<double> NumberOf(const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

CLI::Validator SecondsWithin(double max_s) {
  return CLI::Validator(
      [max_s](std::string& text) -> std::string {
        const std::optional<double> v = NumberOf(text);
        if (!v || !(*v > 0.0 && *v <= max_s))
          return "'" + text + "' is not a duration in (0, " + waco::common::NumberText(max_s) + "] s";
        return "";
      },
      "SECONDS in (0, " + waco::common::NumberText(max_s) + "]");
}
// A path the command writes: not empty, and not an existing directory when it is a file.
CLI::Validator OutputPath(bool is_file) {
  return CLI::Validator(
      [is_file](std::string& text) -> std::string {
        if (text.empty()) return "an empty path";
        std::error_code ec;
        if (is_file && std::filesystem::is_directory(text, ec)) return "'" + text + "' is a directory, not a file";
        return "";
      },
      is_file ? "FILE" : "DIR");
}
// A seed: a decimal number of 0..2^64-1 (a "-1" would wrap around).
const CLI::Validator kSeedText(
    [](std::string& text) -> std::string {
      if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
        return "'" + text + "' is not a seed (a decimal number 0..18446744073709551615)";
      return "";
    },
    "SEED");
// A time of the simulation: a number >= 0 or inf (never).
const CLI::Validator kSimulatedTime(
    [](std::string& text) -> std::string {
      const std::optional<double> v = NumberOf(text);
      if (!v || !(*v >= 0.0)) return "'" + text + "' is not a simulated time (s, >= 0, or inf)";
      return "";
    },
    "SECONDS");

// The longest benchmark run (simulated seconds; hil: live seconds), and the
// longest emulation (a scenario's own limit, scenario.cpp: a day).
constexpr double kMaxBenchSeconds = 3600.0;
constexpr double kMaxEmulateSeconds = 24 * 3600.0;

void AddRun(CLI::App& app, Args& a) {
  a.run = app.add_subcommand("run", "run a scenario headless (lockstep, or --robot hil: in real time over the wire)");
  CLI::App* run = a.run;
  run->add_option("scenario", a.scenario, "scenario YAML")->required()->check(CLI::ExistingFile);
  run->add_option("--out,-o", a.out, "output directory (results.json, log/, *.png)")
      ->required()
      ->check(OutputPath(false));
  run->add_flag("--no-render", a.no_render, "skip the off-screen pictures");
  run->add_flag("--quiet,-q", a.quiet, "no progress output");
  run->add_option("--seed", a.seed, "replace the scenario's seed (every random stream derives from it)")
      ->check(kSeedText);
  run->add_option("--set", a.overrides, "override a scenario key before loading: dotted.key=value (YAML value), repeatable");
  run->add_option("--set-file", a.set_files,
                  "overrides from a YAML file of dotted.key: value (waco tune's best.override.yaml), "
                  "applied before --set; repeatable")
      ->check(CLI::ExistingFile);
  const std::map<std::string, waco::runner::RobotKind> robots = {{"sim", waco::runner::RobotKind::kSim},
                                                                  {"hil", waco::runner::RobotKind::kHil},
                                                                  {"hardware", waco::runner::RobotKind::kHardware}};
  run->add_option("--robot", a.robot, "sim: in-process lockstep; hil: drivers against the device emulator in real time")
      ->transform(CLI::CheckedTransformer(robots, CLI::ignore_case));
  run->add_option("--hil-cut", a.cuts, "hil: the emulator silences DEVICE at SECONDS (DEVICE@SECONDS), repeatable");
  run->add_option("--hil-crash-at", a.hil_crash_at_s, "hil: the emulator dies at this simulated time")
      ->check(kSimulatedTime);
  run->add_flag("--resume", a.resume,
                "resume the mission of a run in --out that was killed or interrupted: its ended tasks are not run again");
  CLI::Option* live = run->add_flag("--live", a.live,
                                    "serve the run to Foxglove (WebSocket, foxglove.websocket.v1) on 127.0.0.1 while it runs");
  run->add_option("--live-port", a.live_port, "--live: the port (0: any free one; the bound port is printed on stderr)")
      ->check(CLI::Range(0, 65535))
      ->needs(live);
}

void AddEmulate(CLI::App& app, Args& a) {
  a.emu = app.add_subcommand("emulate", "serve a scenario's simulated devices over their wire protocols");
  CLI::App* e = a.emu;
  EmulateArgs& ea = a.emulate;
  e->add_option("scenario", a.scenario, "scenario YAML")->required()->check(CLI::ExistingFile);
  e->add_option("--rate", ea.rate, "simulated seconds per wall-clock second")->check(CLI::PositiveNumber);
  e->add_option("--duration", ea.duration_s, "stop after this much simulated time (default: the scenario's)")
      ->check(SecondsWithin(kMaxEmulateSeconds));
  e->add_option("--vlp16-udp", ea.vlp16, "where the VLP-16 data packets go (HOST:PORT)");
  e->add_option("--vlp16-position-udp", ea.vlp16_position, "where the VLP-16 position packets go");
  e->add_option("--imu-link", ea.imu_link, "symlink to the MTi's pseudo-terminal");
  e->add_option("--base-link", ea.base_link, "symlink to the motor controller's pseudo-terminal");
  e->add_option("--laser-link", ea.laser_link, "symlink to the laser head's pseudo-terminal");
  e->add_option("--arm-state-udp", ea.arm_state, "where the arm's state frames go");
  e->add_option("--arm-cmd-udp", ea.arm_cmd, "where the arm listens for commands (port 0: any)");
  e->add_option("--truth-tcp", ea.truth, "the ground-truth listener (port 0: any)");
  e->add_option("--cut", ea.cuts, "silence DEVICE at SECONDS (DEVICE@SECONDS), repeatable");
  e->add_option("--crash-at", ea.crash_at_s, "die at this simulated time, as if it crashed (link-loss tests)")
      ->check(kSimulatedTime);
  e->add_option("--vlp16-clock-offset-s", ea.vlp16_clock_offset_s, "the VLP-16's clock at simulated time 0 (s past the hour)")
      ->check(CLI::Range(0.0, 3600.0));
  e->add_option("--mti-clock-offset-s", ea.mti_clock_offset_s, "the MTi's SampleTimeFine at simulated time 0 (s of its day)")
      ->check(CLI::Range(0.0, 86400.0));
  e->add_flag("--free-run", ea.free_run, "start the clock at once (default: when a scoring client connects to --truth-tcp)");
  e->add_option("--seed", a.seed, "replace the scenario's seed")->check(kSeedText);
  e->add_option("--set", a.overrides, "override a scenario key: dotted.key=value, repeatable");
  e->add_flag("--quiet,-q", a.quiet, "no log output");
}

void AddTune(CLI::App& app, Args& a) {
  a.tune = app.add_subcommand("tune", "tune scenario values over batches of runs (NLopt; docs/tuning.md)");
  waco::tune::TuneOptions& o = a.tune_options;
  a.tune->add_option("tuning", o.tuning_path, "tuning YAML")->required()->check(CLI::ExistingFile);
  a.tune->add_option("--out,-o", o.out_dir, "output directory (tuning.sqlite, runs/, best.override.yaml, report.html)")
      ->required()
      ->check(OutputPath(false));
  const std::map<std::string, waco::tune::BackendKind> backends = {{"local", waco::tune::BackendKind::kLocal},
                                                                   {"slurm", waco::tune::BackendKind::kSlurm}};
  a.tune->add_option("--backend", o.backend, "local: worker processes here; slurm: sbatch --array jobs")
      ->transform(CLI::CheckedTransformer(backends, CLI::ignore_case));
  a.tune->add_option("--workers", a.tune_workers, "parallel runs (local; slurm: array throttle); default: the file's")
      ->check(CLI::Range(1, 1024));
  a.tune->add_option("--partition", o.slurm_partition, "slurm: sbatch --partition (replaces the file's)");
  a.tune->add_option("--time-limit", o.slurm_time_limit, "slurm: sbatch --time per run (replaces the file's)");
  a.tune->add_option("--sbatch-option", o.slurm_sbatch_options,
                     "slurm: one more sbatch argument (e.g. --account=abc), repeatable, after the file's");
  a.tune->add_flag("--resume", o.resume, "continue the tuning in --out: stored runs are not run again");
  a.tune->add_flag("--json", a.json, "one JSON object on stdout at the end (best_objective, evaluations, runs)");
}

void AddReplay(CLI::App& app, Args& a) {
  a.replay = app.add_subcommand("replay", "re-run the stack on a run's recorded hal streams (docs/logs.md)");
  waco::runner::ReplayOptions& o = a.replay_options;
  a.replay->add_option("log", o.mcap_path, "run.mcap of a run")->required()->check(CLI::ExistingFile);
  a.replay->add_option("--out,-o", o.out_dir, "output directory (results.json)")->required()->check(OutputPath(false));
  const std::map<std::string, waco::runner::ReplayStack> stacks = {{"estimator", waco::runner::ReplayStack::kEstimator},
                                                                    {"full", waco::runner::ReplayStack::kFull}};
  a.replay->add_option("--stack", o.stack, "what runs on the log: estimator, or full (a mission's whole stack)")
      ->transform(CLI::CheckedTransformer(stacks, CLI::ignore_case));
  a.replay->add_option("--scenario", o.scenario_file, "the stack's scenario (default: the one the log names)")
      ->check(CLI::ExistingFile);
  a.replay->add_option("--rate", o.rate, "paced: simulated seconds per wall-clock second (default: lockstep)")
      ->check(CLI::PositiveNumber);
  a.replay->add_flag("--quiet,-q", a.quiet, "no progress output");
}

void AddOthers(CLI::App& app, Args& a) {
  a.validate = app.add_subcommand("validate", "check a scenario file without running it");
  a.validate->add_option("scenario", a.scenario, "scenario YAML")->required()->check(CLI::ExistingFile);
  a.bench = app.add_subcommand("bench", "print speed figures measured on this machine");
  a.bench->add_option("what", a.what, "sim | localization | hal | planning | mpc | hil | tune")
      ->required()
      ->check(CLI::IsMember({"sim", "localization", "hal", "planning", "mpc", "hil", "tune"}));
  a.bench->add_option("--runs", a.tune_runs, "tune: runs per worker count")->check(CLI::Range(1, 100));
  a.bench->add_flag("--json", a.json, "one JSON object on stdout");
  a.bench->add_option("--sim-seconds", a.sim_seconds,
                      "simulated time of the real-time-factor run (mpc: closed-loop time; hil: live seconds)")
      ->check(SecondsWithin(kMaxBenchSeconds));
  a.bench->add_option("--queries", a.queries, "planning: RRT* queries timed")->check(CLI::Range(1, 1000));
  a.bench->add_option("--ipopt-samples", a.ipopt_samples, "mpc: cycles also solved by IPOPT (0: none)")
      ->check(CLI::Range(0, 100));
  a.check = app.add_subcommand("check", "compare a results.json with a committed reference");
  a.check->add_option("results", a.out, "results.json of a run")->required()->check(CLI::ExistingFile);
  a.check->add_option("--reference,-r", a.reference, "reference JSON (scenarios/reference/)")
      ->required()
      ->check(CLI::ExistingFile);
  a.report = app.add_subcommand("report", "write DIR/report.html (self-contained) from a run directory");
  a.report->add_option("dir", a.report_dir, "run directory holding results.json and *.png")
      ->required()
      ->check(CLI::ExistingDirectory);
  a.site = app.add_subcommand("site", "inspect a site file");
  a.site->require_subcommand(1);
  a.site_info = a.site->add_subcommand("info", "list what a site loaded as: components, storeys, doors, warnings");
  a.site_info->add_option("site", a.site_file, "site YAML")->required()->check(CLI::ExistingFile);
  a.site_info->add_flag("--json", a.json, "one JSON object on stdout");
  a.mjcf = app.add_subcommand("export-mjcf", "write the generated MuJoCo model of a scenario");
  a.mjcf->add_option("scenario", a.scenario, "scenario YAML")->required()->check(CLI::ExistingFile);
  a.mjcf->add_option("--out,-o", a.out, "output MJCF file")->required()->check(OutputPath(true));
}

int Dispatch(const Args& a) {
  // A run or the emulator ends on SIGINT/SIGTERM through its loop (robot
  // deactivated, results written); other commands keep the default.
  if (*a.run || *a.emu) waco::runner::InstallStopSignals();
  if (*a.run) {
    std::vector<std::string> overrides;
    for (const auto& f : a.set_files)
      for (auto& o : waco::tune::ReadOverrideFile(f)) overrides.push_back(std::move(o));
    overrides.insert(overrides.end(), a.overrides.begin(), a.overrides.end());
    return CmdRun(a.scenario, a.out, a.no_render, a.quiet, a.seed, overrides, a.robot, a.cuts, a.hil_crash_at_s,
                  a.resume, a.live ? std::optional<int>(a.live_port) : std::nullopt);
  }
  if (*a.replay) {
    waco::runner::ReplayOptions o = a.replay_options;
    if (a.replay->count("--rate") > 0) o.pace = waco::runner::ReplayPace::kWallClock;
    o.progress = !a.quiet;
    const nlohmann::json r = waco::runner::RunReplay(o);
    const auto line = [](const char* what, const nlohmann::json& c) {
      std::printf("  %s: %llu compared, %llu identical%s\n", what,
                  static_cast<unsigned long long>(c["compared"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(c["identical"].get<std::uint64_t>()),
                  c["bit_identical"].get<bool>() ? " (bit for bit)" : "");
    };
    std::printf("replayed %.1f s of %s at %.1fx real time\n", r["replay"]["sim_time_s"].get<double>(),
                o.mcap_path.c_str(), r["replay"]["speed_sim_s_per_wall_s"].get<double>());
    line("estimates", r["replay"]["estimate"]);
    if (r["replay"].contains("commands")) line("commands", r["replay"]["commands"]);
    return 0;
  }
  if (*a.tune) {
    waco::tune::TuneOptions o = a.tune_options;
    if (a.tune_workers > 0) o.workers = a.tune_workers;
    return CmdTune(o, a.json);
  }
  if (*a.emu) {
    if (a.quiet) spdlog::set_level(spdlog::level::warn);
    return CmdEmulate(a.scenario, a.seed, a.overrides, a.emulate);
  }
  if (*a.validate) return CmdValidate(a.scenario);
  if (*a.site_info) return CmdSiteInfo(a.site_file, a.json);
  if (*a.mjcf) return CmdExportMjcf(a.scenario, a.out);
  if (*a.check) return CmdCheck(a.out, a.reference);
  if (*a.report) {
    waco::runner::WriteReport(a.report_dir);
    std::printf("wrote %s/report.html\n", a.report_dir.c_str());
    return 0;
  }
  waco::runner::BenchOptions opt;
  opt.sim_seconds = a.sim_seconds;
  opt.planning_queries = a.queries;
  opt.mpc_ipopt_samples = a.ipopt_samples;
  return CmdBench(a.what, opt, a.json, a.tune_runs);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"waco-twin: digital twin and autonomy stack of the Waco construction robot"};
  app.require_subcommand(1);
  Args a;
  AddRun(app, a);
  AddEmulate(app, a);
  AddOthers(app, a);
  AddTune(app, a);
  AddReplay(app, a);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors (a missing file, a bad flag) share exit code 2 with
    // configuration errors; --help exits 0.
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return Dispatch(a);
  } catch (const waco::common::ConfigError& e) {
    std::fprintf(stderr, "waco: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "waco: error: %s\n", e.what());
    return 1;
  }
}
