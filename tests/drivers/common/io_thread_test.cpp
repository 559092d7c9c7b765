// What the drivers share besides the clock: the I/O thread's lifecycle and
// failure text, and the staleness detail of a driver's health.

#include "waco/drivers/io_thread.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "waco/drivers/health_text.hpp"

namespace waco::drivers {
namespace {

// Polls (bounded, not a timing assertion) until the thread's loop has ended on its own.
bool FailureWithin(const IoThread& io, std::string& failure) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while ((failure = io.failure()).empty() && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return !failure.empty();
}

TEST(IoThread, AFailedLoopLeavesItsReasonUntilTheNextStart) {
  IoThread io;
  EXPECT_FALSE(io.running());
  io.Start([] { return std::string("line gone"); });
  std::string failure;
  ASSERT_TRUE(FailureWithin(io, failure));
  EXPECT_EQ(failure, "line gone");
  EXPECT_TRUE(io.running());   // until Stop joins it
  io.Stop();
  EXPECT_FALSE(io.running());
  EXPECT_EQ(io.failure(), "line gone");
  io.Start([&io] {
    while (!io.stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return std::string();
  });
  EXPECT_EQ(io.failure(), "");
  io.Stop();
  EXPECT_EQ(io.failure(), "");
  io.Stop();   // idempotent
}

TEST(IoThread, AnEscapingExceptionIsADriverError) {
  IoThread io;
  io.Start([]() -> std::string { throw std::runtime_error("bad frame"); });
  std::string failure;
  ASSERT_TRUE(FailureWithin(io, failure));
  EXPECT_EQ(failure, "driver error: bad frame");
  io.Stop();
  io.Start([]() -> std::string { throw 42; });
  ASSERT_TRUE(FailureWithin(io, failure));
  EXPECT_EQ(failure, "driver error");
}

TEST(IoThread, StopWakesALoopWaitingOnItsConditionVariable) {
  IoThread io;
  std::mutex mu;
  std::condition_variable cv;
  io.Start([&] {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return io.stop_requested(); });   // no timeout: only Stop's notify ends it
    return std::string();
  });
  io.Stop(mu, cv);
  EXPECT_FALSE(io.running());
  EXPECT_EQ(io.failure(), "");
}

TEST(HealthText, StaleDetailSaysForHowLongAndSinceWhen) {
  EXPECT_EQ(FormatSeconds(0.25), "0.250 s");
  EXPECT_EQ(StaleDetail("no frame", 1.0, 0.5, 0.95, 0.1), std::nullopt);
  EXPECT_EQ(StaleDetail("no frame", 1.0, 0.5, 0.9, 0.1), std::nullopt);   // exactly the limit: not yet
  EXPECT_EQ(StaleDetail("no frame", 1.0, 0.5, 0.8, 0.1), "no frame for 0.200 s (stale after 0.100 s)");
  EXPECT_EQ(StaleDetail("no frame", 1.0, 0.5, -1.0, 0.1), "no frame since start 0.500 s (stale after 0.100 s)");
  EXPECT_EQ(StaleDetail("no frame", 0.55, 0.5, -1.0, 0.1), std::nullopt);   // just started
}

}  // namespace
}  // namespace waco::drivers
