// The device-clock mapping every driver uses (docs/hal_iface.md, "Time"):
// unwrapping, the minimum offset over a window, drift.

#include "waco/drivers/clock.hpp"

#include <gtest/gtest.h>

namespace waco::drivers {
namespace {

TEST(ClockMapper, TheSmallestDelayIsTheOffsetAndLatePacketsDoNotPullIt) {
  ClockMapper m({0.0, 2.0});
  // The device clock reads 100 s at robot time 0; deliveries take 10 to 30 ms.
  EXPECT_NEAR(m.ToRobot(100.000, 0.012), 0.012, 1e-12);   // the first sample: its own delay is the offset
  EXPECT_NEAR(m.ToRobot(100.010, 0.020), 0.020, 1e-12);   // a faster delivery: the offset drops
  EXPECT_NEAR(m.ToRobot(100.020, 0.050), 0.030, 1e-12);   // 20 ms late: mapped at its measurement time
  EXPECT_NEAR(m.offset_s(), 0.020 - 100.010, 1e-12);
}

TEST(ClockMapper, UnwrapsTheHourAndTheDay) {
  ClockMapper hour({3600.0, 2.0});
  const double a = hour.ToRobot(3599.999, 10.0);
  const double b = hour.ToRobot(0.001, 10.002);   // wrapped
  EXPECT_NEAR(b - a, 0.002, 1e-9);
  EXPECT_EQ(hour.wraps(), 1u);
  EXPECT_NEAR(hour.last_device_s(), 3600.001, 1e-9);
  ClockMapper day({86400.0, 2.0});
  day.ToRobot(86399.9999, 1.0);
  EXPECT_NEAR(day.ToRobot(0.0000, 1.0001), 1.0001, 1e-9);
  EXPECT_EQ(day.wraps(), 1u);
}

TEST(ClockMapper, AStepBackSmallerThanHalfAPeriodIsNotAWrap) {
  ClockMapper m({3600.0, 2.0});
  m.ToRobot(1000.0, 5.0);
  m.ToRobot(999.0, 5.1);   // a reordered or repeated stamp
  EXPECT_EQ(m.wraps(), 0u);
}

TEST(ClockMapper, TheWindowFollowsADriftingDeviceClock) {
  // The device runs 1000 ppm slow: its stamps fall behind; after a window the
  // offset reflects the new relation, not the oldest minimum.
  ClockMapper m({0.0, 2.0});
  double worst = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double t_robot = 0.01 * i;
    const double t_dev = 50.0 + t_robot * (1.0 - 1e-3);
    const double mapped = m.ToRobot(t_dev, t_robot + 0.0005);
    if (t_robot > 2.5) worst = std::max(worst, std::abs(mapped - t_robot));
  }
  EXPECT_LT(worst, 2.1e-3) << "at most the drift over one window (2 ms) plus the delay";
}

TEST(RobotClock, CountsFromStartAndIsZeroBefore) {
  RobotClock c;
  EXPECT_FALSE(c.started());
  EXPECT_EQ(c.Now(), 0.0);
  c.Start();
  EXPECT_TRUE(c.started());
  const double a = c.Now();
  const double b = c.Now();
  EXPECT_GE(a, 0.0);
  EXPECT_GE(b, a);
}

}  // namespace
}  // namespace waco::drivers
