// The VLP-16 driver over real UDP on loopback: hand-built datagrams from a
// UdpSocket to the driver's port, scans out of Drain, counters, health.
// No timed assertions: waits are bounded polls for a condition.

#include "waco/drivers/vlp16/vlp16_driver.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "drivers/support/test_helpers.hpp"
#include "packet_bytes.hpp"

namespace waco::drivers::vlp16 {
namespace {

using waco::test::WhatThrown;

constexpr double kPacketUs = 1327.104;
constexpr double kBlockUs = 110.592;

// Polls `done` every millisecond for at most 10 s.
bool WaitFor(const std::function<bool()>& done) { return waco::test::WaitUntil(done, 10.0); }

// Packet i of a sensor at 600 rpm starting at azimuth 350 deg; every record 10 m.
test::DataBytes SpinningPacket(int i, std::uint32_t ts0_us = 100'000'000u) {
  test::DataBytes d;
  for (int k = 0; k < 12; ++k) {
    const double t_s = (i * kPacketUs + k * kBlockUs) * 1e-6;
    d.SetBlock(k, static_cast<std::uint16_t>(std::fmod(35000.0 + 360000.0 * t_s, 36000.0)));
  }
  d.SetAllRecords(5000, 7);
  d.SetTimestamp(static_cast<std::uint32_t>(ts0_us + std::llround(i * kPacketUs)));
  return d;
}

Vlp16Driver::Params LoopbackParams() {
  Vlp16Driver::Params p;
  p.data = {"127.0.0.1", 0};
  p.position = common::Endpoint{"127.0.0.1", 0};
  return p;
}

class Vlp16DriverTest : public ::testing::Test {
 protected:
  void SetUp() override { clock_.Start(); }
  void Send(int port, const std::vector<std::uint8_t>& bytes, std::size_t n) {
    ASSERT_TRUE(sender_.SendTo({"127.0.0.1", port}, bytes.data(), n)) << sender_.error();
  }
  void Send(int port, const std::vector<std::uint8_t>& bytes) { Send(port, bytes, bytes.size()); }
  RobotClock clock_;
  common::UdpSocket sender_ = common::UdpSocket::Unbound();
};

TEST_F(Vlp16DriverTest, UdpRoundTripEndsInAScan) {
  Vlp16Driver driver(LoopbackParams(), clock_);
  driver.Start();
  const int port = driver.data_port();
  ASSERT_GT(port, 0);
  // Wraps at packets ~2 and ~78: one full revolution in 100 packets.
  const int n = 100;
  std::uint64_t bytes = 0;
  for (int i = 0; i < n; ++i) {
    const test::DataBytes d = SpinningPacket(i);
    Send(port, d.b);
    bytes += 1206;
    if (i % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));   // be gentle with the socket buffer
  }
  std::vector<hal::LidarScan> scans;
  ASSERT_TRUE(WaitFor([&] {
    driver.Drain(scans);
    return driver.Counters().frames == static_cast<std::uint64_t>(n);
  })) << "frames " << driver.Counters().frames;
  driver.Drain(scans);
  ASSERT_EQ(scans.size(), 1u);
  const hal::LidarScan& scan = scans[0];
  EXPECT_EQ(scan.sequence, 0u);
  EXPECT_NEAR(scan.t_end_s - scan.t_start_s, 0.1, 2e-4);
  EXPECT_GE(scan.t_arrival_s, 0.0);
  EXPECT_LE(scan.t_arrival_s, clock_.Now());
  EXPECT_GT(scan.points.size(), 900u * 32u);   // ~904 blocks of 32 returns
  EXPECT_EQ(scan.points.size() % 32u, 0u);
  EXPECT_EQ(scan.points[1].ring, 8);
  EXPECT_FLOAT_EQ(scan.points[1].intensity, 7.f);
  const auto& p = scan.points[0];   // laser 0 (-15 deg) at the wrap, just past 0 deg
  EXPECT_NEAR(p.z_m, -10.0 * std::sin(15.0 * 3.14159265358979323846 / 180.0), 1e-5);
  EXPECT_GT(p.x_m, 9.6);
  const LinkCountersSnapshot c = driver.Counters();
  EXPECT_EQ(c.bytes, bytes);
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_EQ(c.dropped, 0u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(driver.AssemblerCounters().scans, 1u);
  EXPECT_NE(driver.Health(clock_.Now()).health, hal::DeviceHealth::kFault);
  driver.Stop();
}

TEST_F(Vlp16DriverTest, MalformedAndForeignDatagramsAreCountedAndSkipped) {
  Vlp16Driver driver(LoopbackParams(), clock_);
  driver.Start();
  const int port = driver.data_port();
  std::uint64_t bytes = 0;
  auto send = [&](const std::vector<std::uint8_t>& b, std::size_t size) {
    Send(port, b, size);
    bytes += size;
  };
  const std::vector<std::uint8_t> big(3000, 0xAB);   // longer than the driver's buffer
  test::DataBytes bad_flag = SpinningPacket(50);
  bad_flag.b[300] = 0x00;
  test::DataBytes dual = SpinningPacket(51);
  dual.b[1204] = 0x39;
  std::vector<std::uint8_t> longer = SpinningPacket(52).b;
  longer.push_back(0);
  for (int i = 0; i < 100; ++i) {
    const test::DataBytes d = SpinningPacket(i);
    send(d.b, 1206);
    if (i == 10) send(d.b, 1205);
    if (i == 20) send(longer, 1207);
    if (i == 30) send(big, 10);
    if (i == 40) send(big, big.size());
    if (i == 50) send(bad_flag.b, 1206);
    if (i == 60) send(dual.b, 1206);
  }
  std::vector<hal::LidarScan> scans;
  ASSERT_TRUE(WaitFor([&] {
    driver.Drain(scans);
    const auto c = driver.Counters();
    return c.frames == 100 && c.malformed == 5 && c.dropped == 1;
  }));
  driver.Drain(scans);
  EXPECT_EQ(scans.size(), 1u);   // the stream went on through the garbage
  EXPECT_EQ(driver.Counters().bytes, bytes);
  EXPECT_EQ(driver.Counters().gaps, 0u);
  // A valid packet came after the refused ones: the stale detail names none.
  const hal::DeviceStatus later = driver.Health(clock_.Now() + 10.0);
  EXPECT_EQ(later.health, hal::DeviceHealth::kStale);
  EXPECT_EQ(later.detail.find("refused"), std::string::npos) << later.detail;
}

TEST_F(Vlp16DriverTest, DatagramsFromAnotherSenderAreDropped) {
  Vlp16Driver::Params params = LoopbackParams();
  params.source_host = "127.0.0.2";
  Vlp16Driver driver(params, clock_);
  driver.Start();
  for (int i = 0; i < 5; ++i) Send(driver.data_port(), SpinningPacket(i).b);
  ASSERT_TRUE(WaitFor([&] { return driver.Counters().dropped == 5; }));
  EXPECT_EQ(driver.Counters().frames, 0u);
  EXPECT_EQ(driver.Counters().bytes, 5u * 1206u);
}

TEST_F(Vlp16DriverTest, ReadsThePositionPacket) {
  Vlp16Driver driver(LoopbackParams(), clock_);
  driver.Start();
  ASSERT_GT(driver.position_port(), 0);
  EXPECT_NE(driver.position_port(), driver.data_port());
  EXPECT_FALSE(driver.LastPosition().has_value());
  const std::string sentence = "$GPRMC,000010,V,,,,,,,010125,,,N*4A";
  Send(driver.position_port(), std::vector<std::uint8_t>(100, 1));   // malformed
  Send(driver.position_port(), test::PositionBytes(10'000'000u, 0, sentence + "\r\n"));
  ASSERT_TRUE(WaitFor([&] {
    const auto c = driver.PositionCounters();
    return c.frames == 1 && c.malformed == 1;
  }));
  const auto pos = driver.LastPosition();
  ASSERT_TRUE(pos.has_value());
  EXPECT_EQ(pos->packet.timestamp_us, 10'000'000u);
  EXPECT_EQ(pos->packet.pps, PpsStatus::kNone);
  EXPECT_EQ(pos->packet.nmea, sentence);
  EXPECT_EQ(driver.Counters().bytes, 0u);   // the data port's counters are its own
}

TEST_F(Vlp16DriverTest, PositionPortMayBeDisabled) {
  Vlp16Driver::Params params = LoopbackParams();
  params.position.reset();
  Vlp16Driver driver(params, clock_);
  driver.Start();
  EXPECT_GT(driver.data_port(), 0);
  EXPECT_EQ(driver.position_port(), 0);
}

TEST_F(Vlp16DriverTest, HealthGoesStaleWhenPacketsStop) {
  Vlp16Driver::Params params = LoopbackParams();
  params.stale_after_s = 0.2;
  Vlp16Driver driver(params, clock_);
  EXPECT_EQ(driver.Health(clock_.Now()).health, hal::DeviceHealth::kFault);   // not started
  const double before_start = clock_.Now();
  driver.Start();
  const double after_start = clock_.Now();
  // Nothing yet: ok during the first stale_after_s, stale after.
  EXPECT_EQ(driver.Health(before_start + 0.1).health, hal::DeviceHealth::kOk);
  const hal::DeviceStatus none = driver.Health(after_start + 0.25);
  EXPECT_EQ(none.health, hal::DeviceHealth::kStale);
  EXPECT_NE(none.detail.find("none since Start"), std::string::npos) << none.detail;
  EXPECT_NE(none.detail.find(std::to_string(driver.data_port())), std::string::npos) << none.detail;

  const double before_send = clock_.Now();
  Send(driver.data_port(), SpinningPacket(0).b);
  ASSERT_TRUE(WaitFor([&] { return driver.Counters().frames == 1; }));
  const double after_arrival = clock_.Now();
  EXPECT_EQ(driver.Health(before_send + 0.15).health, hal::DeviceHealth::kOk);
  // Packets stop: stale, saying since when; a refused datagram is named.
  Send(driver.data_port(), SpinningPacket(1).b, 1000);
  ASSERT_TRUE(WaitFor([&] { return driver.Counters().malformed == 1; }));
  const hal::DeviceStatus stale = driver.Health(after_arrival + 0.25);
  EXPECT_EQ(stale.health, hal::DeviceHealth::kStale);
  EXPECT_NE(stale.detail.find("no valid VLP-16 data packet"), std::string::npos) << stale.detail;
  EXPECT_NE(stale.detail.find("1000 bytes"), std::string::npos) << stale.detail;
  // They resume: ok again.
  const double before_resume = clock_.Now();
  Send(driver.data_port(), SpinningPacket(2).b);
  ASSERT_TRUE(WaitFor([&] { return driver.Counters().frames == 2; }));
  EXPECT_EQ(driver.Health(before_resume + 0.15).health, hal::DeviceHealth::kOk);
  driver.Stop();
  const hal::DeviceStatus stopped = driver.Health(clock_.Now());
  EXPECT_EQ(stopped.health, hal::DeviceHealth::kFault);
  EXPECT_FALSE(stopped.detail.empty());
}

TEST_F(Vlp16DriverTest, StartNamesTheEndpointItCannotBind) {
  Vlp16Driver first(LoopbackParams(), clock_);
  first.Start();
  Vlp16Driver::Params params;
  params.data = {"127.0.0.1", first.data_port()};
  params.position.reset();
  Vlp16Driver second(params, clock_);
  const std::string what = WhatThrown<std::runtime_error>([&] { second.Start(); });
  EXPECT_NE(what.find("127.0.0.1:" + std::to_string(first.data_port())), std::string::npos) << what;
  // The position port too, and the data socket is not left bound.
  Vlp16Driver::Params pos_clash = LoopbackParams();
  pos_clash.position = common::Endpoint{"127.0.0.1", first.data_port()};
  Vlp16Driver third(pos_clash, clock_);
  EXPECT_THROW(third.Start(), std::runtime_error);
  EXPECT_EQ(third.data_port(), 0);
}

TEST_F(Vlp16DriverTest, StartStopLifecycle) {
  Vlp16Driver driver(LoopbackParams(), clock_);
  driver.Stop();   // before Start: harmless
  driver.Start();
  EXPECT_THROW(driver.Start(), std::logic_error);
  driver.Stop();
  driver.Stop();   // idempotent
  EXPECT_EQ(driver.data_port(), 0);
  driver.Start();   // again, on a fresh port
  Send(driver.data_port(), SpinningPacket(0).b);
  ASSERT_TRUE(WaitFor([&] { return driver.Counters().frames == 1; }));
  driver.Stop();

  RobotClock unstarted;
  Vlp16Driver early(LoopbackParams(), unstarted);
  EXPECT_THROW(early.Start(), std::logic_error);
}

TEST_F(Vlp16DriverTest, ValidateNamesTheField) {
  auto message = [](Vlp16Driver::Params p) -> std::string {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  Vlp16Driver::Params p = LoopbackParams();
  EXPECT_EQ(message(p), "");
  p.stale_after_s = 0.0;
  EXPECT_NE(message(p).find("stale_after_s"), std::string::npos);
  p = LoopbackParams();
  p.data.port = 70000;
  EXPECT_NE(message(p).find("data.port"), std::string::npos);
  p = LoopbackParams();
  p.data.host = "not-an-address";
  EXPECT_NE(message(p).find("data"), std::string::npos);
  p = Vlp16Driver::Params();
  p.position = common::Endpoint{"127.0.0.1", 2368};
  EXPECT_NE(message(p).find("position.port"), std::string::npos);
  p = LoopbackParams();
  p.source_host = "somewhere";
  EXPECT_NE(message(p).find("source_host"), std::string::npos);
  p = LoopbackParams();
  p.assembler.max_revolution_s = -1.0;
  EXPECT_NE(message(p).find("max_revolution_s"), std::string::npos);
  p = LoopbackParams();
  p.poll_timeout_s = 1.0;
  EXPECT_NE(message(p).find("poll_timeout_s"), std::string::npos);
  EXPECT_THROW((Vlp16Driver{p, clock_}), std::invalid_argument);
  // The defaults are the sensor's.
  const Vlp16Driver::Params d;
  EXPECT_EQ(d.data.port, 2368);
  ASSERT_TRUE(d.position.has_value());
  EXPECT_EQ(d.position->port, 8308);
  EXPECT_DOUBLE_EQ(d.stale_after_s, 0.2);
}

}  // namespace
}  // namespace waco::drivers::vlp16
