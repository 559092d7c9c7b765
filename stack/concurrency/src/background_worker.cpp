#include "waco/concurrency/background_worker.hpp"

#include "waco/common/profile.hpp"

namespace waco::concurrency {

BackgroundWorker::BackgroundWorker() : thread_([this] { Run(); }) {}

BackgroundWorker::~BackgroundWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

BackgroundWorker& BackgroundWorker::Shared() {
  static BackgroundWorker worker;
  return worker;
}

void BackgroundWorker::Enqueue(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  wake_.notify_one();
}

void BackgroundWorker::Run() {
  common::profile::NameThisThread("worker");
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (jobs_.empty()) return;   // stopped, nothing left
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    job();   // a packaged_task: its exception goes to its future
  }
}

}  // namespace waco::concurrency
