// The emulated base motor controller against lines written out from
// docs/hil_wire.md ("Base"): echo, !G scaling and refusals, the watchdog,
// emergency stop, query formats, and lines split, garbled or overlong.
#include "waco/emulator/roboteq_device.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace waco::emulator {
namespace {

// Feeds `text` at t_s and returns what the controller wrote back.
std::string Send(RoboteqDevice& dev, const std::string& text, double t_s = 0.0) {
  std::vector<std::uint8_t> out;
  dev.OnBytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), t_s, out);
  return std::string(out.begin(), out.end());
}

// A controller with echo off (as the drivers configure it).
RoboteqDevice QuietDevice() {
  RoboteqDevice dev{RoboteqDeviceParams{}};
  Send(dev, "^ECHOF 1\r");
  return dev;
}

TEST(RoboteqDevice, EchoesTheLineThenAnswersWhileEchoIsOn) {
  RoboteqDevice dev{RoboteqDeviceParams{}};
  EXPECT_TRUE(dev.echo());
  EXPECT_EQ(Send(dev, "!G 1 500\r"), "!G 1 500\r+\r");
  // ^ECHOF 1 is still echoed (echo was on when it came), then echo is off.
  EXPECT_EQ(Send(dev, "^ECHOF 1\r"), "^ECHOF 1\r+\r");
  EXPECT_FALSE(dev.echo());
  EXPECT_EQ(Send(dev, "!G 1 500\r"), "+\r");
  // ^ECHOF 0 is answered without echo, then the echo is back.
  EXPECT_EQ(Send(dev, "^ECHOF 0\r"), "+\r");
  EXPECT_EQ(Send(dev, "?FF\r"), "?FF\rFF=0\r");
  EXPECT_EQ(Send(dev, "^ECHOF 2\r"), "^ECHOF 2\r-\r");
}

TEST(RoboteqDevice, MotorCommandScalesToMaxWheelSpeed) {
  RoboteqDevice dev = QuietDevice();
  EXPECT_EQ(Send(dev, "!G 1 500\r", 1.0), "+\r");
  hal::WheelVelocityCommand c = dev.Command(1.0);
  EXPECT_DOUBLE_EQ(c.velocity_radps[0], 3.0);   // front_left
  EXPECT_DOUBLE_EQ(c.velocity_radps[2], 3.0);   // rear_left
  EXPECT_DOUBLE_EQ(c.velocity_radps[1], 0.0);
  EXPECT_DOUBLE_EQ(c.velocity_radps[3], 0.0);
  EXPECT_EQ(Send(dev, "!G 2 -1000\r", 1.0), "+\r");
  c = dev.Command(1.0);
  EXPECT_DOUBLE_EQ(c.velocity_radps[1], -6.0);   // front_right
  EXPECT_DOUBLE_EQ(c.velocity_radps[3], -6.0);   // rear_right
  EXPECT_DOUBLE_EQ(c.velocity_radps[0], 3.0);
  EXPECT_EQ(Send(dev, "!G 1 +1000\r", 1.0), "+\r");
  EXPECT_DOUBLE_EQ(dev.Command(1.0).velocity_radps[0], 6.0);
  EXPECT_EQ(dev.counters().commands, 4u);   // ^ECHOF 1 included
}

TEST(RoboteqDevice, RefusesOutOfRangeAndMalformedMotorCommands) {
  RoboteqDevice dev = QuietDevice();
  Send(dev, "!G 1 250\r");
  for (const char* bad : {"!G 1 1001\r", "!G 1 -1001\r", "!G 3 10\r", "!G 0 10\r", "!G 1\r", "!G 1 abc\r",
                          "!G 1 5.5\r", "!G 1 10 20\r", "!G 1 +-5\r", "!$00 1 100\r", "?$03 1\r", "?XYZ\r",
                          "hello\r", "!EX 1\r"}) {
    EXPECT_EQ(Send(dev, bad), "-\r") << bad;
  }
  EXPECT_EQ(dev.counters().refused, 14u);
  EXPECT_DOUBLE_EQ(dev.Command(0.0).velocity_radps[0], 1.5);   // unchanged
  EXPECT_FALSE(dev.emergency_stop());
}

TEST(RoboteqDevice, WatchdogStopsTheMotorsWithoutFreshCommands) {
  RoboteqDevice dev = QuietDevice();
  EXPECT_TRUE(dev.watchdog_tripped(0.0));   // no !G yet: standing still
  Send(dev, "!G 1 500\r", 1.0);
  Send(dev, "!G 2 500\r", 1.0);
  EXPECT_FALSE(dev.watchdog_tripped(1.15));
  EXPECT_DOUBLE_EQ(dev.Command(1.15).velocity_radps[1], 3.0);
  EXPECT_TRUE(dev.watchdog_tripped(1.25));   // 200 ms at start
  EXPECT_DOUBLE_EQ(dev.Command(1.25).velocity_radps[0], 0.0);
  EXPECT_DOUBLE_EQ(dev.Command(1.25).velocity_radps[1], 0.0);
  // After a trip, one channel's command does not revive the other's old one.
  Send(dev, "!G 1 100\r", 1.3);
  hal::WheelVelocityCommand c = dev.Command(1.3);
  EXPECT_DOUBLE_EQ(c.velocity_radps[0], 0.6);
  EXPECT_DOUBLE_EQ(c.velocity_radps[1], 0.0);
  // ^RWD sets the period in ms; 0 turns it off.
  EXPECT_EQ(Send(dev, "^RWD 500\r", 1.3), "+\r");
  EXPECT_DOUBLE_EQ(dev.watchdog_s(), 0.5);
  EXPECT_FALSE(dev.watchdog_tripped(1.7));
  EXPECT_TRUE(dev.watchdog_tripped(1.9));
  EXPECT_EQ(Send(dev, "^RWD 0\r", 1.9), "+\r");
  EXPECT_FALSE(dev.watchdog_tripped(100.0));
  EXPECT_DOUBLE_EQ(dev.Command(100.0).velocity_radps[0], 0.6);
  EXPECT_EQ(Send(dev, "^RWD -1\r"), "-\r");
  EXPECT_EQ(Send(dev, "^RWD 65001\r"), "-\r");
}

TEST(RoboteqDevice, EmergencyStopRefusesMotorCommandsUntilReleased) {
  RoboteqDevice dev = QuietDevice();
  Send(dev, "!G 1 500\r", 0.0);
  EXPECT_EQ(Send(dev, "!EX\r", 0.0), "+\r");
  EXPECT_TRUE(dev.emergency_stop());
  EXPECT_EQ(Send(dev, "?FF\r", 0.0), "FF=16\r");
  EXPECT_EQ(Send(dev, "!G 1 500\r", 0.0), "-\r");
  EXPECT_DOUBLE_EQ(dev.Command(0.0).velocity_radps[0], 0.0);
  EXPECT_EQ(Send(dev, "!MG\r", 0.0), "+\r");
  EXPECT_FALSE(dev.emergency_stop());
  EXPECT_EQ(Send(dev, "?FF\r", 0.0), "FF=0\r");
  EXPECT_DOUBLE_EQ(dev.Command(0.0).velocity_radps[0], 0.0);   // stays stopped until a new !G
  EXPECT_EQ(Send(dev, "!G 1 500\r", 0.0), "+\r");
  EXPECT_DOUBLE_EQ(dev.Command(0.0).velocity_radps[0], 3.0);
  // The hardware button (fault injection) acts the same.
  dev.SetEmergencyStop(true);
  EXPECT_EQ(Send(dev, "?FF\r", 0.0), "FF=16\r");
  EXPECT_DOUBLE_EQ(dev.Command(0.0).velocity_radps[0], 0.0);
  dev.SetEmergencyStop(false);
  EXPECT_EQ(Send(dev, "?FF\r", 0.0), "FF=0\r");
}

TEST(RoboteqDevice, EncoderAndSpeedQueriesAnswerInTheContractFormat) {
  RoboteqDevice dev = QuietDevice();
  EXPECT_EQ(Send(dev, "?C\r"), "C=0:0:0:0\r");
  // rad/s -> RPM: ch 1 = mean(front_left, rear_left) = 2 rad/s = 19.099 RPM;
  // ch 2 = mean(front_right, rear_right) = -3 rad/s = -28.648 RPM.
  dev.SetState({100, -5, 1234567890123LL, 0}, {1.0, -2.0, 3.0, -4.0});
  EXPECT_EQ(Send(dev, "?C\r"), "C=100:-5:1234567890123:0\r");
  EXPECT_EQ(Send(dev, "?C 1\r"), "C=100\r");
  EXPECT_EQ(Send(dev, "?C 2\r"), "C=-5\r");
  EXPECT_EQ(Send(dev, "?C 3\r"), "C=1234567890123\r");
  EXPECT_EQ(Send(dev, "?C 4\r"), "C=0\r");
  EXPECT_EQ(Send(dev, "?C 0\r"), "-\r");
  EXPECT_EQ(Send(dev, "?C 5\r"), "-\r");
  EXPECT_EQ(Send(dev, "?S\r"), "S=19:-29\r");
  EXPECT_EQ(Send(dev, "?S 1\r"), "S=19\r");
  EXPECT_EQ(Send(dev, "?S 2\r"), "S=-29\r");
  EXPECT_EQ(Send(dev, "?S 3\r"), "-\r");
  EXPECT_EQ(Send(dev, "?FID\r").rfind("FID=", 0), 0u);
  EXPECT_EQ(Send(dev, "?c 3\r"), "C=1234567890123\r");   // names are case-insensitive
}

TEST(RoboteqDevice, LinesSplitAcrossReadsAndLineFeedsAreHandled) {
  RoboteqDevice dev = QuietDevice();
  EXPECT_EQ(Send(dev, "!G 1 "), "");
  EXPECT_EQ(Send(dev, "500"), "");
  EXPECT_EQ(Send(dev, "\r"), "+\r");
  EXPECT_EQ(Send(dev, "?FF\r\n?C 1\r\n"), "FF=0\rC=0\r");
  EXPECT_EQ(Send(dev, "\r\r\n"), "");   // empty lines: nothing
  EXPECT_EQ(Send(dev, "  ?FF  \r"), "FF=0\r");
}

TEST(RoboteqDevice, GarbageIsCountedAndTheParserResynchronizes) {
  RoboteqDevice dev = QuietDevice();
  // An overlong line (65 bytes without CR) is discarded up to its CR, no answer.
  std::string text(100, 'x');
  text += "\r?FF\r";
  EXPECT_EQ(Send(dev, text), "FF=0\r");
  EXPECT_EQ(dev.counters().garbage, 1u);
  // Exactly 64 bytes is still a line (answered '-').
  EXPECT_EQ(Send(dev, std::string(64, 'y') + "\r"), "-\r");
  EXPECT_EQ(dev.counters().garbage, 1u);
  // Binary bytes: answered '-', counted as garbage, next line fine.
  const std::vector<std::uint8_t> binary = {0x00, 0xFF, 0x80, '\r', '?', 'F', 'F', '\r'};
  std::vector<std::uint8_t> out;
  dev.OnBytes(binary.data(), binary.size(), 0.0, out);
  EXPECT_EQ(std::string(out.begin(), out.end()), "-\rFF=0\r");
  EXPECT_EQ(dev.counters().garbage, 2u);
  // An overlong line cut across reads.
  EXPECT_EQ(Send(dev, std::string(60, 'z')), "");
  EXPECT_EQ(Send(dev, std::string(60, 'z')), "");
  EXPECT_EQ(Send(dev, "\r!G 2 10\r"), "+\r");
  EXPECT_EQ(dev.counters().garbage, 3u);
  dev.OnBytes(nullptr, 0, 0.0, out);   // nothing happens
}

TEST(RoboteqDevice, ParamsAreValidated) {
  RoboteqDeviceParams p;
  EXPECT_NO_THROW(p.Validate());
  p.max_wheel_speed_radps = 0.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = RoboteqDeviceParams{};
  p.watchdog_s = -0.1;
  EXPECT_THROW(RoboteqDevice{p}, std::invalid_argument);
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("watchdog_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace waco::emulator
