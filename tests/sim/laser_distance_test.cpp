// Laser distance sensors against planes at known distance and incidence, glass,
// range limits, and injected calibration errors.

#include "waco/sim/sensors/laser_distance_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.hpp"

namespace waco::sim {
namespace {

constexpr double L = 12.0, W = 8.0, H = 4.0;

// The room with ideal (perfectly flat) walls, so that ranges are exact.
const AsBuiltWorld& Room(bool glass) {
  static const Site a = [] {
    Site s = test::BoxRoomSite(L, W, H, false);
    s.materials["concrete"].roughness_rms_m = 0.0;
    return s;
  }();
  static const Site b = [] {
    Site s = test::BoxRoomSite(L, W, H, true);
    s.materials["concrete"].roughness_rms_m = 0.0;
    return s;
  }();
  static const AsBuiltWorld wa(a, {}, 1), wb(b, {}, 1);
  return glass ? wb : wa;
}

// Sensor at p whose beam (+z) points along d.
Eigen::Isometry3d Beam(const Eigen::Vector3d& p, const Eigen::Vector3d& d) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d.normalized()).toRotationMatrix();
  T.translation() = p;
  return T;
}

TEST(LaserDistance, PlaneAtKnownDistanceAndIncidence) {
  LaserDistanceParams params;
  LaserDistanceModel lds(params);
  const AsBuiltWorld& world = Room(false);
  common::Rng rng(4);
  const Eigen::Vector3d p(3.0, 1.0, 1.0);   // 3 m from wall_xmin (x = 0); at 60 deg it hits y = 6.2 m
  for (double inc_deg : {0.0, 20.0, 45.0, 60.0}) {
    const double a = inc_deg * M_PI / 180;
    const Eigen::Vector3d d(-std::cos(a), std::sin(a), 0.0);
    const auto exact = lds.Measure(0, Beam(p, d), 0.0, world, nullptr);
    ASSERT_TRUE(exact);
    EXPECT_NEAR(*exact, 3.0 / std::cos(a), 1e-9) << inc_deg;
    double sum = 0, sum2 = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const double e = *lds.Measure(0, Beam(p, d), 0.0, world, &rng) - 3.0 / std::cos(a);
      sum += e;
      sum2 += e * e;
    }
    EXPECT_NEAR(sum / n, 0.0, 5e-5);
    EXPECT_NEAR(std::sqrt(sum2 / n), params.noise_sigma_m, 0.05 * params.noise_sigma_m);
  }
}

TEST(LaserDistance, NoReturnOffGlassOutOfRangeOrTooSteep) {
  LaserDistanceParams params;
  params.max_range_m = 10.0;
  LaserDistanceModel lds(params);
  EXPECT_FALSE(lds.Measure(0, Beam({6, 4, 1}, {0, 1, 0}), 0.0, Room(true), nullptr)) << "glass";
  EXPECT_TRUE(lds.Measure(0, Beam({6, 4, 1}, {0, 1, 0}), 0.0, Room(false), nullptr));
  EXPECT_FALSE(lds.Measure(0, Beam({0.5, 4, 1}, {1, 0, 0}), 0.0, Room(false), nullptr)) << "11.5 m > 10 m";
  EXPECT_FALSE(lds.Measure(0, Beam({0.02, 4, 1}, {-1, 0, 0}), 0.0, Room(false), nullptr)) << "2 cm < 5 cm";
  const double steep = 80 * M_PI / 180;   // hits wall_xmin at y = 3.8 m, 80 deg from its normal
  EXPECT_FALSE(lds.Measure(0, Beam({0.5, 1, 1}, {-std::cos(steep), std::sin(steep), 0}), 0.0, Room(false), nullptr));
  const double ok = 60 * M_PI / 180;
  EXPECT_TRUE(lds.Measure(0, Beam({0.5, 1, 1}, {-std::cos(ok), std::sin(ok), 0}), 0.0, Room(false), nullptr));
}

// A rotation error of the sensor tilts its beam: a wall at distance D reads
// D / cos(error); an offset along the beam shortens the reading by the offset.
TEST(LaserDistance, InjectedCalibrationError) {
  LaserDistanceParams params;
  params.calibration_error[1].rotation_rad = {0.0, 0.2 * M_PI / 180, 0.0};
  params.calibration_error[2].offset_m = {0.0, 0.0, 0.003};
  LaserDistanceModel lds(params);
  const Eigen::Isometry3d T = Beam({11.5, 4, 1}, {-1, 0, 0});
  const double nominal = *lds.Measure(0, T, 0.0, Room(false), nullptr);
  EXPECT_NEAR(*lds.Measure(1, T, 0.0, Room(false), nullptr), nominal / std::cos(0.2 * M_PI / 180), 2e-4);
  EXPECT_NEAR(*lds.Measure(2, T, 0.0, Room(false), nullptr), nominal - 0.003, 2e-4);
}

TEST(LaserDistance, BrickIsRougherThanConcrete) {
  Site site = test::BoxRoomSite(L, W, H, false);
  site.component_materials["wall_xmax"] = "brick";
  const AsBuiltWorld world(site, {}, 1);
  LaserDistanceModel lds(LaserDistanceParams{});
  auto spread = [&](const Eigen::Vector3d& d, double wall) {
    double sum = 0, sum2 = 0;
    const int n = 400;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p(6.0, 1.0 + 6.0 * i / n, 0.5 + 0.005 * i);
      const double e = *lds.Measure(0, Beam(p, d), 0.0, world, nullptr) - wall;
      sum += e;
      sum2 += e * e;
    }
    return std::sqrt(sum2 / n - (sum / n) * (sum / n));
  };
  const double concrete = spread({-1, 0, 0}, 6.0);
  const double brick = spread({1, 0, 0}, 6.0);
  EXPECT_GT(concrete, 1e-4);
  EXPECT_LT(concrete, 1e-3);
  EXPECT_GT(brick, 1.5e-3);
}

}  // namespace
}  // namespace waco::sim
