// IMU, encoder and LiDAR models, with their injected faults.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "waco/sim/sensors/encoder_models.hpp"
#include "waco/sim/sensors/imu_model.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"
#include "support/fixtures.hpp"

namespace waco::sim {
namespace {

TEST(ImuModel, WhiteNoiseMatchesDatasheetDensity) {
  ImuParams p;
  p.gyro_bias_initial_sigma_radps = 0;
  p.accel_bias_initial_sigma_mps2 = 0;
  p.gyro_bias_random_walk = 0;
  p.accel_bias_random_walk = 0;
  common::Rng rng(1);
  ImuModel imu(p, rng);
  ImuTruth truth;
  truth.specific_force_mps2 = {0, 0, 9.81};
  const int n = 20000;
  double sg = 0, sa = 0, mg = 0, ma = 0;
  for (int i = 0; i < n; ++i) {
    const auto s = imu.Sample(i / p.rate_hz, truth, rng);
    mg += s.angular_velocity_radps[0];
    ma += s.specific_force_mps2[2] - 9.81;
    sg += s.angular_velocity_radps[0] * s.angular_velocity_radps[0];
    sa += (s.specific_force_mps2[2] - 9.81) * (s.specific_force_mps2[2] - 9.81);
  }
  const double sigma_g = p.gyro_noise_density * std::sqrt(p.rate_hz);
  const double sigma_a = p.accel_noise_density * std::sqrt(p.rate_hz);
  EXPECT_NEAR(std::sqrt(sg / n), sigma_g, 0.03 * sigma_g);
  EXPECT_NEAR(std::sqrt(sa / n), sigma_a, 0.03 * sigma_a);
  EXPECT_NEAR(mg / n, 0.0, 4 * sigma_g / std::sqrt(n));
  EXPECT_NEAR(ma / n, 0.0, 4 * sigma_a / std::sqrt(n));
}

TEST(ImuModel, BiasWalksAtTheConfiguredRate) {
  ImuParams p;
  p.gyro_bias_initial_sigma_radps = 0;
  common::Rng rng(2);
  // Over many independent 100 s walks the bias spread is q * sqrt(100 s).
  const int walks = 200;
  double s2 = 0;
  for (int w = 0; w < walks; ++w) {
    ImuModel imu(p, rng);
    for (int i = 0; i < 100 * 250; ++i) imu.Sample(i / 250.0, ImuTruth{}, rng);
    s2 += imu.gyro_bias().squaredNorm() / 3.0;
  }
  EXPECT_NEAR(std::sqrt(s2 / walks), p.gyro_bias_random_walk * 10.0, 0.15 * p.gyro_bias_random_walk * 10.0);
}

TEST(ImuModel, Saturates) {
  ImuParams p;
  common::Rng rng(3);
  ImuModel imu(p, rng);
  ImuTruth t;
  t.angular_velocity_radps = {100, 0, 0};
  t.specific_force_mps2 = {0, 0, 1000};
  const auto s = imu.Sample(0, t, rng);
  EXPECT_DOUBLE_EQ(s.angular_velocity_radps[0], p.gyro_range_radps);
  EXPECT_DOUBLE_EQ(s.specific_force_mps2[2], p.accel_range_mps2);
}

TEST(WheelEncoders, TickQuantization) {
  WheelEncoderParams p;
  p.ticks_per_rev = 4096;
  const auto s = SampleWheelEncoders(p, 1.0, {2 * M_PI, -2 * M_PI / 4096 * 0.5, 2 * M_PI / 4096 * 10.9, 0.0});
  EXPECT_EQ(s.ticks[0], 4096);
  EXPECT_EQ(s.ticks[1], -1);
  EXPECT_EQ(s.ticks[2], 10);
  EXPECT_EQ(s.ticks[3], 0);
}

// Injected faults (docs/faults.md).

TEST(ImuModel, SpikesOnlyWithinTheirWindowsAtTheConfiguredRate) {
  ImuParams p;
  p.spike_windows_s = {{2.0, 6.0}};
  p.spike_probability = 0.05;
  p.spike_gyro_radps = 3.0;
  p.spike_accel_mps2 = 40.0;
  common::Rng rng(11);
  ImuModel imu(p, rng);
  ImuTruth truth;
  truth.specific_force_mps2 = {0, 0, 9.81};
  int outside = 0, inside = 0;
  const int n = static_cast<int>(8.0 * p.rate_hz);
  for (int i = 0; i < n; ++i) {
    const double t = i / p.rate_hz;
    const auto s = imu.Sample(t, truth, rng);
    double big = 0.0;   // the largest gyro component: noise is ~3 mrad/s, a spike 3 rad/s
    for (int k = 0; k < 3; ++k) big = std::max(big, std::abs(s.angular_velocity_radps[k]));
    if (big > 1.0) ++(t >= 2.0 && t < 6.0 ? inside : outside);
  }
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(inside, imu.spikes_injected());
  const double expected = 4.0 * p.rate_hz * p.spike_probability;   // 50
  EXPECT_NEAR(inside, expected, 4.0 * std::sqrt(expected));
}

TEST(ImuModel, SpikesAreSeeded) {
  ImuParams p;
  p.spike_windows_s = {{0.0, 4.0}};
  p.spike_probability = 0.1;
  p.spike_gyro_radps = 2.0;
  auto draw = [&](std::uint64_t seed) {
    common::Rng rng(seed);
    ImuModel imu(p, rng);
    std::vector<double> wx;
    for (int i = 0; i < 500; ++i) wx.push_back(imu.Sample(i / p.rate_hz, ImuTruth{}, rng).angular_velocity_radps[0]);
    return wx;
  };
  EXPECT_EQ(draw(4), draw(4));
  EXPECT_NE(draw(4), draw(5));
}

TEST(ImuModel, SaturationWindowDrivesTheReadingToItsRange) {
  ImuParams p;
  p.saturation_windows_s = {{1.0, 1.2}};
  p.saturation_gyro_radps = {0.0, 0.0, 10.0};   // past 450 deg/s = 7.85 rad/s
  p.saturation_accel_mps2 = {0.0, 0.0, 250.0};  // past 20 g = 196 m/s^2
  common::Rng rng(2);
  ImuModel imu(p, rng);
  ImuTruth truth;
  truth.specific_force_mps2 = {0, 0, 9.81};
  const auto before = imu.Sample(0.996, truth, rng);
  const auto during = imu.Sample(1.1, truth, rng);
  const auto after = imu.Sample(1.2, truth, rng);
  EXPECT_LT(std::abs(before.angular_velocity_radps[2]), 0.1);
  EXPECT_DOUBLE_EQ(during.angular_velocity_radps[2], p.gyro_range_radps);
  EXPECT_DOUBLE_EQ(during.specific_force_mps2[2], p.accel_range_mps2);
  EXPECT_LT(std::abs(during.angular_velocity_radps[0]), 0.1);   // other axes untouched
  EXPECT_LT(std::abs(after.specific_force_mps2[2] - 9.81), 0.1);
}

TEST(ImuModel, RejectsBadFaultParameters) {
  ImuParams p;
  p.spike_probability = 1.5;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = ImuParams{};
  p.saturation_windows_s = {{3.0, 2.0}};
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = ImuParams{};
  p.saturation_gyro_radps = {0.0, std::nan(""), 0.0};
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(WheelEncoders, StuckWheelFreezesFromItsTimeOthersCount) {
  WheelEncoderParams p;
  p.stuck_wheel = 2;
  p.stuck_from_s = 1.0;
  WheelEncoderModel enc(p);
  const double per_tick = 2 * M_PI / p.ticks_per_rev;
  std::int64_t frozen = 0;
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.01, angle = 3.0 * t;   // every wheel turns at 3 rad/s
    const auto s = enc.Sample(t, {angle, angle, angle, angle});
    const auto ideal = SampleWheelEncoders(p, t, {angle, angle, angle, angle});
    for (int w : {0, 1, 3}) EXPECT_EQ(s.ticks[w], ideal.ticks[w]);
    if (t < 1.0 - 1e-12) {
      EXPECT_EQ(s.ticks[2], ideal.ticks[2]);
    } else {
      if (i == 100) frozen = s.ticks[2];
      EXPECT_EQ(s.ticks[2], frozen) << "t " << t;
    }
  }
  EXPECT_EQ(frozen, static_cast<std::int64_t>(std::floor(3.0 / per_tick)));
}

TEST(WheelEncoders, RejectsAWheelThatDoesNotExist) {
  WheelEncoderParams p;
  p.stuck_wheel = 4;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p.stuck_wheel = -2;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

// A LiDAR blackout: the sweeps in the window arrive on time, with no return;
// the ones around it are full, and a dropout (for contrast) delivers nothing.
TEST(Vlp16Blackout, SweepsArriveEmptyWithinTheWindow) {
  static const Site site = test::BoxRoomSite(12.0, 8.0, 4.0, false);
  const AsBuiltWorld world(site, AsBuiltSpec{}, 1);
  Vlp16Params p;
  p.blackouts_s = {{0.15, 0.35}};   // the sweeps starting at 0.2 and 0.3 s
  p.dropouts_s = {{0.45, 0.55}};    // the one at 0.5 s
  Vlp16Model lidar(p);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 5.0, 3.0, 1.2;
  common::Rng rng(7);
  std::vector<hal::LidarScan> done;
  for (int k = 0; k < 350; ++k) lidar.Advance(k * 0.002, (k + 1) * 0.002, T, T, world, rng, done);
  ASSERT_EQ(done.size(), 6u);   // 0.0 .. 0.6 s at 10 Hz, the one at 0.5 s dropped
  for (const auto& scan : done) {
    const bool blind = scan.t_start_s > 0.15 && scan.t_start_s < 0.35;
    if (blind) EXPECT_TRUE(scan.points.empty()) << scan.t_start_s;
    else EXPECT_EQ(scan.points.size(), 28800u) << scan.t_start_s;
    EXPECT_NEAR(scan.t_end_s - scan.t_start_s, 0.1, 1e-3);
  }
  EXPECT_NEAR(done.back().t_start_s, 0.6, 1e-9);
}

TEST(ArmState, EncoderResolutionAndNoise) {
  ArmStateParams p;
  common::Rng rng(5);
  ArmTruth t;
  t.q_rad = {1.00004, 2.0, 3.0, 4.0, 5.0, 6.0};
  const auto s = SampleArmState(p, 0.0, t, rng);
  EXPECT_NEAR(s.position_rad[0], 1.0, 1e-12);
  EXPECT_NEAR(std::remainder(s.position_rad[3], p.position_resolution_rad), 0.0, 1e-12);
}

}  // namespace
}  // namespace waco::sim
