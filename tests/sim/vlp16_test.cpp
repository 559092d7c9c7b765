// VLP-16 model in an analytic box room: beam pattern, point count, range error
// statistics, per-point timing, and the motion distortion of a rotating sensor.

#include "waco/sim/sensors/vlp16_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.hpp"

namespace waco::sim {
namespace {

constexpr double L = 12.0, W = 8.0, H = 4.0;

std::shared_ptr<const AsBuiltWorld> Room(bool glass = false) {
  static const Site site = test::BoxRoomSite(L, W, H, false);
  static const Site site_glass = test::BoxRoomSite(L, W, H, true);
  return std::make_shared<const AsBuiltWorld>(glass ? site_glass : site, AsBuiltSpec{}, 1);
}

Eigen::Isometry3d Pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << x, y, z;
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

TEST(Vlp16, FiringOrderAndElevations) {
  const auto& el = Vlp16Model::LaserElevationsRad();
  const double expected_deg[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(el[i] * 180 / M_PI, expected_deg[i], 1e-12);
    EXPECT_NEAR(-15.0 + 2.0 * Vlp16Model::RingOfLaser(i), expected_deg[i], 1e-12);
  }
}

TEST(Vlp16, ClosedRoomGivesAllPointsOnTheRightRings) {
  Vlp16Model lidar(Vlp16Params{});
  EXPECT_EQ(lidar.FiringsPerRevolution(), 1800);
  const auto world = Room();
  const hal::LidarScan scan = lidar.Revolution(0.0, Pose(5.0, 3.0, 1.2, 0.3), *world, nullptr);
  EXPECT_EQ(scan.points.size(), 28800u);
  int per_ring[16] = {0};
  for (const auto& p : scan.points) {
    const double el = std::atan2(p.z_m, std::hypot(p.x_m, p.y_m)) * 180 / M_PI;
    EXPECT_NEAR(el, -15.0 + 2.0 * p.ring, 1e-3);
    ++per_ring[p.ring];
  }
  for (int r = 0; r < 16; ++r) EXPECT_EQ(per_ring[r], 1800);
  // One sweep lasts 0.1 s at 10 Hz; offsets increase in firing order.
  EXPECT_NEAR(scan.t_end_s - scan.t_start_s, 0.1, 1e-3);
  for (std::size_t i = 1; i < scan.points.size(); ++i) EXPECT_GE(scan.points[i].t_offset_s, scan.points[i - 1].t_offset_s);
  // Azimuth advances 0.2 deg per firing, clockwise seen from above.
  const auto& a = scan.points[0];
  const auto& b = scan.points[16];
  const double daz = std::atan2(b.y_m, b.x_m) - std::atan2(a.y_m, a.x_m);
  EXPECT_NEAR(daz * 180 / M_PI, -0.2, 1e-3);
}

TEST(Vlp16, RangeErrorStatistics) {
  Vlp16Params params;
  Vlp16Model lidar(params);
  const auto world = Room();
  const Eigen::Isometry3d T = Pose(4.0, 5.0, 1.0, -0.7);
  common::Rng rng(99);
  const hal::LidarScan scan = lidar.Revolution(0.0, T, *world, &rng);
  double sum = 0, sum2 = 0;
  for (const auto& p : scan.points) {
    const Eigen::Vector3d v(p.x_m, p.y_m, p.z_m);
    const double r = v.norm();
    const double truth = test::BoxRoomRange(T.translation(), T.linear() * (v / r), L, W, H);
    sum += r - truth;
    sum2 += (r - truth) * (r - truth);
  }
  const double n = static_cast<double>(scan.points.size());
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5e-4);
  // Gaussian sigma plus the 2 mm quantization (uniform: 2 mm / sqrt 12).
  const double expected = std::hypot(params.range_noise_sigma_m, params.range_resolution_m / std::sqrt(12.0));
  EXPECT_NEAR(sd, expected, 0.05 * expected);
}

TEST(Vlp16, NoReturnPastMaxRangeOrOffGlass) {
  Vlp16Params params;
  params.max_range_m = 5.0;
  Vlp16Model lidar(params);
  const auto world = Room(true);
  const Eigen::Isometry3d T = Pose(6.0, 4.0, 1.5, 0.0);
  const hal::LidarScan scan = lidar.Revolution(0.0, T, *world, nullptr);
  EXPECT_LT(scan.points.size(), 28800u);
  for (const auto& p : scan.points) {
    const Eigen::Vector3d w = T * Eigen::Vector3d(p.x_m, p.y_m, p.z_m);
    EXPECT_LE(Eigen::Vector3d(p.x_m, p.y_m, p.z_m).norm(), 5.0 + 1e-6);
    EXPECT_LT(w.y(), W - 0.01) << "a return from the glass wall";
  }
}

// A sensor spinning at 1 rad/s: taken at face value a sweep is distorted by
// decimetres; corrected with each point's time offset it is back to the noise.
TEST(Vlp16, RotationDistortsScansAndTimestampsUndoIt) {
  Vlp16Model lidar(Vlp16Params{});
  const auto world = Room();
  common::Rng rng(3);
  const double omega = 1.0, dt = 0.002;
  std::vector<hal::LidarScan> done;
  auto pose_at = [&](double t) { return Pose(6.0, 4.0, 1.3, omega * t); };
  for (int k = 0; k < 60 && done.empty(); ++k)
    lidar.Advance(k * dt, (k + 1) * dt, pose_at(k * dt), pose_at((k + 1) * dt), *world, rng, done);
  ASSERT_EQ(done.size(), 1u);
  const hal::LidarScan& scan = done[0];
  auto residual = [&](bool deskew) {
    double worst = 0.0;
    for (const auto& p : scan.points) {
      const double t = scan.t_start_s + (deskew ? p.t_offset_s : 0.0);
      const Eigen::Isometry3d T = pose_at(t);
      const Eigen::Vector3d v(p.x_m, p.y_m, p.z_m);
      const Eigen::Vector3d w = T * v;
      // Distance of the point to the nearest room face.
      const double d = std::min({std::abs(w.x()), std::abs(L - w.x()), std::abs(w.y()), std::abs(W - w.y()),
                                 std::abs(w.z()), std::abs(H - w.z())});
      worst = std::max(worst, d);
    }
    return worst;
  };
  EXPECT_GT(residual(false), 0.2);
  EXPECT_LT(residual(true), 0.1);   // 6 sigma of 15 mm noise
}

}  // namespace
}  // namespace waco::sim
