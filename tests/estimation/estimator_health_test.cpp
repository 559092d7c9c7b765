// EstimatorNode's health (docs/faults.md) on exact IMU and wheel readings of a
// straight drive with no LiDAR at all: dead reckoning is reported after
// health.dead_reckoning_after_s, the estimate is lost once it has dead-reckoned
// health.dead_reckoning_lost_m, and an IMU spike is rejected, reported and kept
// from the controller's angular rate.

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/estimation/estimator_node.hpp"

namespace waco::estimation {
namespace {

constexpr double kAccelS = 1.0, kSpeedMps = 0.5;   // 0 -> 0.5 m/s over the first second, then constant

double DistanceAt(double t) {
  return t < kAccelS ? 0.5 * kSpeedMps / kAccelS * t * t : 0.5 * kSpeedMps * kAccelS + kSpeedMps * (t - kAccelS);
}

class HealthDrive : public ::testing::Test {
 protected:
  void SetUp() override {
    test::AddBox(room_, "floor", common::ComponentKind::kFloor, {-1, -1, -0.2}, {21, 11, 0});
    test::AddBox(room_, "wall", common::ComponentKind::kWall, {-1, 10, 0}, {21, 10.2, 3});
    EstimatorNodeParams p;
    p.pipeline_icp = false;
    p.mhe.initial.position_m = 0.005;   // a well-known start, so the estimate is usable from it
    p.mhe.initial.yaw_rad = 0.002;
    p.health.lost_sigma_m = 10.0;       // only the dead-reckoning distance makes it lost here
    node_ = std::make_unique<EstimatorNode>(p, room_, test::Robot(), kTicksPerRev);
    common::Rigidd start;
    start.p << 2.0, 5.0, 0.0;
    node_->Initialize(0.0, start);
    const std::string root = test::Robot().links()[test::Robot().root_link()].name;
    R_imu_base_ = test::Robot().FixedTransform(root, "imu").R.transpose();
    wheel_radius_m_ = common::BaseGeometryFromModel(test::Robot()).wheel_radius_m;
  }
  // Runs the drive from t0 to t1 at the 100 Hz tick, IMU at 250 Hz, wheels at
  // 100 Hz; `spike_at_s` adds 3 rad/s to the gyro's z in the sample at that time.
  void Drive(double t0, double t1, double spike_at_s = -1.0) {
    for (int k = static_cast<int>(std::lround(t0 * 100)) + 1; k <= std::lround(t1 * 100); ++k) {
      const double t = k * 0.01;
      hal::Readings r;
      r.t_s = t;
      for (; imu_i_ * 0.004 <= t + 1e-9; ++imu_i_) {
        const double ti = imu_i_ * 0.004;
        const Eigen::Vector3d f_base(ti < kAccelS ? kSpeedMps / kAccelS : 0.0, 0.0, 9.81);
        const Eigen::Vector3d f_imu = R_imu_base_ * f_base;
        hal::ImuSample s;
        s.t_s = ti;
        for (int a = 0; a < 3; ++a) s.specific_force_mps2[a] = f_imu[a];
        if (std::abs(ti - spike_at_s) < 1e-9) s.angular_velocity_radps[2] = 3.0;
        r.imu.push_back(s);
      }
      hal::WheelEncoderSample w;
      w.t_s = t;
      const auto ticks = static_cast<std::int64_t>(std::floor(DistanceAt(t) / (2 * M_PI * wheel_radius_m_) * kTicksPerRev));
      w.ticks = {ticks, ticks, ticks, ticks};
      r.wheel_encoders.push_back(w);
      node_->Ingest(r);
      node_->Tick(t);
    }
  }
  const FaultEvent* First(const std::string& kind) const {
    for (const auto& f : node_->faults())
      if (f.kind == kind) return &f;
    return nullptr;
  }
  static constexpr double kTicksPerRev = 4096.0;
  common::BuildingModel room_;
  std::unique_ptr<EstimatorNode> node_;
  Eigen::Matrix3d R_imu_base_;
  double wheel_radius_m_ = 0.0;
  int imu_i_ = 1;
};

TEST_F(HealthDrive, DeadReckoningIsReportedThenLostAfterItsDistance) {
  Drive(0.0, 0.5);
  ASSERT_TRUE(node_->Estimate(0.5));
  EXPECT_EQ(node_->Estimate(0.5)->health, EstimatorHealth::kOk);
  Drive(0.5, 2.0);
  const FaultEvent* no_pose = First("lidar_no_pose");
  ASSERT_NE(no_pose, nullptr);
  EXPECT_NEAR(no_pose->t_s, EstimatorHealthParams{}.dead_reckoning_after_s, 0.011);
  EXPECT_EQ(node_->Estimate(2.0)->health, EstimatorHealth::kDegraded);
  EXPECT_EQ(First("localization_lost"), nullptr);
  Drive(2.0, 6.0);
  const FaultEvent* lost = First("localization_lost");
  ASSERT_NE(lost, nullptr);
  // Lost when the estimate (here close to the truth) has gone 2 m.
  EXPECT_NEAR(DistanceAt(lost->t_s), EstimatorHealthParams{}.dead_reckoning_lost_m, 0.05) << lost->t_s;
  EXPECT_NE(lost->detail.find("dead reckoning"), std::string::npos) << lost->detail;
  const auto e = node_->Estimate(6.0);
  EXPECT_EQ(e->health, EstimatorHealth::kLost);
  EXPECT_NE(e->health_reason.find("without a LiDAR pose"), std::string::npos) << e->health_reason;
}

TEST_F(HealthDrive, ASpikeIsRejectedReportedAndNeverReachesTheAngularRate) {
  // The spike is the last sample the tick at 1.5 s ingests: the estimate then
  // gives the controller the last accepted sample's rate, not the spike's 3 rad/s.
  Drive(0.0, 1.5, 1.5);
  EXPECT_EQ(node_->stats().imu_spikes, 1);
  const FaultEvent* spike = First("imu_spike");
  ASSERT_NE(spike, nullptr);
  EXPECT_NEAR(spike->t_s, 1.5, 1e-9);
  EXPECT_LT(std::abs(node_->Estimate(1.5)->omega_base_radps.z()), 0.01);
  // Degraded while the rejection is recent (health.fault_hold_s), named in the reason.
  Drive(1.5, 2.3);
  const auto e = node_->Estimate(2.3);
  EXPECT_EQ(e->health, EstimatorHealth::kDegraded);
  EXPECT_NE(e->health_reason.find("IMU samples rejected (1 spikes"), std::string::npos) << e->health_reason;
}

}  // namespace
}  // namespace waco::estimation
