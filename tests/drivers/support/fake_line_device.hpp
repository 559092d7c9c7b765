#pragma once
// A serial device played by a driver test (tests/drivers/*) on the master side
// of a pseudo-terminal, whose slave (path()) the driver opens. Included as
// "drivers/support/fake_line_device.hpp" (the tests/ include path of
// waco_test_support).
//
// Its thread reads what the driver writes, splits it into lines at `end` (bytes
// in `skip` are dropped wherever they appear), records each line (Received) and
// hands it to `on_line` on that thread. Write() may be called from any thread
// (one write at a time). Declare it after everything `on_line` touches: it
// starts reading when constructed and stops when destroyed (or at Hangup).

#include <algorithm>
#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "waco/common/posix_io.hpp"

namespace waco::test {

class FakeLineDevice {
 public:
  using OnLine = std::function<void(const std::string& line)>;

  FakeLineDevice(char end, std::string skip, OnLine on_line)
      : pty_(common::PseudoTerminal::Open("")), end_(end), skip_(std::move(skip)), on_line_(std::move(on_line)) {
    thread_ = std::thread([this] { Run(); });
  }
  ~FakeLineDevice() { Hangup(); }
  FakeLineDevice(const FakeLineDevice&) = delete;
  FakeLineDevice& operator=(const FakeLineDevice&) = delete;

  std::string path() const { return pty_.slave_path(); }

  // Stops reading and closes the master: the driver's line is gone. Idempotent.
  void Hangup() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    pty_.Close();
  }

  void Write(const std::string& bytes) {
    std::lock_guard<std::mutex> lock(write_mu_);
    pty_.WriteAll(bytes.data(), bytes.size());
  }

  // Every line the driver wrote, in order, without its terminator.
  std::vector<std::string> Received() const {
    std::lock_guard<std::mutex> lock(received_mu_);
    return received_;
  }
  // Received lines equal to `line`, and those starting with `prefix`.
  int Count(const std::string& line) const {
    const auto r = Received();
    return static_cast<int>(std::count(r.begin(), r.end(), line));
  }
  int CountStartingWith(const std::string& prefix) const {
    const auto r = Received();
    const auto starts = [&](const std::string& l) { return l.rfind(prefix, 0) == 0; };
    return static_cast<int>(std::count_if(r.begin(), r.end(), starts));
  }

 private:
  void Run() {
    std::string line;
    char buf[256];
    while (!stop_) {
      const long n = pty_.Read(buf, sizeof(buf), 0.01);
      for (long i = 0; i < n; ++i) {
        if (skip_.find(buf[i]) != std::string::npos) continue;
        if (buf[i] != end_) {
          line += buf[i];
          continue;
        }
        {
          std::lock_guard<std::mutex> lock(received_mu_);
          received_.push_back(line);
        }
        on_line_(line);
        line.clear();
      }
    }
  }

  common::PseudoTerminal pty_;
  const char end_;
  const std::string skip_;
  const OnLine on_line_;
  std::mutex write_mu_;
  mutable std::mutex received_mu_;
  std::vector<std::string> received_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace waco::test
