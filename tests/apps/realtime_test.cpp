// The real-time executor: components at their periods against the wall clock,
// never ahead of it, late cycles skipped and counted as missed.

#include "waco/runner/realtime.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "waco/hal_iface/mock_robot.hpp"

namespace waco::runner {
namespace {

// A robot clock on the host's monotonic clock (what HardwareRobot::Now is).
class WallClock final : public hal::RobotInterface {
 public:
  WallClock() : t0_(std::chrono::steady_clock::now()) {}
  hal::Status Configure() override { return hal::Status::kOk; }
  hal::Status Activate() override { return hal::Status::kOk; }
  hal::Status Deactivate() override { return hal::Status::kOk; }
  hal::Status Read(hal::Readings&) noexcept override { return hal::Status::kOk; }
  hal::Status Write(const hal::Commands&) noexcept override { return hal::Status::kOk; }
  hal::Status TriggerLaserDistance(std::uint32_t&) noexcept override { return hal::Status::kOk; }
  double Now() const noexcept override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  hal::HardwareInfo Info() const override { return {}; }
  hal::LifecycleState State() const noexcept override { return hal::LifecycleState::kActive; }
  std::string LastError() const override { return {}; }

 private:
  std::chrono::steady_clock::time_point t0_;
};

struct Recorder final : public Component {
  std::vector<double> ticks;
  double stall_at_s = -1, stall_s = 0;
  const hal::RobotInterface* clock = nullptr;
  void Tick(double t) override {
    ticks.push_back(t);
    if (stall_at_s >= 0 && t >= stall_at_s) {
      std::this_thread::sleep_for(std::chrono::duration<double>(stall_s));
      stall_at_s = -1;
    }
    if (clock) {
      EXPECT_GE(clock->Now(), t - 1e-9) << "never ahead of the wall clock";
    }
  }
};

TEST(RealtimeExecutor, TicksOnItsPeriodsGridNeverAheadOfTheClock) {
  WallClock clock;
  RealtimeExecutor exec(clock);
  Recorder fast, slow;
  fast.clock = slow.clock = &clock;
  exec.Add("fast", &fast, 0.01);
  exec.Add("slow", &slow, 0.05);
  exec.RunUntil(0.3);
  ASSERT_FALSE(fast.ticks.empty());
  for (std::size_t i = 0; i < fast.ticks.size(); ++i) {
    const double k = fast.ticks[i] / 0.01;
    EXPECT_NEAR(k, std::round(k), 1e-6) << "ticks at multiples of the period";
    if (i > 0) {
      EXPECT_GT(fast.ticks[i], fast.ticks[i - 1]);
    }
  }
  EXPECT_LE(fast.ticks.size(), 30u);
  EXPECT_LE(slow.ticks.size(), 6u);
  const auto stats = exec.Stats();
  EXPECT_EQ(stats["components"]["fast"]["cycles"].get<std::uint64_t>(), fast.ticks.size());
}

TEST(RealtimeExecutor, AStallIsAMissAndTheCyclesItCoveredAreSkipped) {
  WallClock clock;
  RealtimeExecutor exec(clock);
  Recorder c;
  c.stall_at_s = 0.05;
  c.stall_s = 0.055;   // more than five periods
  exec.Add("manager", &c, 0.01);
  exec.RunUntil(0.2);
  const auto s = exec.Stats()["components"]["manager"];
  EXPECT_GE(s["missed"].get<std::uint64_t>(), 5u) << "the stalled cycle and the ones it covered";
  EXPECT_GE(s["skipped"].get<std::uint64_t>(), 4u);
  EXPECT_GT(exec.MissRatio("manager"), 0.0);
  EXPECT_GE(s["cycle_ms"]["max"].get<double>(), 50.0);
  // No burst to catch up: after the stall the ticks keep the period's spacing.
  for (std::size_t i = 1; i < c.ticks.size(); ++i) EXPECT_GE(c.ticks[i] - c.ticks[i - 1], 0.01 - 1e-9);
}

TEST(RealtimeExecutor, StopEndsTheRunAndABadPeriodIsRefused) {
  WallClock clock;
  RealtimeExecutor exec(clock);
  Recorder c;
  exec.Add("c", &c, 0.01);
  exec.RunUntil(10.0, [&] { return c.ticks.size() >= 3; });
  EXPECT_EQ(c.ticks.size(), 3u);
  EXPECT_THROW(exec.Add("bad", &c, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace waco::runner
