// SlurmBackend against a real single-node Slurm (scripts/slurm-local.sh, in a
// fresh temporary folder on ports of its own, taken down by the guard also when
// a check fails): runs that succeed, one that fails on purpose (retried, since
// it leaves no results.json, then reported failed), one whose array task this
// test cancels while it runs (lost, then retried and ok), a batch that runs out
// of its time limit (lost, job cancelled), and sbatch refusing a partition.
// The spec and parameter checks need no cluster.
#include <gtest/gtest.h>

#include <stdlib.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "waco/tune/slurm_backend.hpp"

namespace waco::tune {
namespace {

namespace fs = std::filesystem;

// Ports of this test's cluster: neither Slurm's defaults (a developer's own
// cluster) nor tune.slurm_matches_local's, which ctest may run at the same time.
constexpr const char* kCtldPort = "16917";
constexpr const char* kNodePort = "16918";
constexpr double kWatchPeriodS = 0.1;
constexpr double kDrainS = 10.0;   // Slurm's KillWait is 30 s, but a run ends on SIGTERM at once

std::string Shell(const std::string& command, int* status = nullptr) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) throw std::runtime_error("popen: " + command);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  const int rc = ::pclose(pipe.release());
  if (status) *status = rc;
  return out;
}

std::string TempFolder(const char* stem) {
  std::string tmpl = std::string("/tmp/") + stem + ".XXXXXX";
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp " + tmpl);
  return tmpl;
}

// The cluster for one test: up in the constructor, down in the destructor.
class LocalCluster {
 public:
  LocalCluster() : dir_(TempFolder("waco-slurm-test")) {
    script_ = std::string(WACO_SOURCE_DIR) + "/scripts/slurm-local.sh";
    int status = 0;
    const std::string out = Shell(Env() + " " + script_ + " up " + dir_ + " 2>&1", &status);
    if (status != 0) {
      Down();
      throw std::runtime_error("slurm-local.sh up failed:\n" + out);
    }
    ::setenv("SLURM_CONF", (dir_ + "/etc/slurm.conf").c_str(), 1);
  }
  ~LocalCluster() {
    Down();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const std::string& dir() const { return dir_; }

 private:
  std::string Env() const {
    return std::string("WACO_SLURM_CTLD_PORT=") + kCtldPort + " WACO_SLURM_NODE_PORT=" + kNodePort;
  }
  void Down() const { Shell(Env() + " " + script_ + " down " + dir_ + " 2>&1"); }
  std::string dir_, script_;
};

std::string Smoke() { return std::string(WACO_SOURCE_DIR) + "/scenarios/smoke.yaml"; }

SlurmParams Params(const std::string& work) {
  SlurmParams p;
  p.waco_binary = WACO_EXE;
  p.work_dir = work + "/slurm";
  p.poll_s = 0.2;
  p.marker_grace_s = 1.0;
  p.batch_timeout_s = 240.0;
  p.time_limit = "00:05:00";
  return p;
}

RunSpec Spec(const std::string& work, const std::string& key, std::uint64_t seed, std::vector<std::string> overrides) {
  return RunSpec{key, Smoke(), seed, std::move(overrides), work + "/runs/" + key};
}

// A run of about 5 s: the smoke scene standing still for 150 simulated seconds.
std::vector<std::string> LongRun() { return {"driver=[{action: stop, duration_s: 150}]", "duration_s=151"}; }

// Kills array task `task` (of whichever job has it) the first time squeue
// shows it running: what a failed node looks like.
class CancelWhenRunning {
 public:
  explicit CancelWhenRunning(int task) : thread_([this, task] { Watch(task); }) {}
  ~CancelWhenRunning() {
    stop_ = true;
    thread_.join();
  }
  bool cancelled() const { return cancelled_; }
  // The scancel command and what it printed.
  std::string scancel_output() const {
    std::lock_guard<std::mutex> lock(mu_);
    return scancel_output_;
  }

 private:
  // Kills every process of the task (the batch shell too, so no exit marker
  // is written) with SIGKILL, as a failed node would, and repeats it while the
  // same job still shows running: a signal sent while Slurm is still launching
  // the task reaches nothing (`scancel` without a signal let the run finish,
  // under load, in a clean-clone CI of feb24b6). %A is the element's own job id.
  void Watch(int task) {
    std::string job;
    while (!stop_) {
      std::string running;
      std::istringstream lines(Shell("squeue -h -t R -o '%A %K' 2>/dev/null"));
      for (std::string a, k; lines >> a >> k;)
        if (k == std::to_string(task) && (job.empty() || a == job)) running = a;
      if (running.empty() && !job.empty()) return;   // the killed job has ended
      if (!running.empty()) {
        job = running;
        const std::string said = Shell("scancel --signal=KILL --full " + job + " 2>&1");
        {
          std::lock_guard<std::mutex> lock(mu_);
          scancel_output_ += "scancel --signal=KILL --full " + job + ": '" + said + "'; ";
        }
        cancelled_ = true;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(kWatchPeriodS));
    }
  }
  std::atomic<bool> stop_{false}, cancelled_{false};
  mutable std::mutex mu_;
  std::string scancel_output_;
  std::thread thread_;   // last: starts once the members above exist
};

// True when the queue is empty within kDrainS (a cancelled job completes
// asynchronously: scancel returns before its tasks have ended).
bool QueueDrains() {
  const auto t0 = std::chrono::steady_clock::now();
  while (!Shell("squeue -h -o %i").empty()) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(kDrainS)) return false;
    std::this_thread::sleep_for(std::chrono::duration<double>(kWatchPeriodS));
  }
  return true;
}

TEST(SlurmBackend, RejectsBadParamsAndSpecsBeforeSubmitting) {
  const std::string work = TempFolder("waco-slurm-unit");
  SlurmParams p = Params(work);
  p.waco_binary = "build/apps/waco";
  EXPECT_THROW(SlurmBackend{p}, std::invalid_argument);
  p = Params(work);
  p.poll_s = 0.0;
  EXPECT_THROW(SlurmBackend{p}, std::invalid_argument);
  p = Params(work);
  p.waco_binary = work;   // a folder, not an executable
  EXPECT_THROW(SlurmBackend{p}, std::invalid_argument);

  SlurmBackend backend(Params(work));
  const auto expect_rejected = [&](std::vector<RunSpec> specs, const std::string& what) {
    try {
      backend.RunBatch(specs, nullptr);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_rejected({Spec(work, "a", 1, {}), Spec(work, "a", 2, {})}, "key appears twice");
  RunSpec relative = Spec(work, "r", 1, {});
  relative.scenario = "scenarios/smoke.yaml";
  expect_rejected({relative}, "is not absolute");
  RunSpec same_out = Spec(work, "b", 1, {});
  same_out.key = "c";
  expect_rejected({Spec(work, "b", 1, {}), same_out}, "another spec's too");
  expect_rejected({Spec(work, "n", 1, {"name=two\nlines"})}, "holds a newline");
  EXPECT_FALSE(fs::exists(Params(work).work_dir + "/batch-0000/run.sh")) << "nothing is written for a rejected batch";
  fs::remove_all(work);
}

TEST(SlurmBackend, TakesEveryOptionOfTheTuningFile) {
  SlurmOptions o;
  o.partition = "short";
  o.time_limit = "01:00:00";
  o.cpus_per_task = 3;
  o.sbatch_options = {"--account=x", "--mem=1G"};
  o.retries = 4;
  o.poll_s = 7.0;
  o.batch_timeout_s = 99.0;
  o.marker_grace_s = 42.0;
  const SlurmParams p = MakeSlurmParams(o, "/opt/waco", "/shared/out/slurm");
  EXPECT_EQ(p.waco_binary, "/opt/waco");
  EXPECT_EQ(p.work_dir, "/shared/out/slurm");
  EXPECT_EQ(p.partition, "short");
  EXPECT_EQ(p.time_limit, "01:00:00");
  EXPECT_EQ(p.cpus_per_task, 3);
  EXPECT_EQ(p.sbatch_options, o.sbatch_options);
  EXPECT_EQ(p.retries, 4);
  EXPECT_EQ(p.poll_s, 7.0);
  EXPECT_EQ(p.batch_timeout_s, 99.0);
  EXPECT_EQ(p.marker_grace_s, 42.0);
  EXPECT_NO_THROW(p.Validate());
}

TEST(SlurmBackend, RunsRetriesAndReportsEachRunOnARealCluster) {
  LocalCluster cluster;
  const std::string work = cluster.dir() + "/work";
  SlurmBackend backend(Params(work));
  const std::vector<RunSpec> specs = {
      Spec(work, "ok_a", 1, {}),
      Spec(work, "ok_b", 2, {}),
      Spec(work, "bad", 1, {"no_such_key=1"}),   // waco run refuses it: exit 2, no results.json
      Spec(work, "cancelled", 3, LongRun()),
  };
  std::vector<BatchProgress> seen;
  std::vector<std::string> ended;
  std::vector<RunOutcome> out;
  std::string scancel_said;
  {
    CancelWhenRunning cancel(3);
    out = backend.RunBatch(specs, [&](const BatchProgress& p) {
      seen.push_back(p);
      ASSERT_NE(p.ended, nullptr);
      ended.push_back(p.ended->key);
    });
    EXPECT_TRUE(cancel.cancelled()) << "task 3 was never seen running";
    scancel_said = cancel.scancel_output();
  }
  ASSERT_EQ(out.size(), specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) EXPECT_EQ(out[i].key, specs[i].key);
  for (const std::size_t i : {0u, 1u}) {
    EXPECT_EQ(out[i].state, RunState::kOk) << out[i].error;
    EXPECT_EQ(out[i].exit_code, 0);
    EXPECT_EQ(out[i].attempts, 1);
    EXPECT_GT(out[i].wall_s, 0.0);
    EXPECT_EQ(out[i].results_path, specs[i].out_dir + "/results.json");
    EXPECT_TRUE(fs::is_regular_file(out[i].results_path));
  }
  EXPECT_EQ(out[2].state, RunState::kFailed);
  EXPECT_EQ(out[2].exit_code, 2);
  EXPECT_EQ(out[2].attempts, 3) << "a run that leaves no results.json is retried (retries = 2)";
  EXPECT_NE(out[2].error.find("exit code 2"), std::string::npos) << out[2].error;
  EXPECT_NE(out[2].error.find("no_such_key"), std::string::npos) << "the error carries the run's stderr: " << out[2].error;
  EXPECT_TRUE(out[2].results_path.empty());
  EXPECT_EQ(out[3].state, RunState::kOk) << "the cancelled task is lost, then retried: " << out[3].error;
  EXPECT_EQ(out[3].attempts, 2) << scancel_said;
  ASSERT_EQ(seen.size(), specs.size()) << "progress once per run, when it ends for good";
  EXPECT_EQ(seen.back().done, 4u);
  EXPECT_EQ(seen.back().failed, 1u);
  EXPECT_EQ(seen.back().total, 4u);
  EXPECT_EQ(std::set<std::string>(ended.begin(), ended.end()).size(), 4u);
  EXPECT_EQ(Shell("squeue -h -o %i"), "") << "nothing left in the queue";

  // A batch that outlives its time limit: lost, and its job cancelled.
  SlurmParams tight = Params(work);
  tight.batch_timeout_s = 2.0;
  tight.retries = 0;
  SlurmBackend impatient(tight);
  const auto timed_out = impatient.RunBatch({Spec(work, "slow", 4, LongRun())}, nullptr);
  ASSERT_EQ(timed_out.size(), 1u);
  EXPECT_EQ(timed_out[0].state, RunState::kLost);
  EXPECT_NE(timed_out[0].error.find("time limit ran out"), std::string::npos) << timed_out[0].error;
  EXPECT_TRUE(QueueDrains()) << "the timed-out job was cancelled";

  // A caller that throws from `progress` (the store failing) stops the batch:
  // the exception comes through and the job still running is cancelled.
  SlurmBackend stopped(Params(work));
  EXPECT_THROW(stopped.RunBatch({Spec(work, "quick", 5, {}), Spec(work, "long", 6, LongRun())},
                                [](const BatchProgress&) { throw std::runtime_error("the store is full"); }),
               std::runtime_error);
  EXPECT_TRUE(QueueDrains()) << "the stopped batch's job was cancelled";

  // sbatch's own refusal comes back with its message.
  SlurmParams wrong = Params(work);
  wrong.partition = "no_such_partition";
  SlurmBackend misdirected(wrong);
  try {
    misdirected.RunBatch({Spec(work, "nowhere", 1, {})}, nullptr);
    ADD_FAILURE() << "sbatch accepted a partition that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("sbatch failed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("partition"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace waco::tune
