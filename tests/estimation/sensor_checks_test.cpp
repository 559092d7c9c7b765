// The estimator's sensor-fault checks (docs/faults.md): the IMU gate (spikes,
// saturation, re-anchoring on a real change), the stuck-wheel check, and the
// moving-horizon estimator dead-reckoning with a stuck encoder.

#include "waco/estimation/sensor_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "waco/common/random.hpp"
#include "waco/estimation/mhe.hpp"

namespace waco::estimation {
namespace {

hal::ImuSample Imu(double t, double wz, double fx, double fz = 9.81) {
  hal::ImuSample s;
  s.t_s = t;
  s.angular_velocity_radps = {0.0, 0.0, wz};
  s.specific_force_mps2 = {fx, 0.0, fz};
  return s;
}

TEST(ImuGate, AcceptsSmoothDataAndRejectsASingleSpike) {
  ImuGate gate{ImuGateParams{}};
  common::Rng rng(5);
  int rejected = 0;
  for (int i = 0; i < 2500; ++i) {   // 10 s at 250 Hz: a turn and an acceleration with noise
    const double t = i * 0.004;
    const auto s = Imu(t, 0.3 * std::sin(t) + 0.003 * rng.Normal(), 0.5 * std::cos(t) + 0.02 * rng.Normal());
    rejected += gate.Check(s) != ImuVerdict::kAccepted;
  }
  EXPECT_EQ(rejected, 0);
  EXPECT_EQ(gate.Check(Imu(10.000, 0.0, 40.0)), ImuVerdict::kSpike);     // accelerometer spike
  EXPECT_EQ(gate.Check(Imu(10.004, 3.0, 0.0)), ImuVerdict::kSpike);      // gyro spike
  EXPECT_EQ(gate.Check(Imu(10.008, 0.3 * std::sin(10.008), 0.5 * std::cos(10.008))), ImuVerdict::kAccepted);
  EXPECT_NEAR(gate.last_accepted()->t_s, 10.008, 1e-12);
}

TEST(ImuGate, FlagsSaturatedAndNonFiniteSamples) {
  const ImuGateParams p;
  ImuGate gate(p);
  EXPECT_EQ(gate.Check(Imu(0.000, 0.0, 0.0)), ImuVerdict::kAccepted);
  EXPECT_EQ(gate.Check(Imu(0.004, p.gyro_range_radps, 0.0)), ImuVerdict::kSaturated);
  EXPECT_EQ(gate.Check(Imu(0.008, 0.0, 0.0, -p.accel_range_mps2)), ImuVerdict::kSaturated);
  EXPECT_EQ(gate.Check(Imu(0.012, std::nan(""), 0.0)), ImuVerdict::kSaturated);
  // Just inside the range and consistent with the last accepted sample: fine.
  EXPECT_EQ(gate.Check(Imu(0.016, 0.5, 0.0)), ImuVerdict::kAccepted);
  EXPECT_NEAR(gate.last_accepted()->t_s, 0.016, 1e-12);
}

TEST(ImuGate, ReanchorsOnARealChangeOfLevelAndAfterAGap) {
  ImuGateParams p;
  p.max_consecutive_rejects = 3;
  ImuGate gate(p);
  EXPECT_EQ(gate.Check(Imu(0.000, 0.0, 0.0)), ImuVerdict::kAccepted);
  // A level that stays: three rejections, then accepted as real.
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(gate.Check(Imu(0.004 * i, 0.0, 30.0)), ImuVerdict::kSpike) << i;
  EXPECT_EQ(gate.Check(Imu(0.016, 0.0, 30.0)), ImuVerdict::kAccepted);
  EXPECT_EQ(gate.Check(Imu(0.020, 0.0, 30.0)), ImuVerdict::kAccepted);
  // After a gap longer than max_gap_s the next sample starts over.
  EXPECT_EQ(gate.Check(Imu(0.020 + 2 * p.max_gap_s, 0.0, 0.0)), ImuVerdict::kAccepted);
}

TEST(ImuGate, RejectsBadParameters) {
  ImuGateParams p;
  p.max_consecutive_rejects = 0;
  EXPECT_THROW(ImuGate{p}, std::invalid_argument);
  p = ImuGateParams{};
  p.range_fraction = 1.5;
  EXPECT_THROW(ImuGate{p}, std::invalid_argument);
}

TEST(WheelConsistency, AllWheelsUsedWhileTheyTurnTogetherOrStand) {
  WheelConsistency check{WheelCheckParams{}};
  for (int i = 0; i < 20; ++i) {
    const auto use = check.Update({0.04, 0.05, 0.04, 0.05});   // an arc
    for (bool u : use) EXPECT_TRUE(u);
  }
  for (int i = 0; i < 20; ++i) {
    const auto use = check.Update({0.0, 0.0, 0.0, 0.0});       // standstill
    for (bool u : use) EXPECT_TRUE(u);
  }
  for (bool s : check.stuck()) EXPECT_FALSE(s);
}

TEST(WheelConsistency, DropsAStuckWheelAtOnceDeclaresItAndReadmitsIt) {
  const WheelCheckParams p;
  WheelConsistency check(p);
  for (int i = 1; i <= p.intervals_to_declare; ++i) {
    const auto use = check.Update({0.05, 0.05, 0.0, 0.05});   // rear-left stands, front-left turns
    EXPECT_FALSE(use[2]) << i;                                // left out from the first interval
    EXPECT_TRUE(use[0] && use[1] && use[3]);
    EXPECT_EQ(check.stuck()[2], i == p.intervals_to_declare) << i;
  }
  // At a standstill it stays out (declared), and turning again readmits it.
  EXPECT_FALSE(check.Update({0.0, 0.0, 0.0, 0.0})[2]);
  for (int i = 1; i <= p.intervals_to_readmit; ++i) {
    const auto use = check.Update({0.05, 0.05, 0.05, 0.05});
    EXPECT_EQ(use[2], i == p.intervals_to_readmit) << i;
  }
  EXPECT_FALSE(check.stuck()[2]);
}

// A straight drive at 0.5 m/s dead-reckoned on IMU and wheels (one pose at the
// start), the rear-left encoder frozen from 1 s: with the check the estimate
// keeps to the truth; with the check switched off the stuck wheel halves the
// left side's travel, the odometry pulls the estimate back and off line.
double DeadReckoningErrorWithAStuckWheel(bool check_on) {
  Extrinsics ex;
  ex.base.wheel_radius_m = 0.165;
  ex.base.track_m = 0.58;
  ex.base.wheel_base_m = 0.48;
  MheParams p;
  if (!check_on) p.wheels.partner_min_m = 1e3;   // never suspects a wheel
  MovingHorizonEstimator mhe(p, ex);
  common::Rigidd start;
  mhe.Initialize(0.0, start);
  common::Rng rng(3);
  const double v = 0.5, ramp = 1.0, per_m = ex.wheel_ticks_per_rev / (2 * M_PI * ex.base.wheel_radius_m);
  auto x_at = [&](double t) { return t < ramp ? 0.5 * v / ramp * t * t : 0.5 * v * ramp + v * (t - ramp); };
  std::int64_t frozen = 0;
  for (int i = 1; i <= 2500; ++i) {   // 10 s
    const double t = i * 0.004;
    mhe.AddImu(Imu(t, 0.002 * rng.Normal(), (t < ramp ? v / ramp : 0.0) + 0.01 * rng.Normal()));
    if (i % 5 == 0) {
      hal::WheelEncoderSample w;
      w.t_s = t;
      const auto ticks = static_cast<std::int64_t>(std::floor(x_at(t) * per_m));
      if (t < 1.0) frozen = ticks;
      w.ticks = {ticks, ticks, frozen, ticks};
      mhe.AddWheelEncoders(w);
    }
    if (mhe.CreateDueKeyframes() > 0) mhe.Optimize();
  }
  const auto s = mhe.StateAt(10.0);
  return (mhe.BasePose(*s).p - Eigen::Vector3d(x_at(10.0), 0.0, 0.0)).norm();
}

TEST(Mhe, LeavesAStuckEncoderOutOfItsOdometry) {
  const double with_check = DeadReckoningErrorWithAStuckWheel(true);
  const double without = DeadReckoningErrorWithAStuckWheel(false);
  RecordProperty("with_check_m", std::to_string(with_check));
  RecordProperty("without_check_m", std::to_string(without));
  EXPECT_LT(with_check, 0.5 * without) << "with the check " << with_check << " m, without " << without << " m";
}

}  // namespace
}  // namespace waco::estimation
