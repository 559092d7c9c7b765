// The emulator's VLP-16 packets against bytes written out by hand from the
// contract (docs/hil_wire.md, "Velodyne VLP-16"): offsets, units, timing.
#include "waco/emulator/vlp16_emitter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/fixtures.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"

namespace waco::emulator {
namespace {

constexpr int kPerRev = 1808;                 // lround(1 / (10 Hz * 55.296 us))
constexpr double kFiringPeriod_s = 55.296e-6;
constexpr double kLaserSpacing_s = 2.304e-6;

// Firing time of global firing g, as the simulator computes it.
double FiringTime(std::uint64_t g) { return static_cast<double>(g) * kFiringPeriod_s; }
// Just after firing g (every firing up to g has fired).
double After(std::uint64_t g) { return FiringTime(g) + 1e-9; }

// A point of firing k (within its sweep), laser id `laser`, at `range_m` along
// the beam; the ring as the simulator numbers it.
hal::LidarPoint Point(int k, int laser, double range_m, float intensity) {
  const double el_deg = laser % 2 == 0 ? -15.0 + laser : 1.0 + (laser - 1);
  const double omega = 2.0 * M_PI * 10.0;
  const double t = k * kFiringPeriod_s + laser * kLaserSpacing_s;
  const double az = -omega * t;   // counter-clockwise, as in the lidar frame
  const double el = el_deg * M_PI / 180.0;
  hal::LidarPoint p;
  p.x_m = static_cast<float>(range_m * std::cos(el) * std::cos(az));
  p.y_m = static_cast<float>(range_m * std::cos(el) * std::sin(az));
  p.z_m = static_cast<float>(range_m * std::sin(el));
  p.intensity = intensity;
  p.t_offset_s = static_cast<float>(t);
  p.ring = static_cast<std::uint8_t>(laser % 2 == 0 ? laser / 2 : 8 + laser / 2);
  return p;
}

hal::LidarScan Sweep(std::uint32_t sequence, std::vector<hal::LidarPoint> points = {}) {
  hal::LidarScan s;
  s.sequence = sequence;
  s.t_start_s = FiringTime(static_cast<std::uint64_t>(sequence) * kPerRev);
  s.points = std::move(points);
  return s;
}

std::uint16_t U16(const Vlp16Packet& p, std::size_t at) {
  return static_cast<std::uint16_t>(p[at] | (p[at + 1] << 8));
}
std::uint32_t U32(const Vlp16Packet& p, std::size_t at) {
  return static_cast<std::uint32_t>(p[at]) | (static_cast<std::uint32_t>(p[at + 1]) << 8) |
         (static_cast<std::uint32_t>(p[at + 2]) << 16) | (static_cast<std::uint32_t>(p[at + 3]) << 24);
}

TEST(Vlp16Emitter, FirstPacketBytesAtContractOffsets) {
  Vlp16Emitter emitter(Vlp16EmitterParams{});
  // Firing 0 laser 0 at 10 m (5000 x 2 mm), firing 1 laser 15 at 2.5 m (1250),
  // firing 5 laser 3 at 0.5 m (250).
  const hal::LidarScan sweep =
      Sweep(0, {Point(0, 0, 10.0, 100.f), Point(1, 15, 2.5, 255.f), Point(5, 3, 0.5, 7.f)});
  std::vector<Vlp16Packet> packets;
  emitter.Feed(sweep, kPerRev, After(23), packets);
  ASSERT_EQ(packets.size(), 1u);
  const Vlp16Packet& p = packets[0];
  for (int b = 0; b < 12; ++b) {
    EXPECT_EQ(p[100 * b], 0xFF) << "block " << b;
    EXPECT_EQ(p[100 * b + 1], 0xEE) << "block " << b;
  }
  // Block azimuths, 0.01 deg: firing 2b at 2b x 55.296 us x 360 deg x 10 Hz.
  const std::uint16_t azimuth[12] = {0, 40, 80, 119, 159, 199, 239, 279, 319, 358, 398, 438};
  for (int b = 0; b < 12; ++b) EXPECT_EQ(U16(p, 100 * b + 2), azimuth[b]) << "block " << b;
  EXPECT_EQ(p[102], 0x28);   // 40, little-endian
  EXPECT_EQ(p[103], 0x00);
  EXPECT_EQ(p[1102], 0xB6);  // 438
  EXPECT_EQ(p[1103], 0x01);
  // Block 0, record 0 (sequence 0, laser 0): 5000 = 0x1388, reflectivity 100.
  EXPECT_EQ(p[4], 0x88);
  EXPECT_EQ(p[5], 0x13);
  EXPECT_EQ(p[6], 100);
  // Block 0, record 31 (sequence 1, laser 15): 1250 = 0x04E2, 255.
  EXPECT_EQ(p[4 + 3 * 31], 0xE2);
  EXPECT_EQ(p[4 + 3 * 31 + 1], 0x04);
  EXPECT_EQ(p[4 + 3 * 31 + 2], 0xFF);
  // Block 2 (firings 4, 5), record 19 (sequence 1, laser 3): 250, 7.
  EXPECT_EQ(p[200 + 4 + 3 * 19], 0xFA);
  EXPECT_EQ(p[200 + 4 + 3 * 19 + 1], 0x00);
  EXPECT_EQ(p[200 + 4 + 3 * 19 + 2], 7);
  // Every other record: no return.
  int nonzero_records = 0;
  for (int b = 0; b < 12; ++b)
    for (int r = 0; r < 32; ++r) {
      const std::size_t at = 100 * b + 4 + 3 * r;
      if (p[at] || p[at + 1] || p[at + 2]) ++nonzero_records;
    }
  EXPECT_EQ(nonzero_records, 3);
  // Timestamp of firing 0: (0 + 3590 s) in us = 3,590,000,000 = 0xD5FB0D80.
  EXPECT_EQ(p[1200], 0x80);
  EXPECT_EQ(p[1201], 0x0D);
  EXPECT_EQ(p[1202], 0xFB);
  EXPECT_EQ(p[1203], 0xD5);
  EXPECT_EQ(p[1204], 0x37);
  EXPECT_EQ(p[1205], 0x22);
  EXPECT_EQ(emitter.packets_emitted(), 1u);
}

TEST(Vlp16Emitter, NoPacketBeforeItsLastFiring) {
  Vlp16Emitter emitter(Vlp16EmitterParams{});
  std::vector<Vlp16Packet> packets;
  emitter.Feed(Sweep(0), kPerRev, FiringTime(22), packets);
  EXPECT_TRUE(packets.empty());
  // The simulator fires g when g * period < t_now: at exactly t(23) it has not.
  emitter.Feed(Sweep(0), kPerRev, FiringTime(23), packets);
  EXPECT_TRUE(packets.empty());
  emitter.Feed(Sweep(0), kPerRev, After(23), packets);
  EXPECT_EQ(packets.size(), 1u);
  emitter.Feed(Sweep(0), kPerRev, FiringTime(47), packets);
  EXPECT_EQ(packets.size(), 1u);
  emitter.Feed(Sweep(0), kPerRev, After(47), packets);
  ASSERT_EQ(packets.size(), 2u);
  // Packet 1 starts at firing 24: 3590 s + 1327.104 us -> 3,590,001,327 us.
  EXPECT_EQ(U32(packets[1], 1200), 3590001327u);
  EXPECT_EQ(U16(packets[1], 2), 478);   // firing 24: 477.757 -> 478
}

TEST(Vlp16Emitter, PacketSpanningTwoSweeps) {
  // 1808 = 75 x 24 + 8: packet 75 holds firings 1800..1807 of sweep 0 (blocks
  // 0-3) and firings 0..15 of sweep 1 (blocks 4-11).
  Vlp16Emitter emitter(Vlp16EmitterParams{});
  std::vector<Vlp16Packet> packets;
  emitter.Feed(Sweep(0, {Point(1807, 2, 4.0, 50.f)}), kPerRev, After(1807), packets);
  EXPECT_EQ(packets.size(), 75u);   // packet 75 waits for sweep 1
  const hal::LidarScan sweep1 = Sweep(1, {Point(0, 0, 6.0, 60.f), Point(15, 15, 1.0, 61.f)});
  packets.clear();
  emitter.Feed(sweep1, kPerRev, FiringTime(1823), packets);   // firing 1823 not fired yet
  EXPECT_TRUE(packets.empty());
  emitter.Feed(sweep1, kPerRev, After(1823), packets);
  ASSERT_EQ(packets.size(), 1u);
  const Vlp16Packet& p = packets[0];
  // Azimuths: k = 1800, 1802, 1804, 1806 of sweep 0, then k = 0, 2, ... of sweep 1.
  EXPECT_EQ(U16(p, 2), 35832);     // 35831.808
  EXPECT_EQ(p[2], 0xF8);
  EXPECT_EQ(p[3], 0x8B);
  EXPECT_EQ(U16(p, 302), 35951);   // 35951.247
  EXPECT_EQ(U16(p, 402), 0);       // wraps at the sweep start
  EXPECT_EQ(U16(p, 502), 40);
  // Sweep 0 k = 1807, laser 2: block 3, sequence 1, record 18: 2000 = 0x07D0.
  EXPECT_EQ(p[300 + 4 + 3 * 18], 0xD0);
  EXPECT_EQ(p[300 + 4 + 3 * 18 + 1], 0x07);
  EXPECT_EQ(p[300 + 4 + 3 * 18 + 2], 50);
  // Sweep 1 k = 0, laser 0: block 4, record 0: 3000 = 0x0BB8.
  EXPECT_EQ(p[400 + 4], 0xB8);
  EXPECT_EQ(p[400 + 5], 0x0B);
  EXPECT_EQ(p[400 + 6], 60);
  // Sweep 1 k = 15, laser 15: firing 1823 = block 11, sequence 1, record 31: 500.
  EXPECT_EQ(U16(p, 1100 + 4 + 3 * 31), 500);
  EXPECT_EQ(p[1100 + 4 + 3 * 31 + 2], 61);
  // Timestamp of firing 1800: 3590 s + 99532.8 us -> 3,590,099,533 = 0xD5FC924D.
  EXPECT_EQ(p[1200], 0x4D);
  EXPECT_EQ(p[1201], 0x92);
  EXPECT_EQ(p[1202], 0xFC);
  EXPECT_EQ(p[1203], 0xD5);
}

TEST(Vlp16Emitter, TimestampWrapsAtTheHour) {
  // Device clock = t + 3590 s: the hour wraps at t = 10 s, between packet 7535
  // (firing 180840 at 9.99972864 s -> 3,599,999,729 us) and 7536 (10.001055744 s -> 1056 us).
  Vlp16Emitter emitter(Vlp16EmitterParams{});
  std::vector<Vlp16Packet> packets;
  const double t_end = After(24 * 7536 + 23);
  for (std::uint32_t s = 0; static_cast<double>(s) * kPerRev * kFiringPeriod_s < t_end; ++s)
    emitter.Feed(Sweep(s), kPerRev, t_end, packets);
  ASSERT_EQ(packets.size(), 7537u);
  EXPECT_EQ(U32(packets[7535], 1200), 3599999729u);
  EXPECT_EQ(packets[7535][1200], 0xF1);
  EXPECT_EQ(packets[7535][1201], 0xA2);
  EXPECT_EQ(packets[7535][1202], 0x93);
  EXPECT_EQ(packets[7535][1203], 0xD6);
  EXPECT_EQ(U32(packets[7536], 1200), 1056u);
  EXPECT_EQ(packets[7536][1200], 0x20);
  EXPECT_EQ(packets[7536][1201], 0x04);
  EXPECT_EQ(packets[7536][1202], 0x00);
  EXPECT_EQ(packets[7536][1203], 0x00);
}

// Drives the emitter as the emulator loop does: 2 ms physics steps, after each
// the sweeps completed in the step and the one in progress.
struct LoopDriver {
  Vlp16Emitter emitter{Vlp16EmitterParams{}};
  std::uint32_t next_sweep = 0;
  // Packets emitted by each step, and the step's end time.
  void Step(double t_now, std::vector<Vlp16Packet>& packets, const std::vector<hal::LidarScan>* sweeps = nullptr) {
    // The sweep of the newest firing fired (g with g * period < t_now).
    const auto last_fired = static_cast<std::uint64_t>(std::ceil(t_now / kFiringPeriod_s)) - 1;
    const auto current = static_cast<std::uint32_t>(last_fired / kPerRev);
    for (std::uint32_t s = next_sweep == 0 ? 0 : next_sweep - 1; s <= current; ++s)
      emitter.Feed(sweeps ? (*sweeps)[s] : Sweep(s), kPerRev, t_now, packets);
    next_sweep = current + 1;
  }
};

TEST(Vlp16Emitter, RealPacketRate) {
  // 1 / (24 x 55.296 us) = 753.6 packets per second.
  LoopDriver loop;
  std::vector<Vlp16Packet> packets;
  std::size_t in_first_second = 0;
  const double step_s = 0.002;
  for (int i = 1; i <= 1000; ++i) {
    loop.Step(i * step_s, packets);
    if (i == 500) in_first_second = packets.size();
  }
  // Packet P leaves when firing 24P + 23 fired: P = 0..752 within the first second.
  EXPECT_EQ(in_first_second, 753u);
  const std::size_t in_second_second = packets.size() - in_first_second;
  EXPECT_TRUE(in_second_second == 753u || in_second_second == 754u) << in_second_second;
  // Consecutive timestamps 1327.104 us apart (rounded), no packet lost or repeated.
  for (std::size_t i = 1; i < packets.size(); ++i) {
    const long long dt = static_cast<long long>(U32(packets[i], 1200)) - U32(packets[i - 1], 1200);
    EXPECT_TRUE(dt == 1327 || dt == 1328) << "packet " << i << ": " << dt;
  }
}

TEST(Vlp16Emitter, GrowingSweepGivesTheSameBytesAsAWholeOne) {
  // One point per firing (laser k mod 16) over two sweeps and a bit.
  std::vector<hal::LidarScan> sweeps;
  for (std::uint32_t s = 0; s < 3; ++s) {
    std::vector<hal::LidarPoint> pts;
    for (int k = 0; k < kPerRev; ++k) pts.push_back(Point(k, k % 16, 1.0 + 0.002 * (k % 1000), float(k % 256)));
    sweeps.push_back(Sweep(s, pts));
  }
  const double t_end = 0.25;   // inside sweep 2
  // Whole: complete sweeps 0, 1 and the part of sweep 2 fired by t_end.
  auto fired_part = [&](const hal::LidarScan& s, double t_now) {
    hal::LidarScan part = s;
    part.points.clear();
    for (const auto& p : s.points) {
      const int laser = p.ring < 8 ? 2 * p.ring : 2 * (p.ring - 8) + 1;
      const long k = std::lround((p.t_offset_s - laser * kLaserSpacing_s) / kFiringPeriod_s);
      if (FiringTime(static_cast<std::uint64_t>(s.sequence) * kPerRev + k) < t_now) part.points.push_back(p);
    }
    return part;
  };
  Vlp16Emitter whole{Vlp16EmitterParams{}};
  std::vector<Vlp16Packet> expected;
  whole.Feed(sweeps[0], kPerRev, t_end, expected);
  whole.Feed(sweeps[1], kPerRev, t_end, expected);
  whole.Feed(fired_part(sweeps[2], t_end), kPerRev, t_end, expected);
  // Growing: every 2 ms, the in-progress sweep as fired so far.
  LoopDriver loop;
  std::vector<Vlp16Packet> got;
  for (int i = 1; i * 0.002 <= t_end + 1e-12; ++i) {
    const double t_now = i * 0.002;
    std::vector<hal::LidarScan> grown;
    for (const auto& s : sweeps) grown.push_back(fired_part(s, t_now));
    loop.Step(t_now, got, &grown);
  }
  ASSERT_EQ(got.size(), expected.size());
  ASSERT_GT(got.size(), 180u);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(got[i] == expected[i]) << "packet " << i;
  EXPECT_EQ(loop.emitter.points_rejected(), 0u);
  // Spot check: packet 1, block 0 = firing 24 (laser 8, record 8): 1.048 m = 524.
  EXPECT_EQ(U16(got[1], 4 + 3 * 8), 524);
  EXPECT_EQ(got[1][4 + 3 * 8 + 2], 24);
}

TEST(Vlp16Emitter, SweepNeverFedSendsNothingForIt) {
  // Sweep 1 lost (a simulated dropout): packet 75 (firings 1800..1823) goes out
  // with sweep 0's part, packets 76..149 (all in sweep 1) do not, packet 150
  // (firings 3600..3623: sweep 1's last 16 and sweep 2's first 8) does.
  Vlp16Emitter emitter(Vlp16EmitterParams{});
  std::vector<Vlp16Packet> packets;
  emitter.Feed(Sweep(0, {Point(1801, 1, 3.0, 9.f)}), kPerRev, After(1807), packets);
  EXPECT_EQ(packets.size(), 75u);
  emitter.Feed(Sweep(2, {Point(0, 4, 2.0, 8.f)}), kPerRev, After(3623), packets);
  ASSERT_EQ(packets.size(), 77u);
  EXPECT_EQ(emitter.packets_skipped(), 74u);
  // Packet 75: firing 1801 = block 0, sequence 1, laser 1: 1500.
  EXPECT_EQ(U32(packets[75], 1200), 3590099533u);
  EXPECT_EQ(U16(packets[75], 4 + 3 * 17), 1500);
  // Packet 150: timestamp of firing 3600 (0.1990656 s -> 3,590,199,066 us); firing
  // 3616 = sweep 2 k = 0 = block 8, sequence 0, laser 4: 1000.
  EXPECT_EQ(U32(packets[76], 1200), 3590199066u);
  EXPECT_EQ(U16(packets[76], 800 + 2), 0);
  EXPECT_EQ(U16(packets[76], 800 + 4 + 3 * 4), 1000);
  EXPECT_EQ(packets[76][800 + 4 + 3 * 4 + 2], 8);
}

// The simulator's own model at the real timing, in a closed box room, fed as the
// loop feeds complete sweeps: every point lands in the record of its firing and
// laser with its range, and the block azimuth is the clockwise azimuth of the
// block's first laser-0 beam.
TEST(Vlp16Emitter, SimulatorSweepsRoundTrip) {
  sim::Vlp16Params mp;
  mp.firing_period_s = kFiringPeriod_s;
  sim::Vlp16Model model(mp);
  ASSERT_EQ(model.FiringsPerRevolution(), kPerRev);
  static const sim::Site site = test::BoxRoomSite(12.0, 8.0, 4.0, false);
  const sim::AsBuiltWorld world(site, sim::AsBuiltSpec{}, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 5.0, 3.0, 1.2;
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  common::Rng rng(7);
  Vlp16Emitter emitter{Vlp16EmitterParams{}};
  std::vector<hal::LidarScan> sweeps;
  std::vector<Vlp16Packet> packets;
  for (int i = 0; i < 160; ++i) {   // 0.32 s in 2 ms steps: sweeps 0..2 complete
    std::vector<hal::LidarScan> done;
    model.Advance(i * 0.002, (i + 1) * 0.002, T, T, world, rng, done);
    for (const auto& s : done) {
      emitter.Feed(s, kPerRev, (i + 1) * 0.002, packets);
      sweeps.push_back(s);
    }
  }
  ASSERT_EQ(sweeps.size(), 3u);
  // Packets up to the last one inside sweep 2: firing 5423 = 24 x 225 + 23.
  ASSERT_EQ(packets.size(), 226u);
  EXPECT_EQ(emitter.points_rejected(), 0u);
  std::size_t points = 0, nonzero = 0;
  for (const auto& s : sweeps) points += s.points.size();
  for (const auto& p : packets)
    for (int b = 0; b < 12; ++b)
      for (int r = 0; r < 32; ++r) nonzero += U16(p, 100 * b + 4 + 3 * r) != 0;
  EXPECT_EQ(nonzero, points);
  EXPECT_GT(points, 3u * 28000u);   // a closed room: (nearly) every beam returns
  int laser0_checked = 0;
  for (const auto& s : sweeps)
    for (const auto& pt : s.points) {
      const int laser = pt.ring < 8 ? 2 * pt.ring : 2 * (pt.ring - 8) + 1;
      const long k = std::lround((pt.t_offset_s - laser * kLaserSpacing_s) / kFiringPeriod_s);
      const std::uint64_t g = static_cast<std::uint64_t>(s.sequence) * kPerRev + static_cast<std::uint64_t>(k);
      const std::size_t block = 100 * ((g % 24) / 2);
      const std::size_t rec = block + 4 + 3 * ((g % 2) * 16 + laser);
      const Vlp16Packet& p = packets[g / 24];
      const double range = std::sqrt(double(pt.x_m) * pt.x_m + double(pt.y_m) * pt.y_m + double(pt.z_m) * pt.z_m);
      ASSERT_EQ(U16(p, rec), std::lround(range / 0.002)) << "firing " << g << " laser " << laser;
      ASSERT_EQ(p[rec + 2], std::lround(pt.intensity));
      if (laser == 0 && g % 2 == 0) {
        // Clockwise azimuth (0 along +x, 90 deg along -y) of the beam, 0.01 deg.
        double az = std::atan2(-double(pt.y_m), double(pt.x_m)) * 18000.0 / M_PI;
        if (az < 0) az += 36000.0;
        const double block_az = U16(p, block + 2);
        double diff = std::fabs(az - block_az);
        diff = std::min(diff, 36000.0 - diff);
        ASSERT_LE(diff, 0.51) << "firing " << g;
        ++laser0_checked;
      }
    }
  EXPECT_GT(laser0_checked, 2000);
}

TEST(Vlp16Emitter, MalformedPointsAreCountedAndSkipped) {
  Vlp16Emitter emitter(Vlp16EmitterParams{});
  hal::LidarPoint bad_ring = Point(0, 0, 5.0, 1.f);
  bad_ring.ring = 16;
  hal::LidarPoint outside = Point(0, 0, 5.0, 1.f);
  outside.t_offset_s = 0.5f;   // firing 9042 of a 1808-firing sweep
  hal::LidarPoint nan_point = Point(1, 0, 5.0, 1.f);
  nan_point.x_m = std::nanf("");
  std::vector<Vlp16Packet> packets;
  emitter.Feed(Sweep(0, {bad_ring, outside, nan_point}), kPerRev, After(23), packets);
  EXPECT_EQ(emitter.points_rejected(), 3u);
  ASSERT_EQ(packets.size(), 1u);
  for (int b = 0; b < 12; ++b)
    for (int r = 0; r < 32; ++r) EXPECT_EQ(U16(packets[0], 100 * b + 4 + 3 * r), 0);
  // A point of a packet already sent is late: skipped too.
  emitter.Feed(Sweep(0, {bad_ring, outside, nan_point, Point(3, 0, 5.0, 1.f)}), kPerRev, After(23), packets);
  EXPECT_EQ(emitter.points_rejected(), 4u);
  // An older sweep than the newest fed is ignored.
  emitter.Feed(Sweep(1), kPerRev, After(1808), packets);
  const std::uint64_t rejected = emitter.points_rejected();
  emitter.Feed(Sweep(0, {Point(5, 0, 5.0, 1.f)}), kPerRev, After(1808), packets);
  EXPECT_EQ(emitter.points_rejected(), rejected);
}

TEST(Vlp16Emitter, PositionPacket) {
  Vlp16Emitter emitter(Vlp16EmitterParams{});
  const auto p = emitter.PositionPacket(0.25);
  ASSERT_EQ(p.size(), 512u);
  // 3590.25 s past the hour: 3,590,250,000 us = 0xD5FEDE10, little-endian.
  EXPECT_EQ(p[198], 0x10);
  EXPECT_EQ(p[199], 0xDE);
  EXPECT_EQ(p[200], 0xFE);
  EXPECT_EQ(p[201], 0xD5);
  EXPECT_EQ(p[202], 0);   // PPS: none
  const std::string expected = "$GPRMC,005950,V,,,,,,,,,,N*5A\r\n";   // 00:59:50, void
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(p.data()) + 206, expected.size()), expected);
  for (std::size_t i = 0; i < 512; ++i) {
    if ((i >= 198 && i <= 201) || (i >= 206 && i < 206 + expected.size())) continue;
    EXPECT_EQ(p[i], 0) << "byte " << i;
  }
  // After the hour: 10.5 s -> 0:00:00.5 past the next hour = 500,000 us.
  const auto q = emitter.PositionPacket(10.5);
  EXPECT_EQ(q[198] | (q[199] << 8) | (q[200] << 16) | (q[201] << 24), 500000);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(q.data()) + 206, 14), "$GPRMC,010000,");
}

TEST(Vlp16Emitter, ParamsValidateNameTheField) {
  Vlp16EmitterParams p;
  p.rate_hz = 0.0;
  try {
    Vlp16Emitter e(p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rate_hz"), std::string::npos) << e.what();
  }
  p = Vlp16EmitterParams{};
  p.clock_offset_s = -1.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = Vlp16EmitterParams{};
  p.laser_spacing_s = 4e-6;   // 16 lasers no longer fit in 55.296 us
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  Vlp16Emitter e{Vlp16EmitterParams{}};
  std::vector<Vlp16Packet> packets;
  EXPECT_THROW(e.Feed(Sweep(0), 0, 1.0, packets), std::invalid_argument);
}

}  // namespace
}  // namespace waco::emulator
