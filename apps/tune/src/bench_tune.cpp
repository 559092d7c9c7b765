// `waco bench tune`: local backend throughput with 1 and 2 workers; with a
// Slurm cluster configured, the Slurm backend's overhead per run.
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "waco/common/data_path.hpp"
#include "waco/tune/local_backend.hpp"
#include "waco/tune/slurm_backend.hpp"
#include "waco/tune/store.hpp"
#include "waco/tune/tune.hpp"

namespace waco::tune {

namespace {
// A mission of a few seconds' wall time: the MPC reaching wall A (18 s simulated).
constexpr const char* kBenchScenario = "scenarios/mpc_reach_wall.yaml";
constexpr std::uint64_t kFirstSeed = 1;
constexpr double kSecondsPerMinute = 60.0;
constexpr double kSlurmBenchPollS = 0.2;   // the backend's wait granularity, part of what is measured

std::string LoadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string one, five, fifteen;
  f >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// The bench's batch through `backend`, at most `parallel` runs at once, its runs
// in dir/<tag>/. idle_slot_per_run_s: (wall x parallel - the runs' own wall
// times) / runs, the time a slot waited on the backend rather than ran a run.
nlohmann::json Timed(Backend& backend, const std::string& dir, const std::string& tag, int runs, int parallel) {
  std::vector<RunSpec> specs;
  for (int i = 0; i < runs; ++i) {
    RunSpec s;
    s.scenario = common::DataPath(kBenchScenario);
    s.seed = kFirstSeed + static_cast<std::uint64_t>(i);
    s.key = RunKey(s.scenario, s.seed, s.overrides);
    s.out_dir = dir + "/" + tag + "/" + s.key;
    specs.push_back(s);
  }
  const std::string load = LoadAverage();
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<RunOutcome> out = backend.RunBatch(specs, nullptr);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int ok = 0;
  double run_wall_s = 0;
  for (const RunOutcome& o : out) {
    ok += o.state == RunState::kOk;
    run_wall_s += o.wall_s;
  }
  return {{"backend", backend.Name()}, {"runs", runs},
          {"runs_ok", ok},             {"wall_s", wall_s},
          {"runs_per_minute", runs * kSecondsPerMinute / wall_s},
          {"mean_run_wall_s", run_wall_s / runs},
          {"idle_slot_per_run_s", (wall_s * std::min(parallel, runs) - run_wall_s) / runs},
          {"load_average_before", load}};
}

nlohmann::json TimedLocal(const std::string& waco_exe, const std::string& dir, int workers, int runs) {
  LocalBackendParams p;
  p.waco_exe = waco_exe;
  p.workers = workers;
  LocalBackend backend(p);
  nlohmann::json r = Timed(backend, dir, "w" + std::to_string(workers), runs, workers);
  r["workers"] = workers;
  return r;
}

// With a Slurm cluster configured (SLURM_CONF, e.g. from scripts/slurm-local.sh
// up): the same batch as one array job, at most `workers` tasks at once, and its
// overhead per run over the local backend with as many workers.
nlohmann::json TimedSlurm(const std::string& waco_exe, const std::string& dir, int workers, int runs,
                          const nlohmann::json& local) {
  SlurmParams p;
  p.waco_binary = waco_exe;
  p.work_dir = dir + "/slurm";
  p.max_parallel = workers;
  p.poll_s = kSlurmBenchPollS;
  SlurmBackend backend(p);
  nlohmann::json r = Timed(backend, dir, "slurm_runs", runs, workers);
  r["max_parallel"] = workers;
  r["poll_s"] = p.poll_s;
  // Both measures: the wall-clock difference (sensitive to the machine's other
  // load) and the idle slot time's difference (the runs' own time taken out).
  r["overhead_per_run_s"] = (r["wall_s"].get<double>() - local["wall_s"].get<double>()) / runs;
  r["idle_overhead_per_run_s"] =
      r["idle_slot_per_run_s"].get<double>() - local["idle_slot_per_run_s"].get<double>();
  return r;
}

}  // namespace

nlohmann::json BenchTune(const std::string& waco_exe, int runs) {
  if (runs < 1) throw std::invalid_argument("bench tune: runs must be >= 1");
  std::string tmpl = (std::filesystem::temp_directory_path() / "waco-bench-tune-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error(tmpl + ": cannot make a temporary folder");
  nlohmann::json r;
  try {
    const nlohmann::json one = TimedLocal(waco_exe, tmpl, 1, runs);
    const nlohmann::json two = TimedLocal(waco_exe, tmpl, 2, runs);
    r = {{"scenario", kBenchScenario},
         {"cores", std::thread::hardware_concurrency()},
         {"one_worker", one},
         {"two_workers", two},
         {"speedup_2_vs_1", two["runs_per_minute"].get<double>() / one["runs_per_minute"].get<double>()},
         {"note", "wall-clock throughput; other processes on this machine slow it (see load_average_before)"}};
    const char* slurm_conf = std::getenv("SLURM_CONF");
    r["slurm"] = slurm_conf ? TimedSlurm(waco_exe, tmpl, 2, runs, two)
                            : nlohmann::json("not measured: no SLURM_CONF (eval \"$(scripts/slurm-local.sh up)\" first)");
  } catch (...) {
    std::filesystem::remove_all(tmpl);
    throw;
  }
  std::filesystem::remove_all(tmpl);
  return r;
}

}  // namespace waco::tune
