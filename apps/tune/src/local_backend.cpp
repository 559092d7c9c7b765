#include "waco/tune/local_backend.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "waco/common/config.hpp"
#include "waco/common/io.hpp"
#include "waco/runner/input_file.hpp"

namespace waco::tune {

namespace {

using Clock = std::chrono::steady_clock;

// Starts one run with stdout and stderr in `log_path`; the child dies with this
// process. A program that cannot be started (missing, not executable: a binary
// being relinked) throws: that is this machine's state, not the candidate's
// result, so nothing is stored and a resumed tuning runs it then.
pid_t Spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw std::runtime_error(log_path + ": " + std::strerror(errno));
  int exec_error[2];   // the child writes execv's errno here; EOF means it started
  if (::pipe2(exec_error, O_CLOEXEC) != 0) {
    ::close(log);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);   // the parent died before prctl
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::execv(args[0], args.data());
    const int e = errno;
    (void)!::write(exec_error[1], &e, sizeof(e));
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(log);
  ::close(exec_error[1]);
  int child_errno = 0;
  const ssize_t n = pid > 0 ? ::read(exec_error[0], &child_errno, sizeof(child_errno)) : 0;
  ::close(exec_error[0]);
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(fork_errno));
  if (n == static_cast<ssize_t>(sizeof(child_errno))) {
    ::waitpid(pid, nullptr, 0);
    throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(child_errno));
  }
  return pid;
}

RunOutcome Collected(const RunSpec& spec, int status, double wall_s) {
  RunOutcome o;
  o.key = spec.key;
  o.attempts = 1;
  o.wall_s = wall_s;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const std::string results = (std::filesystem::path(spec.out_dir) / "results.json").string();
  bool readable = false;
  if (std::filesystem::exists(results)) {
    o.results_path = results;
    try {
      readable = runner::ReadJsonFile(results).is_object();
    } catch (const std::exception& e) {
      o.error = e.what();
    }
  }
  o.state = o.exit_code == 0 && readable ? RunState::kOk : RunState::kFailed;
  if (o.state == RunState::kFailed && o.error.empty())
    o.error = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) + " (see " + RunLogPath(spec) + ")"
                                  : "exit code " + std::to_string(o.exit_code) + " (see " + RunLogPath(spec) + ")";
  return o;
}

}  // namespace

void LocalBackendParams::Validate() const {
  if (waco_exe.empty() || ::access(waco_exe.c_str(), X_OK) != 0)
    throw std::invalid_argument("waco_exe '" + waco_exe + "' is not an executable");
  if (workers < 0) throw std::invalid_argument("workers must be >= 0 (0: the number of cores)");
  common::RequirePositive(run_timeout_s, "run_timeout_s");
  common::RequirePositive(poll_s, "poll_s");
}

LocalBackend::LocalBackend(const LocalBackendParams& params) : params_(params) {
  params_.Validate();
  workers_ = params_.workers > 0 ? params_.workers : std::max(1u, std::thread::hardware_concurrency());
}

std::string RunLogPath(const RunSpec& spec) { return spec.out_dir + ".log"; }

std::vector<std::string> RunCommand(const std::string& waco_exe, const RunSpec& spec) {
  std::vector<std::string> argv = {waco_exe, "run", spec.scenario, "--seed", std::to_string(spec.seed)};
  // A tuning reads only results.json: no run.mcap (a mission's is 1-2 GB),
  // unless the batch's own overrides (after this one) turn it back on.
  argv.push_back("--set");
  argv.push_back(kNoLogOverride);
  for (const auto& o : spec.overrides) {
    argv.push_back("--set");
    argv.push_back(o);
  }
  for (const char* a : {"--out", spec.out_dir.c_str(), "--no-render", "--quiet"}) argv.emplace_back(a);
  return argv;
}

std::vector<RunOutcome> LocalBackend::RunBatch(const std::vector<RunSpec>& specs,
                                               const std::function<void(const BatchProgress&)>& progress) {
  std::vector<RunOutcome> out(specs.size());
  std::vector<Running> running;
  try {
    Pool(specs, progress, out, running);
  } catch (...) {
    for (const Running& r : running) {   // never leave a run behind
      ::kill(r.pid, SIGKILL);
      ::waitpid(r.pid, nullptr, 0);
    }
    throw;
  }
  return out;
}

void LocalBackend::Pool(const std::vector<RunSpec>& specs, const std::function<void(const BatchProgress&)>& progress,
                        std::vector<RunOutcome>& out, std::vector<Running>& running) {
  BatchProgress bp{0, 0, specs.size()};
  std::size_t next = 0;
  while (bp.done < specs.size()) {
    while (next < specs.size() && running.size() < static_cast<std::size_t>(workers_)) {
      const RunSpec& s = specs[next];
      // `waco run` makes out_dir itself (it refuses a non-empty folder that holds no run).
      std::filesystem::remove_all(s.out_dir);
      common::MakeDirectories(std::filesystem::path(s.out_dir).parent_path().string());
      const std::string log = RunLogPath(s);
      running.push_back({next, Spawn(RunCommand(params_.waco_exe, s), log), Clock::now()});
      ++next;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(params_.poll_s));
    for (auto it = running.begin(); it != running.end();) {
      const double wall_s = std::chrono::duration<double>(Clock::now() - it->started).count();
      int status = 0;
      const pid_t r = ::waitpid(it->pid, &status, WNOHANG);
      RunOutcome& o = out[it->index];
      if (r == it->pid) {
        o = Collected(specs[it->index], status, wall_s);
      } else if (wall_s > params_.run_timeout_s) {
        ::kill(it->pid, SIGKILL);
        ::waitpid(it->pid, &status, 0);
        o = RunOutcome{specs[it->index].key, RunState::kLost, -1, "", "", wall_s, 1};
        o.error = "timed out after " + common::NumberText(params_.run_timeout_s) + " s (killed)";
      } else {
        ++it;
        continue;
      }
      ++bp.done;
      if (o.state != RunState::kOk) ++bp.failed;
      it = running.erase(it);
      bp.ended = &o;
      if (progress) progress(bp);
      bp.ended = nullptr;
    }
  }
}

}  // namespace waco::tune
