#pragma once
// A child process with its standard output on a pipe (the device emulator that
// `waco run --robot hil` starts). The destructor ends it: SIGTERM, then SIGKILL
// after a grace period, always reaped (no zombie, no orphan left running).

#include <string>
#include <vector>

namespace waco::runner {

class ChildProcess {
 public:
  // Starts `argv[0]` with `argv`; its stderr stays the parent's. Throws
  // std::runtime_error naming the program when it cannot start.
  explicit ChildProcess(const std::vector<std::string>& argv);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // One line of its stdout (without the newline) within `timeout_s`; throws
  // std::runtime_error naming the program when it exits or stays silent.
  std::string ReadLine(double timeout_s);
  // True while it runs; `exit_code` when it has ended (signal: 128 + signal).
  bool Running(int* exit_code = nullptr);
  // SIGTERM, wait up to `grace_s`, then SIGKILL. Returns its exit code.
  int Terminate(double grace_s);
  int pid() const { return pid_; }

 private:
  std::string program_;
  int pid_ = -1;
  int out_fd_ = -1;
  std::string buffer_;
  bool reaped_ = false;
  int exit_code_ = 0;
};

// The path of the running executable (/proc/self/exe).
std::string SelfExecutable();

}  // namespace waco::runner
