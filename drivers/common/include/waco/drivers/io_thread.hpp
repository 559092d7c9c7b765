#pragma once
// A driver's I/O thread: the std::thread, its stop flag, and why it ended on
// its own (the link failed, or an exception escaped the loop).
//
// Start(loop) clears the stop flag and the failure and runs `loop` on a new
// thread. The loop returns when stop_requested() is true (returning "") or when
// the link failed (returning what failed, e.g. the stream's error()). An
// exception escaping the loop ends the thread too, with the failure
// "driver error: <what()>" ("driver error" for one not derived from
// std::exception). Stop() sets the stop flag and joins; a loop that waits on a
// condition variable is woken first: Stop(mu, cv) notifies `cv` under `mu`.
//
// Threads: Start, Stop and running() from the owner's thread; stop_requested()
// and failure() from any thread.

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace waco::drivers {

class IoThread {
 public:
  IoThread() = default;
  ~IoThread();   // Stop()
  IoThread(const IoThread&) = delete;
  IoThread& operator=(const IoThread&) = delete;

  // Runs `loop` on a new thread; must not be running().
  void Start(std::function<std::string()> loop);
  // Idempotent: nothing when not running().
  void Stop();
  void Stop(std::mutex& mu, std::condition_variable& cv);

  // From Start until Stop, also after the loop has ended on its own.
  bool running() const { return thread_.joinable(); }
  bool stop_requested() const { return stop_.load(); }
  // Why the loop ended on its own; "" while it runs, after a clean stop, and
  // before the first Start (a failure stays until the next Start).
  std::string failure() const;

 private:
  void Run(const std::function<std::string()>& loop);
  void Join(const std::function<void()>& wake);

  std::thread thread_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::string failure_;
};

}  // namespace waco::drivers
