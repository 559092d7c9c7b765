// VLP-16 cross-check: the simulator's revolutions, encoded by the emulator's
// packet emitter (sim/emulator), decoded by the driver's codec and assembled into
// revolutions by its ScanAssembler (drivers/vlp16). The two sides were written
// independently from docs/hil_wire.md; every simulated point must come back once,
// in firing order, with its ring, and with its position and time within what the
// wire's units allow.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "support/fixtures.hpp"
#include "waco/drivers/vlp16/scan_assembler.hpp"
#include "waco/drivers/vlp16/vlp16_protocol.hpp"
#include "waco/emulator/vlp16_emitter.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"

namespace waco {
namespace {

namespace dv = drivers::vlp16;

constexpr double kFiringPeriod_s = 55.296e-6;   // the real timing (docs/hil_wire.md)
constexpr double kLaserSpacing_s = 2.304e-6;
constexpr double kRateHz = 10.0;
constexpr int kPerRev = 1808;                   // lround(1 / (10 Hz x 55.296 us))
constexpr double kLatency_s = 300e-6;           // transport delay of every packet
constexpr double kCentidegPerRad = 18000.0 / M_PI;

// The wire's resolution: distance 2 mm (rounded: 1 mm), time stamps 1 us
// (each rounded: two of them differ by at most 1 us from the truth). Slack for
// the float32 of hal::LidarPoint.
constexpr double kDistanceTol_m = 0.5 * 0.002 + 1e-5;
constexpr double kTimeTol_s = 1e-6 + 2e-8;

// The simulator restarts its beam pattern at every sweep: 1808 firings cover
// 1808 x 19.90656 = 35991.06 of 36000 centidegrees, so the azimuth jumps by this
// much from a sweep's last block to the next sweep's first one.
const double kSweepJumpCentideg = 36000.0 * (1.0 - kPerRev * kRateHz * kFiringPeriod_s);

double ClockwiseAzimuthCentideg(double x, double y) {
  double a = std::atan2(-y, x) * kCentidegPerRad;
  return a < 0 ? a + 36000.0 : a;
}

// How far the driver's interpolated azimuth (docs/hil_wire.md: a_block + gap x
// (2.304 l + 55.296 s) / 110.592) may lie from the beam's: the block azimuths
// are rounded to 0.01 deg (error e <= 0.5 each), so inside a packet the error is
// (1 - f) e0 + f e1 (<= 0.5), for the last block of a packet, which reuses the
// gap before it, (1 + f) e11 - f e10 (<= 0.5 + f); before a sweep start the
// gap to the restarted azimuth carries the jump (<= 0.5 + f x jump).
double AzimuthTolCentideg(std::uint64_t g, int laser, std::uint64_t per_rev) {
  const int block = static_cast<int>((g % 24) / 2);
  const int seq = static_cast<int>(g % 2);
  const double f = (laser * kLaserSpacing_s + seq * kFiringPeriod_s) / (2 * kFiringPeriod_s);
  const bool last_block_of_sweep = (g - g % 2 + 2) % per_rev == 0;
  double tol = 0.5;
  if (block == 11) {
    tol = 0.5 + f;
  } else if (last_block_of_sweep) {
    tol = 0.5 + f * kSweepJumpCentideg;
  }
  return tol + 1e-3;   // float32 x, y
}

int LaserOfRing(int ring) { return ring < 8 ? 2 * ring : 2 * (ring - 8) + 1; }

struct Rig {
  sim::Vlp16Model model;
  const sim::AsBuiltWorld& world;
  explicit Rig(const sim::Vlp16Params& p) : model(p), world(World()) {}
  static sim::Vlp16Params Params() {
    sim::Vlp16Params p;
    p.firing_period_s = kFiringPeriod_s;
    p.rate_hz = kRateHz;
    return p;
  }
  static const sim::AsBuiltWorld& World() {
    static const sim::Site site = test::BoxRoomSite(12.0, 8.0, 4.0, true);
    static const sim::AsBuiltWorld world(site, sim::AsBuiltSpec{}, 1);
    return world;
  }
  // Noiseless revolution `seq` (global firings seq x 1808 ...), from a pose that
  // differs a little per revolution (so the point counts differ).
  hal::LidarScan Sweep(std::uint32_t seq) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() << 5.0 + 0.37 * seq, 3.0 + 0.21 * seq, 1.2;
    T.linear() = Eigen::AngleAxisd(0.3 + 0.05 * seq, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    hal::LidarScan s = model.Revolution(seq * kPerRev * kFiringPeriod_s, T, world, nullptr);
    s.sequence = seq;
    return s;
  }
};

// Encodes `sweeps` (consecutive, from 0) as the emulator does, decodes every
// packet and feeds the assembler with arrival = the packet's last firing +
// kLatency_s (sim time; the robot clock equals it).
struct Pipeline {
  emulator::Vlp16Emitter emitter;
  dv::ScanAssembler assembler;
  std::vector<hal::LidarScan> scans;
  std::size_t packets = 0;
  Pipeline(const emulator::Vlp16EmitterParams& ep, const dv::ScanAssembler::Params& ap)
      : emitter(ep), assembler(ap) {}
  void Run(const std::vector<hal::LidarScan>& sweeps) {
    std::vector<emulator::Vlp16Packet> out;
    for (const auto& s : sweeps)
      emitter.Feed(s, kPerRev, (s.sequence + 1) * kPerRev * kFiringPeriod_s, out);
    for (const auto& bytes : out) {
      dv::DataPacket p;
      ASSERT_EQ(dv::DecodeDataPacket(bytes.data(), bytes.size(), &p), dv::DecodeStatus::kOk) << "packet " << packets;
      const double last_firing = (24.0 * static_cast<double>(packets) + 23) * kFiringPeriod_s + 15 * kLaserSpacing_s;
      assembler.Feed(p, last_firing + kLatency_s, scans);
      ++packets;
    }
  }
};

// Every simulated point of `sweep` back once, in order, within the wire's units.
void ExpectSameRevolution(const hal::LidarScan& sweep, const hal::LidarScan& scan) {
  ASSERT_EQ(scan.points.size(), sweep.points.size());
  // Times on the robot clock (= sim time + transport delay: the clock mapper
  // takes the smallest arrival - device offset).
  EXPECT_NEAR(scan.t_start_s, sweep.t_start_s + kLatency_s, kTimeTol_s);
  EXPECT_NEAR(scan.t_end_s, sweep.t_end_s + kLatency_s, kTimeTol_s);
  const auto per_rev = static_cast<std::uint64_t>(kPerRev);
  // Worst azimuth error: inside a packet, last block of a packet, block before a sweep start.
  double worst_az[3] = {0.0, 0.0, 0.0}, worst_d = 0.0, worst_t = 0.0;
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const hal::LidarPoint& a = sweep.points[i];
    const hal::LidarPoint& b = scan.points[i];
    const int laser = LaserOfRing(a.ring);
    const long k = std::lround((a.t_offset_s - laser * kLaserSpacing_s) / kFiringPeriod_s);
    const std::uint64_t g = sweep.sequence * per_rev + static_cast<std::uint64_t>(k);
    ASSERT_EQ(b.ring, a.ring) << "point " << i << " firing " << g;
    const double da = std::sqrt(double(a.x_m) * a.x_m + double(a.y_m) * a.y_m + double(a.z_m) * a.z_m);
    const double db = std::sqrt(double(b.x_m) * b.x_m + double(b.y_m) * b.y_m + double(b.z_m) * b.z_m);
    ASSERT_NEAR(db, da, kDistanceTol_m) << "point " << i << " firing " << g << " laser " << laser;
    // Same elevation (no per-laser offsets): z / d agrees to float precision.
    ASSERT_NEAR(b.z_m / db, a.z_m / da, 1e-5) << "point " << i;
    double daz = std::fabs(ClockwiseAzimuthCentideg(b.x_m, b.y_m) - ClockwiseAzimuthCentideg(a.x_m, a.y_m));
    daz = std::min(daz, 36000.0 - daz);
    ASSERT_LE(daz, AzimuthTolCentideg(g, laser, per_rev)) << "point " << i << " firing " << g << " laser " << laser;
    const double t_back = scan.t_start_s + b.t_offset_s;
    const double t_sim = sweep.t_start_s + a.t_offset_s + kLatency_s;
    ASSERT_NEAR(b.t_offset_s, a.t_offset_s, kTimeTol_s) << "point " << i;
    ASSERT_NEAR(t_back, t_sim, kTimeTol_s) << "point " << i;
    const int kind = (g - g % 2 + 2) % per_rev == 0 && (g % 24) / 2 != 11 ? 2 : (g % 24) / 2 == 11 ? 1 : 0;
    worst_az[kind] = std::max(worst_az[kind], daz);
    worst_d = std::max(worst_d, std::fabs(db - da));
    worst_t = std::max(worst_t, std::fabs(t_back - t_sim));
  }
  ::testing::Test::RecordProperty("worst_azimuth_centideg_in_packet", std::to_string(worst_az[0]));
  ::testing::Test::RecordProperty("worst_azimuth_centideg_last_block", std::to_string(worst_az[1]));
  ::testing::Test::RecordProperty("worst_azimuth_centideg_before_sweep_start", std::to_string(worst_az[2]));
  ::testing::Test::RecordProperty("worst_distance_m", std::to_string(worst_d));
  ::testing::Test::RecordProperty("worst_time_s", std::to_string(worst_t));
}

dv::ScanAssembler::Params DeliverFirst() {
  dv::ScanAssembler::Params p;
  p.deliver_first_partial = true;   // revolution 0 starts at firing 0: it is whole
  return p;
}

// Revolution 0, cut where revolution 1's first block wraps the azimuth.
TEST(Vlp16RoundTrip, EverySimulatedPointComesBackOnce) {
  const Rig rig(Rig::Params());
  ASSERT_EQ(rig.model.FiringsPerRevolution(), kPerRev);
  const std::vector<hal::LidarScan> sweeps = {rig.Sweep(0), rig.Sweep(1)};
  ASSERT_GT(sweeps[0].points.size(), 20000u);   // the glass wall returns nothing
  Pipeline pipe(emulator::Vlp16EmitterParams{}, DeliverFirst());
  pipe.Run(sweeps);
  // Packets 0..149 (packet 150 holds firings of revolution 2, not fed).
  EXPECT_EQ(pipe.packets, 150u);
  EXPECT_EQ(pipe.emitter.points_rejected(), 0u);
  ASSERT_EQ(pipe.scans.size(), 1u);
  ExpectSameRevolution(sweeps[0], pipe.scans[0]);
  const auto& c = pipe.assembler.counters();
  EXPECT_EQ(c.gap_events, 0u);
  EXPECT_EQ(c.out_of_order, 0u);
  EXPECT_EQ(c.revolutions_dropped, 0u);
  // Revolution 1 is in progress: its points of packets 75..149 (firings < 3600).
  std::size_t pending = 0;
  for (const auto& p : sweeps[1].points)
    if (std::lround((p.t_offset_s - LaserOfRing(p.ring) * kLaserSpacing_s) / kFiringPeriod_s) < 3600 - kPerRev)
      ++pending;
  EXPECT_EQ(pipe.assembler.pending_points(), pending);
}

// Three consecutive revolutions, the assembler's defaults: the partial sweep
// before the first wrap is discarded, revolution 1 is cut at both wraps and
// delivered whole, revolution 2 waits for the next wrap.
TEST(Vlp16RoundTrip, ConsecutiveRevolutionsAreCutAtTheAzimuthWrap) {
  const Rig rig(Rig::Params());
  const std::vector<hal::LidarScan> sweeps = {rig.Sweep(0), rig.Sweep(1), rig.Sweep(2)};
  ASSERT_NE(sweeps[1].points.size(), sweeps[0].points.size());
  Pipeline pipe(emulator::Vlp16EmitterParams{}, dv::ScanAssembler::Params{});
  pipe.Run(sweeps);
  EXPECT_EQ(pipe.packets, 226u);   // 3 x 1808 = 226 x 24 firings
  ASSERT_EQ(pipe.scans.size(), 1u);
  EXPECT_EQ(pipe.scans[0].sequence, 0u);
  ExpectSameRevolution(sweeps[1], pipe.scans[0]);
  EXPECT_EQ(pipe.assembler.pending_points(), sweeps[2].points.size());
  EXPECT_EQ(pipe.assembler.counters().scans, 1u);
}

// The device clock passes the top of the hour 50 ms into revolution 0: the
// timestamps wrap inside it, the times stay monotone and on the robot clock.
TEST(Vlp16RoundTrip, HourWrapInsideARevolutionKeepsTimesMonotone) {
  const Rig rig(Rig::Params());
  const std::vector<hal::LidarScan> sweeps = {rig.Sweep(0), rig.Sweep(1)};
  emulator::Vlp16EmitterParams ep;
  ep.clock_offset_s = 3600.0 - 0.05;
  Pipeline pipe(ep, DeliverFirst());
  pipe.Run(sweeps);
  EXPECT_EQ(pipe.assembler.clock().wraps(), 1u);
  ASSERT_EQ(pipe.scans.size(), 1u);
  const hal::LidarScan& scan = pipe.scans[0];
  ASSERT_FALSE(scan.points.empty());
  for (std::size_t i = 1; i < scan.points.size(); ++i)
    ASSERT_GT(scan.points[i].t_offset_s, scan.points[i - 1].t_offset_s) << "point " << i;
  EXPECT_NEAR(scan.t_end_s - scan.t_start_s, sweeps[0].t_end_s - sweeps[0].t_start_s, kTimeTol_s);
  ExpectSameRevolution(sweeps[0], scan);
  EXPECT_EQ(pipe.assembler.counters().clock_restarts, 0u);
  EXPECT_EQ(pipe.assembler.counters().out_of_order, 0u);
}

}  // namespace
}  // namespace waco
