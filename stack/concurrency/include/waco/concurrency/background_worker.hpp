#pragma once
// BackgroundWorker: one thread that runs submitted jobs one after the other, in
// submission order (the twin's second core). The stack's pipelined work -- the
// estimator's ICP of a sweep, the navigator's map insertion -- goes through the
// process's one worker (Shared()) rather than a thread each, which took the
// control loop's core from it (docs/architecture.md, "Time"); in FIFO order
// the ICP that arrives with a sweep finishes before that sweep's map insertion
// starts.
//
// Determinism is the callers' part: each joins its job's future at a fixed
// robot time, so results do not depend on how fast the worker is.
// A job must not wait for another job (there is one thread).

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>

namespace waco::concurrency {

class BackgroundWorker {
 public:
  BackgroundWorker();
  // Runs the queued jobs, then stops.
  ~BackgroundWorker();
  BackgroundWorker(const BackgroundWorker&) = delete;
  BackgroundWorker& operator=(const BackgroundWorker&) = delete;

  // Queues `job`; its result (or exception) arrives through the future.
  template <class F>
  std::future<std::invoke_result_t<F&>> Submit(F job) {
    using R = std::invoke_result_t<F&>;
    auto task = std::make_shared<std::packaged_task<R()>>(std::move(job));
    std::future<R> result = task->get_future();
    Enqueue([task] { (*task)(); });
    return result;
  }

  // The process's worker, started on first use.
  static BackgroundWorker& Shared();

 private:
  void Enqueue(std::function<void()> job);
  void Run();
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace waco::concurrency
