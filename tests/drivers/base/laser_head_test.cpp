// The laser head: the ASCII codec against lines written out from
// docs/hil_wire.md ("Laser head"), and the driver against a fake head played by
// the test on a pseudo-terminal.

#include <gtest/gtest.h>

#include <array>
#include <mutex>
#include <string>
#include <vector>

#include "drivers/support/fake_line_device.hpp"
#include "drivers/support/test_helpers.hpp"
#include "waco/drivers/laser_head/laser_head_driver.hpp"
#include "waco/drivers/laser_head/laser_head_protocol.hpp"

namespace waco::drivers::laser_head {
namespace {

using Kind = Answer::Kind;
using test::DrainAtLeast;
using test::Locked;
using test::WaitUntil;
using test::WhatThrown;

// ---------------------------------------------------------------- protocol

TEST(LaserHeadProtocol, FormatsRequestsEndingWithCrLf) {
  EXPECT_EQ(FormatMeasure(0), "s0g\r\n");
  EXPECT_EQ(FormatMeasure(2), "s2g\r\n");
  EXPECT_EQ(FormatStop(1), "s1c\r\n");
}

TEST(LaserHeadProtocol, ParsesDistancesIn0p1Millimetres) {
  const Answer a = ParseAnswer("g0g+00012345");
  ASSERT_EQ(a.kind, Kind::kDistance);
  EXPECT_EQ(a.device_id, 0);
  EXPECT_DOUBLE_EQ(a.distance_m, 1.2345);
  const Answer zero = ParseAnswer("g1g+00000000");
  ASSERT_EQ(zero.kind, Kind::kDistance);
  EXPECT_EQ(zero.device_id, 1);
  EXPECT_DOUBLE_EQ(zero.distance_m, 0.0);
  const Answer max = ParseAnswer("g2g+99999999");
  ASSERT_EQ(max.kind, Kind::kDistance);
  EXPECT_DOUBLE_EQ(max.distance_m, 9999.9999);
  EXPECT_EQ(ParseAnswer("g9g+00000001").device_id, 9);
}

TEST(LaserHeadProtocol, ParsesErrorsAndStops) {
  const Answer e = ParseAnswer("g2@E255");
  ASSERT_EQ(e.kind, Kind::kError);
  EXPECT_EQ(e.device_id, 2);
  EXPECT_EQ(e.error_code, 255);
  EXPECT_EQ(ParseAnswer("g0@E252").error_code, 252);
  EXPECT_EQ(ParseAnswer("g1@E256").error_code, 256);
  const Answer s = ParseAnswer("g1?");
  ASSERT_EQ(s.kind, Kind::kStopped);
  EXPECT_EQ(s.device_id, 1);
}

TEST(LaserHeadProtocol, RejectsMalformedAnswers) {
  for (const char* bad : {"", "g", "g0", "g0g", "g0g+1234567", "g0g+123456789", "g0g-00012345", "g0g+0001234x",
                          "g0g00012345", "gXg+00012345", "G0g+00012345", "g0@E25", "g0@E2555", "g0@e255",
                          "g0@Ex55", "s0g", "g0?x", "g0g+00012345 ", "\x01g0?"})
    EXPECT_EQ(ParseAnswer(bad).kind, Kind::kMalformed) << bad;
}

TEST(LaserHeadProtocol, NamesErrorCodes) {
  EXPECT_EQ(ErrorName(255), "no return");
  EXPECT_EQ(ErrorName(256), "signal too strong");
  EXPECT_EQ(ErrorName(252), "out of temperature range");
  EXPECT_EQ(ErrorName(203), "invalid command");
  EXPECT_EQ(ErrorName(999), "error 999");
  EXPECT_TRUE(IsMeasurementOutcome(255));
  EXPECT_TRUE(IsMeasurementOutcome(256));
  EXPECT_FALSE(IsMeasurementOutcome(252));
  EXPECT_FALSE(IsMeasurementOutcome(203));
}

TEST(LaserHeadLineSplitter, JoinsALineSplitAcrossReadsAndDropsItsCr) {
  LineSplitter s;
  std::vector<std::string> lines;
  s.Feed("g0g+0001", 8, lines);
  EXPECT_TRUE(lines.empty());
  s.Feed("2345\r", 5, lines);   // cut between CR and LF
  EXPECT_TRUE(lines.empty());
  s.Feed("\ng1?\r\n", 6, lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "g0g+00012345");
  EXPECT_EQ(lines[1], "g1?");
}

TEST(LaserHeadLineSplitter, ResynchronizesAfterGarbage) {
  LineSplitter s(16);
  std::vector<std::string> lines;
  const std::string in = "\xff\x01noise\r\n\r\ng2@E255\r\n";
  s.Feed(in.data(), in.size(), lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(ParseAnswer(lines[0]).kind, Kind::kMalformed);
  EXPECT_EQ(lines[1], "g2@E255");

  lines.clear();
  const std::string overlong = std::string(50, 'z') + "g0g+00012345\r\ng1g+00000010\r\n";
  s.Feed(overlong.data(), overlong.size(), lines);
  EXPECT_EQ(s.overflows(), 1u);
  ASSERT_EQ(lines.size(), 1u);   // the overlong line is skipped up to its LF, the next one is taken
  EXPECT_EQ(lines[0], "g1g+00000010");
}

// ---------------------------------------------------------------- a fake head

// Three sensors on the master side of a pseudo-terminal. In auto mode each
// `sNg` is answered with answers_[N] (nothing when empty); the test may also
// write any bytes itself.
class FakeHead {
 public:
  std::string path() const { return line_.path(); }
  void Hangup() { line_.Hangup(); }
  void Write(const std::string& bytes) { line_.Write(bytes); }
  std::vector<std::string> Received() const { return line_.Received(); }
  int Count(const std::string& line) const { return line_.Count(line); }

  std::mutex mu_;
  bool auto_ = false;
  std::array<std::string, 3> answers_;

 private:
  void OnLine(const std::string& line) {
    std::string answer;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (auto_ && line.size() == 3 && line[0] == 's' && line[2] == 'g' && line[1] >= '0' && line[1] <= '2')
        answer = answers_[line[1] - '0'];
    }
    if (!answer.empty()) Write(answer + "\r\n");
  }

  test::FakeLineDevice line_{'\n', "\r", [this](const std::string& line) { OnLine(line); }};   // last: reads at once
};

LaserHeadDriver::Params TestParams(const std::string& path) {
  LaserHeadDriver::Params p;
  p.device_path = path;
  p.answer_timeout_s = 10.0;   // long unless a test times out on purpose
  return p;
}

// ---------------------------------------------------------------- driver

TEST(LaserHeadDriver, ParamsValidateNamesTheField) {
  LaserHeadDriver::Params p = TestParams("/dev/x");
  p.answer_timeout_s = -1;
  const std::string what = WhatThrown<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(what.find("answer_timeout_s"), std::string::npos) << what;
  EXPECT_THROW(TestParams("").Validate(), std::invalid_argument);
}

TEST(LaserHeadDriver, StartThrowsNamingAMissingPath) {
  RobotClock clock;
  clock.Start();
  LaserHeadDriver driver(TestParams("/nonexistent/laser_head"), clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_NE(what.find("/nonexistent/laser_head"), std::string::npos) << what;
}

TEST(LaserHeadDriver, MatchesAnswersOutOfOrderById) {
  RobotClock clock;
  clock.Start();
  FakeHead fake;
  LaserHeadDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);   // idle
  const double t_before = clock.Now();
  driver.Trigger(7);
  ASSERT_TRUE(WaitUntil([&] { return fake.Received().size() >= 3; }));
  EXPECT_EQ(fake.Received(), (std::vector<std::string>{"s0g", "s1g", "s2g"}));
  fake.Write("g2g+00020000\r\n");
  fake.Write("g0g+000");           // an answer cut in two
  fake.Write("10000\r\n");
  fake.Write("g1@E255\r\n");       // no return
  std::vector<hal::LaserDistanceReading> readings;
  ASSERT_TRUE(DrainAtLeast(driver, readings, 1));
  ASSERT_EQ(readings.size(), 1u);
  const auto& r = readings[0];
  EXPECT_EQ(r.trigger_id, 7u);
  ASSERT_TRUE(r.range_m[0].has_value());
  EXPECT_DOUBLE_EQ(*r.range_m[0], 1.0);
  EXPECT_FALSE(r.range_m[1].has_value());
  ASSERT_TRUE(r.range_m[2].has_value());
  EXPECT_DOUBLE_EQ(*r.range_m[2], 2.0);
  EXPECT_GE(r.t_s, t_before);
  EXPECT_LE(r.t_s, r.t_arrival_s);
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);
  const auto c = driver.Counters();
  EXPECT_EQ(c.frames, 3u);
  EXPECT_EQ(c.sent, 3u);
  EXPECT_EQ(c.malformed, 0u);
}

TEST(LaserHeadDriver, ServesTriggersOneAtATimeInOrder) {
  RobotClock clock;
  clock.Start();
  FakeHead fake;
  LaserHeadDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  driver.Trigger(1);
  driver.Trigger(2);
  ASSERT_TRUE(WaitUntil([&] { return fake.Received().size() >= 3; }));
  EXPECT_EQ(fake.Received().size(), 3u);   // the second waits for the first's answers
  fake.Write("g0g+00010000\r\ng1g+00010000\r\ng2g+00010000\r\n");
  ASSERT_TRUE(WaitUntil([&] { return fake.Received().size() >= 6; }));
  fake.Write("g1g+00020000\r\ng2g+00020000\r\ng0g+00020000\r\n");
  std::vector<hal::LaserDistanceReading> readings;
  ASSERT_TRUE(DrainAtLeast(driver, readings, 2));
  ASSERT_EQ(readings.size(), 2u);
  EXPECT_EQ(readings[0].trigger_id, 1u);
  EXPECT_EQ(readings[1].trigger_id, 2u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(readings[0].range_m[i].value_or(-1), 1.0);
    EXPECT_DOUBLE_EQ(readings[1].range_m[i].value_or(-1), 2.0);
  }
  EXPECT_LE(readings[0].t_arrival_s, readings[1].t_s);
}

TEST(LaserHeadDriver, TimeoutMarksSilentSensorsAndIsStaleUntilAFullAnswer) {
  RobotClock clock;
  clock.Start();
  FakeHead fake;
  Locked(fake.mu_, [&] {
    fake.auto_ = true;
    fake.answers_ = {"g0g+00005000", "", "g2g+00007000"};   // lds_1 is silent
  });
  LaserHeadDriver::Params p = TestParams(fake.path());
  p.answer_timeout_s = 0.2;
  LaserHeadDriver driver(p, clock);
  driver.Start();
  driver.Trigger(3);
  std::vector<hal::LaserDistanceReading> readings;
  ASSERT_TRUE(DrainAtLeast(driver, readings, 1));
  EXPECT_EQ(readings[0].trigger_id, 3u);
  EXPECT_DOUBLE_EQ(readings[0].range_m[0].value_or(-1), 0.5);
  EXPECT_FALSE(readings[0].range_m[1].has_value());
  EXPECT_DOUBLE_EQ(readings[0].range_m[2].value_or(-1), 0.7);
  EXPECT_GE(readings[0].t_arrival_s - readings[0].t_s, p.answer_timeout_s);   // delivered at the timeout, not before
  hal::DeviceStatus h = driver.Health(clock.Now());
  EXPECT_EQ(h.health, hal::DeviceHealth::kStale);
  EXPECT_NE(h.detail.find("lds_1"), std::string::npos) << h.detail;
  EXPECT_EQ(h.detail.find("lds_0"), std::string::npos) << h.detail;
  EXPECT_NE(h.detail.find("trigger 3"), std::string::npos) << h.detail;
  ASSERT_TRUE(WaitUntil([&] { return fake.Count("s1c") == 1; }));   // the silent one is cleared
  EXPECT_EQ(fake.Count("s0c"), 0);

  Locked(fake.mu_, [&] { fake.answers_[1] = "g1g+00006000"; });
  driver.Trigger(4);
  readings.clear();
  ASSERT_TRUE(DrainAtLeast(driver, readings, 1));
  EXPECT_EQ(readings[0].trigger_id, 4u);
  EXPECT_DOUBLE_EQ(readings[0].range_m[1].value_or(-1), 0.6);
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);
}

TEST(LaserHeadDriver, DropsLateUnknownAndRepeatedAnswers) {
  RobotClock clock;
  clock.Start();
  FakeHead fake;
  LaserHeadDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  fake.Write("g0g+00010000\r\n");   // nothing in flight: late
  ASSERT_TRUE(WaitUntil([&] { return driver.Counters().dropped >= 1; }));
  driver.Trigger(9);
  ASSERT_TRUE(WaitUntil([&] { return fake.Received().size() >= 3; }));
  fake.Write("g7g+00010000\r\n");   // no such sensor
  fake.Write("g0g+00030000\r\n");
  fake.Write("g0g+00040000\r\n");   // lds_0 again
  fake.Write("g1?\r\n");            // an answer to a stop / clear: ignored
  fake.Write("\x02\x03 noise\r\n"); // garbage
  fake.Write("g1g+00031000\r\ng2g+00032000\r\n");
  std::vector<hal::LaserDistanceReading> readings;
  ASSERT_TRUE(DrainAtLeast(driver, readings, 1));
  EXPECT_DOUBLE_EQ(readings[0].range_m[0].value_or(-1), 3.0);
  EXPECT_DOUBLE_EQ(readings[0].range_m[1].value_or(-1), 3.1);
  EXPECT_DOUBLE_EQ(readings[0].range_m[2].value_or(-1), 3.2);
  const auto c = driver.Counters();
  EXPECT_EQ(c.dropped, 3u);     // the late one, g7, the repeated g0
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_EQ(c.frames, 7u);      // all well-formed answers, g1? included
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);
}

TEST(LaserHeadDriver, ASensorErrorIsAFaultUntilAClearTrigger) {
  RobotClock clock;
  clock.Start();
  FakeHead fake;
  Locked(fake.mu_, [&] {
    fake.auto_ = true;
    fake.answers_ = {"g0@E252", "g1@E256", "g2@E255"};
  });
  LaserHeadDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  driver.Trigger(1);
  std::vector<hal::LaserDistanceReading> readings;
  ASSERT_TRUE(DrainAtLeast(driver, readings, 1));
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(readings[0].range_m[i].has_value());
  const hal::DeviceStatus h = driver.Health(clock.Now());
  EXPECT_EQ(h.health, hal::DeviceHealth::kFault);
  EXPECT_NE(h.detail.find("lds_0: out of temperature range (E252)"), std::string::npos) << h.detail;
  EXPECT_EQ(h.detail.find("lds_1"), std::string::npos) << h.detail;   // too strong is a measurement outcome
  Locked(fake.mu_, [&] { fake.answers_[0] = "g0g+00001000"; });
  driver.Trigger(2);
  readings.clear();
  ASSERT_TRUE(DrainAtLeast(driver, readings, 1));
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);
}

TEST(LaserHeadDriver, FaultWhenTheLinkIsGone) {
  RobotClock clock;
  clock.Start();
  FakeHead fake;
  LaserHeadDriver driver(TestParams(fake.path()), clock);
  driver.Start();
  fake.Hangup();
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kFault; }));
  EXPECT_NE(driver.Health(clock.Now()).detail.find("link lost"), std::string::npos);
  driver.Stop();
  driver.Stop();
}

}  // namespace
}  // namespace waco::drivers::laser_head
