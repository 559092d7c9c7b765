// BackgroundWorker: jobs run one at a time in submission order, results and
// exceptions come back through the futures, and destruction runs what is queued.

#include "waco/concurrency/background_worker.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace waco::concurrency {
namespace {

TEST(BackgroundWorker, RunsJobsOneAtATimeInSubmissionOrder) {
  BackgroundWorker worker;
  std::vector<int> order;   // written by the worker only
  std::atomic<int> running{0}, most_at_once{0};
  std::vector<std::future<int>> results;
  for (int i = 0; i < 50; ++i)
    results.push_back(worker.Submit([&, i] {
      const int now = ++running;
      if (now > most_at_once) most_at_once = now;
      order.push_back(i);
      --running;
      return i * i;
    }));
  for (int i = 0; i < 50; ++i) EXPECT_EQ(results[i].get(), i * i);
  EXPECT_EQ(most_at_once.load(), 1);
  ASSERT_EQ(order.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(order[i], i);
}

TEST(BackgroundWorker, AJobsExceptionReachesItsFutureAndTheWorkerGoesOn) {
  BackgroundWorker worker;
  auto bad = worker.Submit([]() -> int { throw std::runtime_error("no returns"); });
  auto good = worker.Submit([] { return 7; });
  EXPECT_THROW(bad.get(), std::runtime_error);
  EXPECT_EQ(good.get(), 7);
}

TEST(BackgroundWorker, DestructionRunsTheQueuedJobs) {
  std::atomic<int> done{0};
  {
    BackgroundWorker worker;
    for (int i = 0; i < 20; ++i) worker.Submit([&] { ++done; });
  }
  EXPECT_EQ(done.load(), 20);
}

TEST(BackgroundWorker, TheSharedWorkerIsOneObject) {
  EXPECT_EQ(&BackgroundWorker::Shared(), &BackgroundWorker::Shared());
  EXPECT_EQ(BackgroundWorker::Shared().Submit([] { return 3; }).get(), 3);
}

}  // namespace
}  // namespace waco::concurrency
