// Base motor controller cross-check: the driver's command lines (drivers/roboteq)
// into the emulator's RoboteqDevice (sim/emulator), every answer line back
// through the driver's LineSplitter and ParseAnswer (docs/hil_wire.md, "Base").
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "support/fixtures.hpp"
#include "waco/drivers/roboteq/roboteq_protocol.hpp"
#include "waco/emulator/roboteq_device.hpp"

namespace waco {
namespace {

namespace rq = drivers::roboteq;
using Kind = rq::Answer::Kind;

struct Link {
  emulator::RoboteqDevice device;
  rq::LineSplitter splitter;
  std::vector<std::string> last_lines;
  explicit Link(double max_wheel_speed_radps)
      : device([&] {
          emulator::RoboteqDeviceParams p;
          p.max_wheel_speed_radps = max_wheel_speed_radps;
          return p;
        }()) {}
  // The answers to one command line written at t_s.
  std::vector<rq::Answer> Send(const std::string& command, double t_s) {
    std::vector<std::uint8_t> out;
    device.OnBytes(reinterpret_cast<const std::uint8_t*>(command.data()), command.size(), t_s, out);
    last_lines.clear();
    splitter.Feed(reinterpret_cast<const char*>(out.data()), out.size(), last_lines);
    EXPECT_EQ(splitter.buffered(), 0u) << "an answer without its CR";
    std::vector<rq::Answer> answers;
    for (const auto& line : last_lines) answers.push_back(rq::ParseAnswer(line));
    return answers;
  }
  // One answer (echo off).
  rq::Answer SendOne(const std::string& command, double t_s) {
    const auto a = Send(command, t_s);
    EXPECT_EQ(a.size(), 1u) << command;
    return a.empty() ? rq::Answer{} : a.front();
  }
};

double MaxWheelSpeed() { return test::Drives().wheels.max_velocity_radps; }

// The driver's configure step while the controller still echoes: each line
// comes back first (recognized as an echo, with the command's text), then `+`.
TEST(RoboteqRoundTrip, ConfigureWhileEchoingThenAcks) {
  Link link(MaxWheelSpeed());
  ASSERT_TRUE(link.device.echo());
  auto a = link.Send(rq::FormatWatchdog(0.2), 0.0);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].kind, Kind::kEcho);
  EXPECT_EQ(link.last_lines[0] + "\r", rq::FormatWatchdog(0.2));
  EXPECT_EQ(a[1].kind, Kind::kAck);
  EXPECT_DOUBLE_EQ(link.device.watchdog_s(), 0.2);
  a = link.Send(rq::FormatEchoOff(), 0.0);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].kind, Kind::kEcho);
  EXPECT_EQ(link.last_lines[0] + "\r", rq::FormatEchoOff());
  EXPECT_EQ(a[1].kind, Kind::kAck);
  EXPECT_FALSE(link.device.echo());
  // Echo off: one answer per line.
  EXPECT_EQ(link.SendOne(rq::FormatWatchdog(0.5), 0.0).kind, Kind::kAck);
  EXPECT_DOUBLE_EQ(link.device.watchdog_s(), 0.5);
  EXPECT_EQ(link.SendOne(rq::FormatMotorCommand(1, 0), 0.0).kind, Kind::kAck);
  EXPECT_EQ(link.SendOne(rq::FormatFaultQuery(), 0.0).kind, Kind::kFaults);
}

// Encoder counts are int64 on both sides: negative, past 2^31, past 2^53, the extremes.
TEST(RoboteqRoundTrip, EncoderCountsExact) {
  Link link(MaxWheelSpeed());
  link.Send(rq::FormatEchoOff(), 0.0);
  const std::array<std::array<std::int64_t, 4>, 3> states = {{
      {0, -1, 2147483648LL + 7, -(1LL << 40) - 3},
      {9007199254740993LL, -9007199254740993LL, 123456789012LL, -2147483649LL},
      {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min(), 42, -42},
  }};
  for (const auto& ticks : states) {
    link.device.SetState(ticks, {0, 0, 0, 0});
    const rq::Answer a = link.SendOne(rq::FormatEncoderQuery(), 0.1);
    ASSERT_EQ(a.kind, Kind::kEncoders) << link.last_lines[0];
    ASSERT_EQ(a.count, 4);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(a.values[i], ticks[i]) << "input " << i + 1;
  }
}

// Wheel speed -> driver's MotorCommandValue -> `!G` -> the device's set-point:
// back within half a unit of max_wheel_speed / 1000 (the value is rounded),
// channel 1 on the left pair, channel 2 on the right pair; clamped at +-1000.
TEST(RoboteqRoundTrip, MotorCommandScaling) {
  const double max = MaxWheelSpeed();
  Link link(max);
  link.Send(rq::FormatEchoOff(), 0.0);
  const double unit = max / rq::kMotorCommandLimit;
  const std::vector<double> speeds = {0.0, 1e-4, -0.0042, 0.5 * unit, 3.14159, -2.71828, 0.999 * max, -max};
  double t = 0.0;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const double left = speeds[i], right = -0.5 * speeds[speeds.size() - 1 - i];
    t += 0.01;
    ASSERT_EQ(link.SendOne(rq::FormatMotorCommand(rq::kLeftChannel, rq::MotorCommandValue(left, max)), t).kind,
              Kind::kAck);
    ASSERT_EQ(link.SendOne(rq::FormatMotorCommand(rq::kRightChannel, rq::MotorCommandValue(right, max)), t).kind,
              Kind::kAck);
    const hal::WheelVelocityCommand c = link.device.Command(t);
    for (int w : {0, 2}) EXPECT_NEAR(c.velocity_radps[w], left, 0.5 * unit + 1e-12) << "speed " << left;
    for (int w : {1, 3}) EXPECT_NEAR(c.velocity_radps[w], right, 0.5 * unit + 1e-12) << "speed " << right;
  }
  // Out of range: clamped by the driver to the full command, which the device
  // maps back to exactly the limit.
  t += 0.01;
  link.SendOne(rq::FormatMotorCommand(rq::kLeftChannel, rq::MotorCommandValue(2.0 * max, max)), t);
  link.SendOne(rq::FormatMotorCommand(rq::kRightChannel, rq::MotorCommandValue(-1e9, max)), t);
  const hal::WheelVelocityCommand c = link.device.Command(t);
  EXPECT_DOUBLE_EQ(c.velocity_radps[0], max);
  EXPECT_DOUBLE_EQ(c.velocity_radps[1], -max);
}

// The e-stop is fault flag bit 4; while it is set `!G` is refused.
TEST(RoboteqRoundTrip, EmergencyStopFaultFlag) {
  Link link(MaxWheelSpeed());
  link.Send(rq::FormatEchoOff(), 0.0);
  rq::Answer a = link.SendOne(rq::FormatFaultQuery(), 0.0);
  ASSERT_EQ(a.kind, Kind::kFaults);
  EXPECT_EQ(a.fault_flags, 0u);
  link.device.SetEmergencyStop(true);
  a = link.SendOne(rq::FormatFaultQuery(), 0.0);
  ASSERT_EQ(a.kind, Kind::kFaults);
  EXPECT_EQ(a.fault_flags, 1u << rq::kEmergencyStop);
  EXPECT_EQ(rq::FaultNames(a.fault_flags), "emergency stop");
  EXPECT_EQ(link.SendOne(rq::FormatMotorCommand(1, 500), 0.0).kind, Kind::kNack);
  link.device.SetEmergencyStop(false);
  a = link.SendOne(rq::FormatFaultQuery(), 0.0);
  EXPECT_EQ(a.fault_flags, 0u);
  EXPECT_EQ(link.SendOne(rq::FormatMotorCommand(1, 500), 0.0).kind, Kind::kAck);
}

}  // namespace
}  // namespace waco
