#include "waco/tune/slurm_backend.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <cerrno>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "waco/common/config.hpp"
#include "waco/common/io.hpp"
#include "waco/runner/input_file.hpp"
#include "waco/runner/run.hpp"
#include "waco/tune/local_backend.hpp"

extern char** environ;

namespace waco::tune {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kMinPollS = 0.05;              // faster polling only loads the controller
constexpr double kMaxPollS = 600.0;             // slower would leave a finished batch waiting for minutes
constexpr double kToolWaitStepS = 0.005;        // how often a running sbatch/squeue is checked
constexpr std::size_t kErrorTailBytes = 600;    // of a task's stderr, in its outcome's error
constexpr std::size_t kToolOutputBytes = 1 << 16;   // of sbatch's or squeue's output: far more than they print
constexpr int kMaxBatchFolders = 100000;        // batch-NNNN under work_dir
constexpr const char* kScriptName = "run.sh";

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string TrimEnd(std::string t) {
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  return t;
}

// The last `bytes` of a file ("..." first when cut), without trailing blanks;
// "" when it cannot be read. A run's stderr may be long: only its end is read.
std::string ReadTail(const std::string& path, std::size_t bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - static_cast<std::streamoff>(bytes));
  in.seekg(from);
  std::string text(static_cast<std::size_t>(size - from), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  return TrimEnd((from > 0 ? "..." : "") + text);
}

// A single-quoted shell word.
std::string ShellWord(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct ToolResult {
  int exit_code = -1;      // 128 + signal when killed
  bool timed_out = false;
  std::string output;      // stdout and stderr, interleaved
};

// Runs a Slurm command (found on PATH) with stdout and stderr into `log_path`,
// killed after `timeout_s`. Throws std::runtime_error when it cannot start.
ToolResult RunTool(const std::vector<std::string>& argv, const std::string& log_path, double timeout_s) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(rc) +
                             " (is Slurm installed and on PATH? on a cluster: `module load slurm`)");
  ToolResult r;
  const auto t0 = Clock::now();
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) throw std::runtime_error(argv[0] + ": waitpid: " + std::strerror(errno));
    if (SecondsSince(t0) > timeout_s) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(kToolWaitStepS));
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.output = ReadTail(log_path, kToolOutputBytes);
  return r;
}

// The array task script. Placeholder: @BATCH@ (a shell word).
constexpr const char* kScriptTemplate = R"SH(#!/bin/bash
# Written by waco tune's Slurm backend (apps/tune/src/slurm_backend.cpp). Array
# task i runs the `waco run` command line in spec_<i>.args (one argument per
# line) and writes exit_<i>.<job> last, atomically:
# "<exit code> <wall s> <host> <start, Unix s>".
batch=@BATCH@
task="${SLURM_ARRAY_TASK_ID:?run.sh runs as a Slurm array task}"
job="${SLURM_ARRAY_JOB_ID:?run.sh runs as a Slurm array task}"
spec="$batch/spec_$task.args"
t0=$(date +%s.%N)
if [ -r "$spec" ]; then
  args=()
  while IFS= read -r line || [ -n "$line" ]; do args+=("$line"); done <"$spec"
  "${args[@]}"
  code=$?
else
  echo "run.sh: cannot read $spec on $(hostname): is $batch on a file system this node shares?" >&2
  code=127
fi
t1=$(date +%s.%N)
marker="$batch/exit_$task.$job"
printf '%s %s %s %s\n' "$code" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')" "$(hostname)" "$t0" \
  >"$marker.tmp" && mv -f "$marker.tmp" "$marker"
exit "$code"
)SH";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// "0-3,7,9-10" (and "%K" with a throttle) for sbatch --array.
std::string ArrayList(const std::vector<std::size_t>& indices, int max_parallel) {
  std::string out;
  for (std::size_t k = 0; k < indices.size();) {
    std::size_t end = k;
    while (end + 1 < indices.size() && indices[end + 1] == indices[end] + 1) ++end;
    if (!out.empty()) out += ",";
    out += std::to_string(indices[k]);
    if (end > k) out += "-" + std::to_string(indices[end]);
    k = end + 1;
  }
  if (max_parallel > 0) out += "%" + std::to_string(max_parallel);
  return out;
}

void CheckSpecs(const std::vector<RunSpec>& specs) {
  std::set<std::string> keys, outs;
  for (const auto& s : specs) {
    const std::string at = "RunSpec '" + s.key + "': ";
    if (s.key.empty()) throw std::invalid_argument("RunSpec with out_dir '" + s.out_dir + "': key is empty");
    if (!keys.insert(s.key).second) throw std::invalid_argument(at + "key appears twice in the batch");
    if (!fs::path(s.scenario).is_absolute()) throw std::invalid_argument(at + "scenario '" + s.scenario + "' is not absolute");
    if (!fs::path(s.out_dir).is_absolute()) throw std::invalid_argument(at + "out_dir '" + s.out_dir + "' is not absolute");
    if (!outs.insert(fs::path(s.out_dir).lexically_normal().string()).second)
      throw std::invalid_argument(at + "out_dir '" + s.out_dir + "' is another spec's too");
    for (const auto& a : RunCommand("waco", s))
      if (a.find('\n') != std::string::npos) throw std::invalid_argument(at + "argument '" + a + "' holds a newline");
  }
}

// A new folder work_dir/batch-NNNN (the first free number: a resumed tuning
// never reuses an earlier batch's files).
std::string MakeBatchFolder(const std::string& work_dir) {
  common::MakeDirectories(work_dir);
  for (int n = 0; n < kMaxBatchFolders; ++n) {
    char name[32];
    std::snprintf(name, sizeof(name), "batch-%04d", n);
    const std::string path = work_dir + "/" + name;
    if (::mkdir(path.c_str(), 0755) == 0) return path;
    if (errno != EEXIST) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  }
  throw std::runtime_error(work_dir + ": " + std::to_string(kMaxBatchFolders) + " batch folders already: clean it up");
}

void WriteBatchFiles(const std::string& folder, const std::string& waco, const std::vector<RunSpec>& specs) {
  const std::string script = Replace(kScriptTemplate, "@BATCH@", ShellWord(folder));
  const std::string script_path = folder + "/" + kScriptName;
  common::WriteFileAtomic(script_path, script);
  fs::permissions(script_path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                   fs::perms::others_read | fs::perms::others_exec);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    std::string lines;
    for (const auto& a : RunCommand(waco, specs[i])) lines += a + "\n";
    common::WriteFileAtomic(folder + "/spec_" + std::to_string(i) + ".args", lines);
  }
}

// Clears what an earlier attempt (or an earlier tuning) left in a run's out_dir,
// when it is a waco run's folder; anything else is left for `waco run` to refuse.
void ClearOutDir(const RunSpec& spec) {
  std::error_code ec;
  const fs::path out(spec.out_dir);
  if (fs::exists(out / "results.json", ec) || fs::exists(out / runner::kRunMarker, ec)) {
    fs::remove_all(out, ec);
    if (ec) throw std::runtime_error("RunSpec '" + spec.key + "': cannot clear " + spec.out_dir + ": " + ec.message());
  }
  common::MakeDirectories(out.parent_path().string());
}

struct Marker {
  int exit_code = -1;
  double wall_s = 0.0;
  std::string host;
};

bool ReadMarker(const std::string& path, Marker* m) {
  std::ifstream in(path);
  return static_cast<bool>(in >> m->exit_code >> m->wall_s >> m->host);
}

// A results.json that parses as an object (what LocalBackend calls readable).
bool ResultsReadable(const std::string& path, std::string* why) {
  try {
    return runner::ReadJsonFile(path).is_object();
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
}

// One RunBatch: the batch folder, the attempts, and every spec's outcome.
class BatchRun {
 public:
  BatchRun(const SlurmParams& p, const std::vector<RunSpec>& specs,
           const std::function<void(const BatchProgress&)>& progress, long* last_job_id)
      : p_(p), specs_(specs), progress_fn_(progress), last_job_id_(last_job_id), out_(specs.size()),
        deadline_(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(p.batch_timeout_s))) {
    progress_.total = specs.size();
    for (std::size_t i = 0; i < specs.size(); ++i) out_[i].key = specs[i].key;
  }

  std::vector<RunOutcome> Run() {
    folder_ = MakeBatchFolder(p_.work_dir);
    WriteBatchFiles(folder_, p_.waco_binary, specs_);
    std::vector<std::size_t> pending(specs_.size());
    for (std::size_t i = 0; i < pending.size(); ++i) pending[i] = i;
    for (int attempt = 1; !pending.empty(); ++attempt) {
      if (Clock::now() > deadline_) {
        for (const auto i : pending) Lost(i, 0, TimeoutText(), true);
        break;
      }
      pending = RunAttempt(pending, attempt);
    }
    return out_;
  }

 private:
  std::string TimeoutText() const {
    return "the batch's time limit ran out (batch_timeout_s = " + common::NumberText(p_.batch_timeout_s) + " s)";
  }
  std::string TaskFile(std::size_t i, long job, const char* what) const {
    return folder_ + "/" + what + std::to_string(i) + "." + std::to_string(job);
  }
  std::string Where(std::size_t i, long job) const {
    return "array task " + std::to_string(i) + " of job " + std::to_string(job) + ", attempt " +
           std::to_string(out_[i].attempts) + ", files " + folder_;
  }
  std::string StderrTail(std::size_t i, long job) const {
    const std::string tail = ReadTail(TaskFile(i, job, "task_") + ".err", kErrorTailBytes);
    return tail.empty() ? "" : "; stderr: " + tail;
  }

  void Finish(std::size_t i) {
    ++progress_.done;
    if (out_[i].state != RunState::kOk) ++progress_.failed;
    progress_.ended = &out_[i];
    if (progress_fn_) progress_fn_(progress_);
    progress_.ended = nullptr;
  }

  // A task's marker arrived. Returns true when the run is to be tried again.
  bool Reported(std::size_t i, long job, const Marker& m, bool last) {
    RunOutcome& o = out_[i];
    const std::string results = specs_[i].out_dir + "/results.json";
    std::error_code ec;
    bool exists = false, has_results = false;
    std::string unreadable;
    const auto look = [&] {
      unreadable.clear();
      exists = fs::exists(results, ec);
      has_results = exists && ResultsReadable(results, &unreadable);
    };
    look();
    // The marker may show before the results.json written ahead of it (an NFS
    // client's cached "no such file"): a run that exited 0 gets marker_grace_s.
    for (const auto t0 = Clock::now(); m.exit_code == 0 && !has_results && SecondsSince(t0) < p_.marker_grace_s;) {
      std::this_thread::sleep_for(std::chrono::duration<double>(p_.poll_s));
      look();
    }
    o.exit_code = m.exit_code;
    o.wall_s = m.wall_s;
    o.results_path = exists ? results : "";
    if (m.exit_code == 0 && has_results) {
      o.state = RunState::kOk;
      o.error.clear();
      Finish(i);
      return false;
    }
    o.state = RunState::kFailed;
    o.error = (m.exit_code == 0 ? "exited 0 but left no readable results.json" + (unreadable.empty() ? "" : ": " + unreadable)
                                : "exit code " + std::to_string(m.exit_code)) +
              " on " + m.host + " (" + Where(i, job) + ")" + StderrTail(i, job);
    if (!has_results && !last) {
      spdlog::warn("slurm: run '{}' crashed, trying again: {}", o.key, o.error);
      return true;
    }
    Finish(i);
    return false;
  }

  bool Lost(std::size_t i, long job, const std::string& why, bool last) {
    RunOutcome& o = out_[i];
    o.state = RunState::kLost;
    o.exit_code = -1;
    o.wall_s = 0.0;
    o.results_path.clear();
    o.error = why + (job > 0 ? " (" + Where(i, job) + ")" + StderrTail(i, job) : "");
    if (!last) {
      spdlog::warn("slurm: run '{}' lost, trying again: {}", o.key, o.error);
      return true;
    }
    Finish(i);
    return false;
  }

  std::vector<std::size_t> RunAttempt(const std::vector<std::size_t>& pending, int attempt);
  std::vector<std::size_t> Wait(long job, const std::vector<std::size_t>& pending, bool last);
  long Submit(const std::vector<std::size_t>& indices, int attempt);
  enum class Queue { kQueued, kGone, kUnknown };
  Queue InQueue(long job);
  void Cancel(long job);

  const SlurmParams& p_;
  const std::vector<RunSpec>& specs_;
  const std::function<void(const BatchProgress&)>& progress_fn_;
  long* last_job_id_;
  std::vector<RunOutcome> out_;
  Clock::time_point deadline_;
  std::string folder_;
  BatchProgress progress_;
};

// Submits `pending` and waits for it; returns the runs to try again. Whatever
// throws meanwhile (the progress callback, a file system error) cancels the job
// first: no array is left running for a tuning that stopped.
std::vector<std::size_t> BatchRun::RunAttempt(const std::vector<std::size_t>& pending, int attempt) {
  for (const auto i : pending) {
    ClearOutDir(specs_[i]);
    out_[i].attempts = attempt;
  }
  const long job = Submit(pending, attempt);
  try {
    return Wait(job, pending, attempt > p_.retries);
  } catch (...) {
    Cancel(job);
    throw;
  }
}

// Waits for the markers of `pending` or for the job to leave the queue (then
// `marker_grace_s` more), classifies each; returns the runs to try again.
std::vector<std::size_t> BatchRun::Wait(long job, const std::vector<std::size_t>& pending, bool last) {
  std::set<std::size_t> waiting(pending.begin(), pending.end());
  std::vector<std::size_t> retry;
  std::optional<Clock::time_point> gone_since;
  for (;;) {
    for (auto it = waiting.begin(); it != waiting.end();) {
      Marker m;
      if (!ReadMarker(TaskFile(*it, job, "exit_"), &m)) {
        ++it;
        continue;
      }
      if (Reported(*it, job, m, last)) retry.push_back(*it);
      it = waiting.erase(it);
    }
    if (waiting.empty()) break;
    if (Clock::now() > deadline_) {
      Cancel(job);
      for (const auto i : waiting) Lost(i, job, TimeoutText(), true);
      return {};
    }
    if (InQueue(job) == Queue::kGone) {
      if (!gone_since) gone_since = Clock::now();
      else if (SecondsSince(*gone_since) > p_.marker_grace_s) {
        const std::string why = "no exit marker " + common::NumberText(p_.marker_grace_s) +
                                " s after the job left the queue (cancelled, preempted, node failure, time limit?)";
        for (const auto i : waiting)
          if (Lost(i, job, why, last)) retry.push_back(i);
        break;
      }
    } else {
      gone_since.reset();
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(p_.poll_s));
  }
  std::sort(retry.begin(), retry.end());
  return retry;
}

long BatchRun::Submit(const std::vector<std::size_t>& indices, int attempt) {
  std::vector<std::string> argv{"sbatch", "--parsable", "--array=" + ArrayList(indices, p_.max_parallel),
                                "--job-name=" + p_.job_name, "--output=" + folder_ + "/task_%a.%A.out",
                                "--error=" + folder_ + "/task_%a.%A.err", "--time=" + p_.time_limit,
                                "--cpus-per-task=" + std::to_string(p_.cpus_per_task), "--chdir=" + folder_};
  if (!p_.partition.empty()) argv.push_back("--partition=" + p_.partition);
  argv.insert(argv.end(), p_.sbatch_options.begin(), p_.sbatch_options.end());
  argv.push_back(folder_ + "/" + kScriptName);
  const ToolResult r = RunTool(argv, folder_ + "/sbatch.log", p_.command_timeout_s);
  // --parsable prints "<job id>[;<cluster>]"; warnings may come before it.
  long job = 0;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && std::isdigit(static_cast<unsigned char>(line[0]))) job = std::stol(line);
  if (r.timed_out || r.exit_code != 0 || job <= 0) {
    std::string cmd;
    for (const auto& a : argv) cmd += " " + a;
    throw std::runtime_error("sbatch " + std::string(r.timed_out ? "timed out" : "failed (exit " + std::to_string(r.exit_code) + ")") +
                             ": " + TrimEnd(r.output) + "\n  command:" + cmd);
  }
  *last_job_id_ = job;
  spdlog::info("slurm: job {} submitted, {} task(s) ({}), attempt {}", job, indices.size(), ArrayList(indices, 0), attempt);
  return job;
}

// kGone: squeue no longer lists it (or calls the id invalid: the controller
// forgot it). kUnknown: squeue failed otherwise (the controller busy or away):
// keep waiting, the batch's time limit bounds that.
BatchRun::Queue BatchRun::InQueue(long job) {
  const ToolResult r = RunTool({"squeue", "-h", "-j", std::to_string(job), "-o", "%i"}, folder_ + "/squeue.log",
                               p_.command_timeout_s);
  if (!r.timed_out && r.exit_code == 0) return TrimEnd(r.output).empty() ? Queue::kGone : Queue::kQueued;
  if (r.output.find("Invalid job id") != std::string::npos) return Queue::kGone;
  spdlog::warn("slurm: squeue for job {} failed ({}): {}", job, r.timed_out ? "timed out" : "exit " + std::to_string(r.exit_code),
               TrimEnd(r.output));
  return Queue::kUnknown;
}

void BatchRun::Cancel(long job) {
  const ToolResult r = RunTool({"scancel", std::to_string(job)}, folder_ + "/scancel.log", p_.command_timeout_s);
  if (r.timed_out || r.exit_code != 0)
    spdlog::warn("slurm: scancel {} failed: {}; cancel it by hand", job, TrimEnd(r.output));
}

}  // namespace

void SlurmParams::Validate() const {
  if (!fs::path(waco_binary).is_absolute())
    throw std::invalid_argument("waco_binary must be an absolute path (the same on every node), got '" + waco_binary + "'");
  if (!fs::path(work_dir).is_absolute())
    throw std::invalid_argument("work_dir must be an absolute path on the shared file system, got '" + work_dir + "'");
  if (time_limit.empty()) throw std::invalid_argument("time_limit must be set (sbatch --time, e.g. 00:30:00)");
  if (cpus_per_task < 1) throw std::invalid_argument("cpus_per_task must be >= 1, got " + std::to_string(cpus_per_task));
  if (max_parallel < 0) throw std::invalid_argument("max_parallel must be >= 0 (0: no throttle), got " + std::to_string(max_parallel));
  if (job_name.empty()) throw std::invalid_argument("job_name must not be empty");
  if (retries < 0) throw std::invalid_argument("retries must be >= 0, got " + std::to_string(retries));
  common::RequireInRange(poll_s, kMinPollS, kMaxPollS, "poll_s");
  common::RequirePositive(batch_timeout_s, "batch_timeout_s");
  common::RequireNonNegative(marker_grace_s, "marker_grace_s");
  common::RequirePositive(command_timeout_s, "command_timeout_s");
}

SlurmParams MakeSlurmParams(const SlurmOptions& options, const std::string& waco_binary, const std::string& work_dir) {
  SlurmParams p;
  p.waco_binary = waco_binary;
  p.work_dir = work_dir;
  p.partition = options.partition;
  p.time_limit = options.time_limit;
  p.cpus_per_task = options.cpus_per_task;
  p.sbatch_options = options.sbatch_options;
  p.retries = options.retries;
  p.poll_s = options.poll_s;
  p.batch_timeout_s = options.batch_timeout_s;
  p.marker_grace_s = options.marker_grace_s;
  return p;
}

SlurmBackend::SlurmBackend(const SlurmParams& params) : params_(params) {
  params_.Validate();
  std::error_code ec;
  if (!fs::is_regular_file(params_.waco_binary, ec) || ::access(params_.waco_binary.c_str(), X_OK) != 0)
    throw std::invalid_argument("waco_binary '" + params_.waco_binary + "' is not an executable file");
  common::MakeDirectories(params_.work_dir);
}

std::vector<RunOutcome> SlurmBackend::RunBatch(const std::vector<RunSpec>& specs,
                                               const std::function<void(const BatchProgress&)>& progress) {
  CheckSpecs(specs);
  if (specs.empty()) return {};
  BatchRun run(params_, specs, progress, &last_job_id_);
  return run.Run();
}

}  // namespace waco::tune
