// The revolution assembler: cuts, robot-clock stamps, the hour wrap, gaps.

#include "waco/drivers/vlp16/scan_assembler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "drivers/support/test_helpers.hpp"

namespace waco::drivers::vlp16 {
namespace {

using waco::test::WhatThrown;

constexpr double kPi = 3.14159265358979323846;
constexpr double kPacketUs = 1327.104;   // 24 x 55.296 us
constexpr double kBlockUs = 110.592;
constexpr double kLastFiringUs = 1306.368;   // 23 x 55.296 + 15 x 2.304
constexpr std::uint32_t kHourUs = 3'600'000'000u;

// A sensor spinning at `rpm` from azimuth `az0_centideg`, stamping packet i at
// ts0 + i x 1327.104 us (whole microseconds, wrapping at the hour); every record
// 10 m. Robot time of the device time ts0 is `base_s`; packets arrive
// `latency_s` after their last firing.
struct Spinning {
  double rpm = 600.0;
  double az0_centideg = 30000.0;
  std::uint32_t ts0_us = 1'000'000'000u;
  double base_s = 1.0;
  double latency_s = 0.5e-3;

  std::int64_t UnwrappedUs(int i) const { return ts0_us + std::llround(i * kPacketUs); }
  std::uint32_t TimestampUs(int i) const { return static_cast<std::uint32_t>(UnwrappedUs(i) % kHourUs); }
  double AzimuthCentideg(int i, int k) const {
    const double t_s = (i * kPacketUs + k * kBlockUs) * 1e-6;
    return std::fmod(az0_centideg + rpm / 60.0 * 36000.0 * t_s, 36000.0);
  }
  DataPacket Packet(int i) const {
    DataPacket p;
    for (int k = 0; k < 12; ++k) {
      p.blocks[k].azimuth_centideg = static_cast<std::uint16_t>(std::floor(AzimuthCentideg(i, k)));
      for (int r = 0; r < 32; ++r) p.blocks[k].records[r] = {5000, static_cast<std::uint8_t>((i + k + r) % 256)};
    }
    p.timestamp_us = TimestampUs(i);
    return p;
  }
  // Robot time of the first firing of packet i (constant latency: the mapping is exact).
  double RobotS(int i) const { return base_s + latency_s + (UnwrappedUs(i) - ts0_us) * 1e-6; }
  double ArrivalS(int i) const { return RobotS(i) + kLastFiringUs * 1e-6; }
};

// (packet, block) of the revolution starts: where the block azimuth decreases.
std::vector<std::pair<int, int>> WrapBlocks(const Spinning& s, int packets) {
  std::vector<std::pair<int, int>> out;
  int prev = -1;
  for (int i = 0; i < packets; ++i)
    for (int k = 0; k < 12; ++k) {
      const int a = s.Packet(i).blocks[k].azimuth_centideg;
      if (prev >= 0 && a < prev) out.emplace_back(i, k);
      prev = a;
    }
  return out;
}

double AzimuthDeg(const hal::LidarPoint& p) {
  double a = std::atan2(-p.y_m, p.x_m) * 180.0 / kPi;
  return a < 0 ? a + 360.0 : a;
}

std::vector<hal::LidarScan> FeedAll(ScanAssembler& a, const Spinning& s, int from, int to) {
  std::vector<hal::LidarScan> out;
  for (int i = from; i < to; ++i) a.Feed(s.Packet(i), s.ArrivalS(i), out);
  return out;
}

TEST(Vlp16ScanAssembler, CutsARevolutionWhereTheBlockAzimuthDecreases) {
  Spinning s;
  ScanAssembler a;
  const int n = 200;
  const auto wraps = WrapBlocks(s, n);
  ASSERT_EQ(wraps.size(), 3u);   // at ~17 ms, ~117 ms, ~217 ms (packet ~163)
  const auto scans = FeedAll(a, s, 0, n);
  ASSERT_EQ(scans.size(), 2u);   // the sweep before the first wrap is partial: not delivered
  for (int j = 0; j < 2; ++j) {
    SCOPED_TRACE(j);
    const hal::LidarScan& scan = scans[j];
    const auto [i0, k0] = wraps[j];
    const auto [i1, k1] = wraps[j + 1];
    EXPECT_EQ(scan.sequence, static_cast<std::uint32_t>(j));
    EXPECT_NEAR(scan.t_start_s, s.RobotS(i0) + k0 * kBlockUs * 1e-6, 1e-9);
    // Last firing: laser 15 of sequence 1 of the block before the next wrap.
    const double t_next_start = s.RobotS(i1) + k1 * kBlockUs * 1e-6;
    EXPECT_NEAR(scan.t_end_s, t_next_start - (kBlockUs - 89.856) * 1e-6, 1e-6);
    EXPECT_NEAR(scan.t_end_s - scan.t_start_s, 0.1, 2e-4);
    EXPECT_DOUBLE_EQ(scan.t_arrival_s, s.ArrivalS(i1));
    const int blocks = (i1 * 12 + k1) - (i0 * 12 + k0);
    ASSERT_EQ(scan.points.size(), static_cast<std::size_t>(blocks * 32));
    // Starts at the wrap, just past 0 deg, ends just before 360.
    EXPECT_LT(AzimuthDeg(scan.points.front()), 0.4);
    // (the cut is per block: the last block's later firings may be just past 0)
    const double last_deg = AzimuthDeg(scan.points.back());
    EXPECT_TRUE(last_deg > 359.5 || last_deg < 0.4) << last_deg;
    EXPECT_NEAR(scan.points.front().t_offset_s, 0.0, 1e-9);
    EXPECT_NEAR(scan.points.back().t_offset_s, scan.t_end_s - scan.t_start_s, 1e-7);
    for (std::size_t p = 1; p < scan.points.size(); ++p)
      ASSERT_GE(scan.points[p].t_offset_s, scan.points[p - 1].t_offset_s);
    // Firing order: records 0, 1 of a block are lasers 0 (ring 0), 1 (ring 8).
    EXPECT_EQ(scan.points[0].ring, 0);
    EXPECT_EQ(scan.points[1].ring, 8);
    EXPECT_FLOAT_EQ(scan.points[1].intensity, static_cast<float>((i0 + k0 + 1) % 256));
    EXPECT_NEAR(std::sqrt(scan.points[5].x_m * scan.points[5].x_m + scan.points[5].y_m * scan.points[5].y_m +
                          scan.points[5].z_m * scan.points[5].z_m),
                10.0, 1e-5);
  }
  EXPECT_EQ(a.counters().scans, 2u);
  EXPECT_EQ(a.counters().gap_events, 0u);
  EXPECT_EQ(a.counters().packets, static_cast<std::uint64_t>(n));
  EXPECT_GT(a.pending_points(), 0u);   // the third revolution is under way
}

TEST(Vlp16ScanAssembler, DeliversTheFirstPartialSweepWhenAsked) {
  Spinning s;
  ScanAssembler::Params params;
  params.deliver_first_partial = true;
  ScanAssembler a(params);
  const auto wraps = WrapBlocks(s, 100);
  const auto scans = FeedAll(a, s, 0, 100);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].sequence, 0u);
  EXPECT_NEAR(scans[0].t_start_s, s.RobotS(0), 1e-9);
  EXPECT_EQ(scans[0].points.size(), static_cast<std::size_t>((wraps[0].first * 12 + wraps[0].second) * 32));
  EXPECT_NEAR(AzimuthDeg(scans[0].points.front()), 300.0, 0.01);
}

TEST(Vlp16ScanAssembler, FollowsTheTimestampAcrossTheHour) {
  Spinning s;
  s.ts0_us = kHourUs - 150'000;   // 150 ms before the top of the hour
  s.base_s = 20.0;
  ScanAssembler a;
  const int n = 400;   // 0.53 s
  ASSERT_LT(s.TimestampUs(n - 1), s.TimestampUs(0));   // the stream does wrap
  const auto wraps = WrapBlocks(s, n);
  const auto scans = FeedAll(a, s, 0, n);
  ASSERT_GE(scans.size(), 4u);
  for (std::size_t j = 0; j < scans.size(); ++j) {
    SCOPED_TRACE(j);
    EXPECT_NEAR(scans[j].t_start_s, s.RobotS(wraps[j].first) + wraps[j].second * kBlockUs * 1e-6, 1e-9);
    if (j > 0) {
      EXPECT_NEAR(scans[j].t_start_s - scans[j - 1].t_start_s, 0.1, 2e-4);
    }
    EXPECT_NEAR(scans[j].t_end_s - scans[j].t_start_s, 0.1, 2e-4);
  }
  EXPECT_EQ(a.clock().wraps(), 1u);
  EXPECT_EQ(a.counters().gap_events, 0u);
  EXPECT_EQ(a.counters().out_of_order, 0u);
  EXPECT_EQ(a.counters().clock_restarts, 0u);
}

TEST(Vlp16ScanAssembler, CountsGapsFromTheTimestamps) {
  Spinning s;
  ScanAssembler a;
  std::vector<hal::LidarScan> out;
  for (int i = 0; i < 200; ++i) {
    if (i == 50 || (i >= 100 && i < 105)) continue;   // one packet, then five, lost
    a.Feed(s.Packet(i), s.ArrivalS(i), out);
  }
  EXPECT_EQ(a.counters().gap_events, 2u);
  EXPECT_EQ(a.counters().missing_packets, 6u);
  EXPECT_EQ(a.counters().packets, 194u);
  EXPECT_EQ(out.size(), 2u);   // revolutions with a hole are still delivered
}

TEST(Vlp16ScanAssembler, DropsLateAndRepeatedPackets) {
  Spinning s;
  ScanAssembler a;
  std::vector<hal::LidarScan> out;
  for (int i = 0; i < 10; ++i) a.Feed(s.Packet(i), s.ArrivalS(i), out);
  a.Feed(s.Packet(9), s.ArrivalS(9), out);   // repeated
  a.Feed(s.Packet(5), s.ArrivalS(9), out);   // late
  EXPECT_EQ(a.counters().out_of_order, 2u);
  EXPECT_EQ(a.counters().packets, 10u);
  a.Feed(s.Packet(10), s.ArrivalS(10), out);
  EXPECT_EQ(a.counters().gap_events, 0u);
  EXPECT_EQ(a.counters().packets, 11u);
}

TEST(Vlp16ScanAssembler, ADeviceClockRestartStartsOver) {
  Spinning s;
  ScanAssembler a;
  const auto before = FeedAll(a, s, 0, 100);
  ASSERT_EQ(before.size(), 1u);
  ASSERT_GT(a.pending_points(), 0u);
  Spinning restarted = s;
  restarted.ts0_us = s.ts0_us - 10'000'000;   // 10 s back
  restarted.base_s = s.ArrivalS(100) - 1306.368e-6 - s.latency_s - 100 * kPacketUs * 1e-6;
  std::vector<hal::LidarScan> after;
  for (int i = 100; i < 300; ++i) a.Feed(restarted.Packet(i), restarted.ArrivalS(i), after);
  EXPECT_EQ(a.counters().clock_restarts, 1u);
  EXPECT_EQ(a.counters().revolutions_dropped, 1u);
  ASSERT_GE(after.size(), 1u);
  EXPECT_EQ(after[0].sequence, 1u);
  // The new mapping: the restarted device's times land where they arrived.
  // The first wrap after the restart starts the next revolution.
  const auto wraps = WrapBlocks(restarted, 300);
  std::size_t w = 0;
  while (wraps[w].first <= 100) ++w;
  EXPECT_NEAR(after[0].t_start_s, restarted.RobotS(wraps[w].first) + wraps[w].second * kBlockUs * 1e-6, 1e-9);
}

TEST(Vlp16ScanAssembler, DropsARevolutionThatTakesTooLong) {
  Spinning s;
  ScanAssembler a;
  std::vector<hal::LidarScan> out;
  for (int i = 0; i < 40; ++i) a.Feed(s.Packet(i), s.ArrivalS(i), out);   // past the first wrap
  ASSERT_GT(a.pending_points(), 0u);
  // The motor stalls: the azimuth stays put for 0.4 s.
  DataPacket stalled = s.Packet(39);
  for (auto& b : stalled.blocks) b.azimuth_centideg = stalled.blocks[11].azimuth_centideg;
  for (int i = 40; i < 340; ++i) {
    stalled.timestamp_us = s.TimestampUs(i);
    a.Feed(stalled, s.ArrivalS(i), out);
  }
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(a.counters().revolutions_dropped, 1u);
  EXPECT_EQ(a.pending_points(), 0u);   // not accumulating without bound
  // Spinning again: the next full revolution is delivered.
  Spinning resumed = s;
  resumed.az0_centideg = 0.0;
  resumed.ts0_us = s.TimestampUs(340);
  resumed.base_s = s.RobotS(340) - s.latency_s;
  for (int i = 0; i < 200; ++i) a.Feed(resumed.Packet(i), resumed.ArrivalS(i), out);
  ASSERT_GE(out.size(), 1u);
  EXPECT_EQ(out[0].sequence, 0u);
  EXPECT_NEAR(out[0].t_end_s - out[0].t_start_s, 0.1, 2e-4);
}

TEST(Vlp16ScanAssembler, LatePacketsDoNotPullTheMapping) {
  Spinning s;
  ScanAssembler a;
  std::vector<hal::LidarScan> out;
  for (int i = 0; i < 250; ++i) {
    const double extra_s = i < 10 ? 0.0 : 3e-3 * ((i % 7) + 1) / 7.0;   // later packets queue up to 3 ms more
    a.Feed(s.Packet(i), s.ArrivalS(i) + extra_s, out);
  }
  const auto wraps = WrapBlocks(s, 250);
  ASSERT_GE(out.size(), 2u);
  for (std::size_t j = 0; j < out.size(); ++j)
    EXPECT_NEAR(out[j].t_start_s, s.RobotS(wraps[j].first) + wraps[j].second * kBlockUs * 1e-6, 1e-9);
}

TEST(Vlp16ScanAssembler, NoReturnGivesNoPoint) {
  Spinning s;
  ScanAssembler a;
  std::vector<hal::LidarScan> out;
  for (int i = 0; i < 200; ++i) {
    DataPacket p = s.Packet(i);
    for (auto& b : p.blocks) b.records[3].distance_2mm = b.records[16 + 3].distance_2mm = 0;   // laser 3 sees nothing
    a.Feed(p, s.ArrivalS(i), out);
  }
  ASSERT_EQ(out.size(), 2u);
  const auto wraps = WrapBlocks(s, 200);
  const int blocks = (wraps[1].first * 12 + wraps[1].second) - (wraps[0].first * 12 + wraps[0].second);
  EXPECT_EQ(out[0].points.size(), static_cast<std::size_t>(blocks * 30));
  for (const auto& p : out[0].points) EXPECT_NE(p.ring, LaserRing(3));
}

TEST(Vlp16ScanAssembler, ValidateNamesTheField) {
  ScanAssembler::Params p;
  p.max_revolution_s = 0.0;
  const std::string what = WhatThrown<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(what.find("max_revolution_s"), std::string::npos) << what;
  ScanAssembler::Params q;
  q.clock_window_s = -1.0;
  EXPECT_THROW(ScanAssembler{q}, std::invalid_argument);
}

}  // namespace
}  // namespace waco::drivers::vlp16
