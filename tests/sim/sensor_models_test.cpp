// IMU and encoder models.

#include <gtest/gtest.h>

#include <cmath>

#include "waco/sim/sensors/encoder_models.hpp"
#include "waco/sim/sensors/imu_model.hpp"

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
