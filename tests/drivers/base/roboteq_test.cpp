// The base motor controller: the ASCII codec against lines written out from
// docs/hil_wire.md ("Base"), and the driver against a fake controller played by
// the test on a pseudo-terminal.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/support/fake_line_device.hpp"
#include "drivers/support/test_helpers.hpp"
#include "waco/drivers/roboteq/roboteq_driver.hpp"
#include "waco/drivers/roboteq/roboteq_protocol.hpp"

namespace waco::drivers::roboteq {
namespace {

using Kind = Answer::Kind;
using test::DrainAtLeast;
using test::Locked;
using test::WaitUntil;
using test::WhatThrown;

// ---------------------------------------------------------------- protocol

TEST(RoboteqProtocol, FormatsCommandsEndingWithCr) {
  EXPECT_EQ(FormatMotorCommand(1, 500), "!G 1 500\r");
  EXPECT_EQ(FormatMotorCommand(2, -1000), "!G 2 -1000\r");
  EXPECT_EQ(FormatEncoderQuery(), "?C\r");
  EXPECT_EQ(FormatFaultQuery(), "?FF\r");
  EXPECT_EQ(FormatEchoOff(), "^ECHOF 1\r");
  EXPECT_EQ(FormatWatchdog(0.2), "^RWD 200\r");
  EXPECT_EQ(FormatWatchdog(0.0), "^RWD 0\r");
}

TEST(RoboteqProtocol, MotorCommandScalesRoundsAndClamps) {
  // v = round(1000 * w / max), max 6 rad/s.
  EXPECT_EQ(MotorCommandValue(3.0, 6.0), 500);
  EXPECT_EQ(MotorCommandValue(-1.5, 6.0), -250);
  EXPECT_EQ(MotorCommandValue(0.0, 6.0), 0);
  EXPECT_EQ(MotorCommandValue(6.0, 6.0), 1000);
  EXPECT_EQ(MotorCommandValue(0.0093, 6.0), 2);    // 1.55 -> 2
  EXPECT_EQ(MotorCommandValue(0.0087, 6.0), 1);    // 1.45 -> 1
  EXPECT_EQ(MotorCommandValue(-0.0093, 6.0), -2);
  EXPECT_EQ(MotorCommandValue(7.0, 6.0), 1000);    // clamped
  EXPECT_EQ(MotorCommandValue(-100.0, 6.0), -1000);
  EXPECT_EQ(MotorCommandValue(std::nan(""), 6.0), 0);
}

TEST(RoboteqProtocol, ParsesAnswers) {
  EXPECT_EQ(ParseAnswer("+").kind, Kind::kAck);
  EXPECT_EQ(ParseAnswer("-").kind, Kind::kNack);

  const Answer c = ParseAnswer("C=1:-2:3000000000:-9223372036854775807");
  ASSERT_EQ(c.kind, Kind::kEncoders);
  ASSERT_EQ(c.count, 4);
  EXPECT_EQ(c.values[0], 1);
  EXPECT_EQ(c.values[1], -2);
  EXPECT_EQ(c.values[2], 3000000000LL);
  EXPECT_EQ(c.values[3], -9223372036854775807LL);

  const Answer c1 = ParseAnswer("C=42");
  ASSERT_EQ(c1.kind, Kind::kEncoders);
  EXPECT_EQ(c1.count, 1);
  EXPECT_EQ(c1.values[0], 42);

  const Answer s = ParseAnswer("S=120:-35");
  ASSERT_EQ(s.kind, Kind::kSpeeds);
  ASSERT_EQ(s.count, 2);
  EXPECT_EQ(s.values[0], 120);
  EXPECT_EQ(s.values[1], -35);
  EXPECT_EQ(ParseAnswer("S=7").count, 1);

  const Answer f = ParseAnswer("FF=16");
  ASSERT_EQ(f.kind, Kind::kFaults);
  EXPECT_EQ(f.fault_flags, 16);
  EXPECT_EQ(ParseAnswer("FF=0").fault_flags, 0);
  EXPECT_EQ(ParseAnswer("FF=255").fault_flags, 255);

  const Answer id = ParseAnswer("FID=Roboteq v2.0 SBL2360 01/01/2020");
  ASSERT_EQ(id.kind, Kind::kFirmware);
  EXPECT_EQ(id.text, "Roboteq v2.0 SBL2360 01/01/2020");
}

TEST(RoboteqProtocol, RecognizesEchoedCommandLines) {
  for (const char* echo : {"^ECHOF 1", "^RWD 200", "?C", "?FF", "!G 1 500", "!EX", "?FID"})
    EXPECT_EQ(ParseAnswer(echo).kind, Kind::kEcho) << echo;
}

TEST(RoboteqProtocol, RejectsMalformedAnswers) {
  for (const char* bad : {"", "C=", "C=1:2:3", "C=1:2:3:4:5", "C=1:2:x:4", "C=1::3:4", "C=+-1", "FF=", "FF=256",
                          "FF=-1", "FF=1x", "S=1:2:3", "hello", "++", "C=99999999999999999999",
                          "C=1:2\x01:3:4", "\x7f+"})
    EXPECT_EQ(ParseAnswer(bad).kind, Kind::kMalformed) << bad;
}

TEST(RoboteqProtocol, NamesFaultFlags) {
  EXPECT_EQ(FaultNames(0), "");
  EXPECT_EQ(FaultNames(1 << kEmergencyStop), "emergency stop");
  EXPECT_EQ(FaultNames(0x09), "overheat, short circuit");
  EXPECT_EQ(FaultNames(0xE0), "motor/sensor fault, MOSFET failure, default configuration");
}

TEST(RoboteqLineSplitter, JoinsALineSplitAcrossReads) {
  LineSplitter s;
  std::vector<std::string> lines;
  s.Feed("C=1:2", 5, lines);
  EXPECT_TRUE(lines.empty());
  EXPECT_EQ(s.buffered(), 5u);
  s.Feed(":3:4\r+", 6, lines);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "C=1:2:3:4");
  s.Feed("\r", 1, lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1], "+");
}

TEST(RoboteqLineSplitter, ResynchronizesAfterGarbage) {
  LineSplitter s(16);
  std::vector<std::string> lines;
  const std::string garbage = "\x01\x02zz\r\r\n+\r";   // a garbage line, an empty one, a LF, then an answer
  s.Feed(garbage.data(), garbage.size(), lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(ParseAnswer(lines[0]).kind, Kind::kMalformed);
  EXPECT_EQ(lines[1], "+");

  lines.clear();
  const std::string overlong = std::string(40, 'x') + "\rFF=3\r";   // no CR within 16 bytes
  s.Feed(overlong.data(), overlong.size(), lines);
  EXPECT_EQ(s.overflows(), 1u);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "FF=3");
}

// ---------------------------------------------------------------- a fake controller

// Answers as docs/hil_wire.md says the controller does, on the master side of a
// pseudo-terminal: echo on at first, `^ECHOF 1` turns it off (after echoing itself).
class FakeController {
 public:
  std::string path() const { return line_.path(); }
  void Hangup() { line_.Hangup(); }
  std::vector<std::string> Received() const { return line_.Received(); }
  int Count(const std::string& prefix) const { return line_.CountStartingWith(prefix); }

  std::mutex mu_;
  bool echo_ = true;
  bool echo_stays_on_ = false;   // ignores ^ECHOF
  bool silent_ = false;          // answers nothing
  bool hold_ = false;            // answers nothing until released (then answers what was held)
  bool refuse_g_ = false;
  bool refuse_rwd_ = false;
  bool split_ = false;           // writes every answer in two parts, a moment apart
  int fault_flags_ = 0;
  int rwd_ms_ = -1;
  std::string garbage_;          // written before every answer
  std::array<long long, 4> ticks_{1, -2, 3000000000LL, -4};

  void Release() {
    std::vector<std::string> held;
    {
      std::lock_guard<std::mutex> lock(mu_);
      hold_ = false;
      held.swap(held_);
    }
    for (const auto& cmd : held) Answer(cmd);
  }

 private:
  void OnLine(const std::string& cmd) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (hold_) {
        held_.push_back(cmd);
        return;
      }
    }
    Answer(cmd);
  }

  void Answer(const std::string& cmd) {
    std::string out;
    bool split = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (silent_) return;
      split = split_;
      if (echo_) out += cmd + "\r";
      out += garbage_;
      out += Reply(cmd) + "\r";
    }
    if (!split) {
      line_.Write(out);
      return;
    }
    const std::size_t half = out.size() / 2;
    line_.Write(out.substr(0, half));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    line_.Write(out.substr(half));
  }

  std::string Reply(const std::string& cmd) {   // under mu_
    if (cmd == "^ECHOF 1") {
      if (!echo_stays_on_) echo_ = false;
      return "+";
    }
    if (cmd.rfind("^RWD ", 0) == 0) {
      if (refuse_rwd_) return "-";
      rwd_ms_ = std::stoi(cmd.substr(5));
      return "+";
    }
    if (cmd == "?C")
      return "C=" + std::to_string(ticks_[0]) + ":" + std::to_string(ticks_[1]) + ":" + std::to_string(ticks_[2]) +
             ":" + std::to_string(ticks_[3]);
    if (cmd == "?FF") return "FF=" + std::to_string(fault_flags_);
    int ch = 0, v = 0;
    if (std::sscanf(cmd.c_str(), "!G %d %d", &ch, &v) == 2)
      return refuse_g_ || ch < 1 || ch > 2 || v < -1000 || v > 1000 ? "-" : "+";
    return "-";
  }

  std::vector<std::string> held_;
  test::FakeLineDevice line_{'\r', "", [this](const std::string& cmd) { OnLine(cmd); }};   // last: reads at once
};

RoboteqDriver::Params TestParams(const std::string& path) {
  RoboteqDriver::Params p;
  p.device_path = path;
  p.max_wheel_speed_radps = 6.0;
  p.answer_timeout_s = 1.0;   // a loaded test machine: no spurious timeouts
  p.stale_after_s = 5.0;
  return p;
}

// ---------------------------------------------------------------- driver

TEST(RoboteqDriver, ParamsValidateNamesTheField) {
  RoboteqDriver::Params p = TestParams("/dev/null");
  p.encoder_rate_hz = 0;
  const std::string what = WhatThrown<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(what.find("encoder_rate_hz = 0"), std::string::npos) << what;
  p = TestParams("");
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = TestParams("/dev/x");
  p.watchdog_s = 70;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(RoboteqDriver, StartThrowsNamingAMissingPath) {
  RobotClock clock;
  clock.Start();
  RoboteqDriver driver(TestParams("/nonexistent/roboteq"), clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_NE(what.find("/nonexistent/roboteq"), std::string::npos) << what;
}

TEST(RoboteqDriver, StartThrowsWhenTheControllerDoesNotAnswer) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  Locked(fake.mu_, [&] { fake.silent_ = true; });
  RoboteqDriver::Params p = TestParams(fake.path());
  p.handshake_timeout_s = 0.1;
  RoboteqDriver driver(p, clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_NE(what.find(fake.path()), std::string::npos) << what;
  EXPECT_NE(what.find("^ECHOF 1"), std::string::npos) << what;
}

TEST(RoboteqDriver, StartThrowsWhenTheControllerRefuses) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  Locked(fake.mu_, [&] { fake.refuse_rwd_ = true; });
  RoboteqDriver driver(TestParams(fake.path()), clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_NE(what.find(fake.path()), std::string::npos) << what;
  EXPECT_NE(what.find("refused '^RWD 200'"), std::string::npos) << what;
}

TEST(RoboteqDriver, StartTurnsEchoOffThenSetsTheWatchdog) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  const auto r = fake.Received();
  ASSERT_GE(r.size(), 2u);
  EXPECT_EQ(r[0], "^ECHOF 1");
  EXPECT_EQ(r[1], "^RWD 200");
  std::lock_guard<std::mutex> lock(fake.mu_);
  EXPECT_EQ(fake.rwd_ms_, 200);
  EXPECT_FALSE(fake.echo_);
}

TEST(RoboteqDriver, PollsEncodersIntoSamplesInTheHalWheelOrder) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver driver(TestParams(fake.path()), clock);
  const double t_before = clock.Now();
  driver.Start();
  std::vector<hal::WheelEncoderSample> samples;
  ASSERT_TRUE(DrainAtLeast(driver, samples, 3));
  for (const auto& s : samples) {
    EXPECT_EQ(s.ticks[0], 1);
    EXPECT_EQ(s.ticks[1], -2);
    EXPECT_EQ(s.ticks[2], 3000000000LL);
    EXPECT_EQ(s.ticks[3], -4);
    EXPECT_GE(s.t_s, t_before);
    EXPECT_LE(s.t_s, s.t_arrival_s);   // the midpoint of write and arrival
  }
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_GT(samples[i].t_s, samples[i - 1].t_s);
  EXPECT_GE(fake.Count("?FF"), 1);
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);
  const auto c = driver.Counters();
  EXPECT_GE(c.frames, 5u);   // 2 configuration answers, 3 samples
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_GT(c.bytes, 0u);
  EXPECT_GE(c.sent, c.frames);
}

TEST(RoboteqDriver, SendsBothChannelsBeforeTheNextQuery) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  hal::WheelVelocityCommand cmd;
  cmd.velocity_radps = {1.5, 3.0, 3.0, 6.0};   // left (1.5 + 3) / 2 = 2.25 -> 375, right (3 + 6) / 2 = 4.5 -> 750
  driver.SetWheelCommand(cmd);
  ASSERT_TRUE(WaitUntil([&] { return fake.Count("!G 2") >= 1; }));
  const auto r = fake.Received();
  const auto it = std::find(r.begin(), r.end(), "!G 1 375");
  ASSERT_NE(it, r.end());
  ASSERT_NE(it + 1, r.end());
  EXPECT_EQ(*(it + 1), "!G 2 750");
  EXPECT_EQ(fake.Count("!G"), 2);

  cmd.velocity_radps = {-20.0, 20.0, -20.0, 20.0};   // clamped
  driver.SetWheelCommand(cmd);
  ASSERT_TRUE(WaitUntil([&] { return fake.Count("!G 2 1000") >= 1; }));
  EXPECT_EQ(fake.Count("!G 1 -1000"), 1);
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);
}

TEST(RoboteqDriver, ANewerCommandReplacesOneNotYetSent) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver::Params p = TestParams(fake.path());
  p.answer_timeout_s = 10.0;
  RoboteqDriver driver(p, clock);
  driver.Start();
  Locked(fake.mu_, [&] { fake.hold_ = true; });
  // The driver's one request in flight now waits for its answer: commands queue up.
  const int queries = fake.Count("?");
  ASSERT_TRUE(WaitUntil([&] { return fake.Count("?") > queries; }));
  hal::WheelVelocityCommand a, b;
  a.velocity_radps = {0.6, 0.6, 0.6, 0.6};   // 100
  b.velocity_radps = {1.2, 1.8, 1.2, 1.8};   // 200, 300
  driver.SetWheelCommand(a);
  driver.SetWheelCommand(b);
  fake.Release();
  ASSERT_TRUE(WaitUntil([&] { return fake.Count("!G 2") >= 1; }));
  EXPECT_EQ(fake.Count("!G 1 100"), 0);
  EXPECT_EQ(fake.Count("!G 1 200"), 1);
  EXPECT_EQ(fake.Count("!G 2 300"), 1);
}

TEST(RoboteqDriver, StopSendsAQueuedCommandFirst) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  driver.SetWheelCommand(hal::WheelVelocityCommand{});
  driver.Stop();
  EXPECT_EQ(fake.Count("!G 1 0"), 1);
  EXPECT_EQ(fake.Count("!G 2 0"), 1);
  driver.Stop();   // idempotent
}

TEST(RoboteqDriver, ReportsEmergencyStopAndFaultFlags) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  Locked(fake.mu_, [&] { fake.fault_flags_ = 1 << 4; });
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kEmergencyStop; }));
  Locked(fake.mu_, [&] { fake.fault_flags_ = 0x09; });
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kFault; }));
  const std::string detail = driver.Health(clock.Now()).detail;
  EXPECT_NE(detail.find("overheat"), std::string::npos) << detail;
  EXPECT_NE(detail.find("short circuit"), std::string::npos) << detail;
  Locked(fake.mu_, [&] { fake.fault_flags_ = 0; });
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kOk; }));
}

TEST(RoboteqDriver, CountsRefusedCommandsAndSaysSo) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  Locked(fake.mu_, [&] { fake.refuse_g_ = true; });
  hal::WheelVelocityCommand cmd;
  cmd.velocity_radps = {3.0, 3.0, 3.0, 3.0};
  driver.SetWheelCommand(cmd);
  ASSERT_TRUE(WaitUntil([&] { return driver.Counters().dropped >= 2; }));
  const hal::DeviceStatus h = driver.Health(clock.Now());
  EXPECT_EQ(h.health, hal::DeviceHealth::kFault);
  EXPECT_NE(h.detail.find("refused"), std::string::npos) << h.detail;
  EXPECT_NE(h.detail.find("!G 2 500"), std::string::npos) << h.detail;
  Locked(fake.mu_, [&] { fake.refuse_g_ = false; });
  driver.SetWheelCommand(cmd);
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kOk; }));
}

TEST(RoboteqDriver, SkipsEchoAndGarbageLines) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  Locked(fake.mu_, [&] {
    fake.echo_stays_on_ = true;                // every answer follows its echo
    fake.garbage_ = "\x05\x80junk\r" "C=1:2\r";   // garbage, and a cut encoder answer
  });
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  std::vector<hal::WheelEncoderSample> samples;
  ASSERT_TRUE(DrainAtLeast(driver, samples, 3));
  for (const auto& s : samples) EXPECT_EQ(s.ticks[2], 3000000000LL);
  const auto c = driver.Counters();
  EXPECT_GE(c.malformed, 3u);   // a junk line and a cut answer before each of the answers
  EXPECT_EQ(driver.answer_timeouts(), 0u);
}

TEST(RoboteqDriver, TakesAnswersSplitAcrossReads) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  Locked(fake.mu_, [&] { fake.split_ = true; });
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  std::vector<hal::WheelEncoderSample> samples;
  ASSERT_TRUE(DrainAtLeast(driver, samples, 3));
  for (const auto& s : samples) EXPECT_EQ(s.ticks[3], -4);
  EXPECT_EQ(driver.Counters().malformed, 0u);
}

TEST(RoboteqDriver, StaleWhenTheControllerStopsAnswering) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver::Params p = TestParams(fake.path());
  p.answer_timeout_s = 0.05;
  p.stale_after_s = 0.1;
  RoboteqDriver driver(p, clock);
  driver.Start();
  std::vector<hal::WheelEncoderSample> samples;
  ASSERT_TRUE(DrainAtLeast(driver, samples, 1));
  Locked(fake.mu_, [&] { fake.silent_ = true; });
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kStale; }));
  EXPECT_NE(driver.Health(clock.Now()).detail.find("no encoder answer"), std::string::npos);
  ASSERT_TRUE(WaitUntil([&] { return driver.answer_timeouts() >= 1; }));
  Locked(fake.mu_, [&] { fake.silent_ = false; });
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kOk; }));
}

TEST(RoboteqDriver, FaultWhenTheLinkIsGone) {
  RobotClock clock;
  clock.Start();
  FakeController fake;
  RoboteqDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  fake.Hangup();
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kFault; }));
  EXPECT_NE(driver.Health(clock.Now()).detail.find("link lost"), std::string::npos)
      << driver.Health(clock.Now()).detail;
  driver.Stop();
}

TEST(RoboteqDriver, HealthBeforeStartIsAFault) {
  RobotClock clock;
  clock.Start();
  RoboteqDriver driver(TestParams("/dev/whatever"), clock);
  EXPECT_EQ(driver.Health(0.0).health, hal::DeviceHealth::kFault);
}

}  // namespace
}  // namespace waco::drivers::roboteq
