// The moving-horizon estimator on a synthetic drive with exactly known IMU,
// wheel and pose data: accuracy, bounded cost over a long run (window and
// marginalization), late pose measurements, standstill, and outlier gating.

#include "waco/estimation/mhe.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "waco/common/random.hpp"

namespace waco::estimation {
namespace {

// The base drives a circle of radius r, level, IMU at the base, starting from
// rest and reaching speed v over the first `ramp` seconds (smoothstep).
struct Circle {
  double r = 3.0, v = 0.5, ramp = 5.0;
  double Speed(double t) const {
    if (t >= ramp) return v;
    const double u = t / ramp;
    return v * (3 * u * u - 2 * u * u * u);
  }
  double Accel(double t) const {
    if (t >= ramp) return 0.0;
    const double u = t / ramp;
    return v * (6 * u - 6 * u * u) / ramp;
  }
  double Arc(double t) const {
    if (t >= ramp) return v * ramp / 2 + v * (t - ramp);
    const double u = t / ramp;
    return v * ramp * (u * u * u - 0.5 * u * u * u * u);
  }
  common::Rigidd Pose(double t) const {
    common::Rigidd T;
    const double a = Arc(t) / r;
    T.p = {r * std::cos(a), r * std::sin(a), 0.0};
    T.R = common::RotZ(a + M_PI / 2);
    return T;
  }
  hal::ImuSample Imu(double t, common::Rng* rng) const {
    hal::ImuSample s;
    s.t_s = t;
    const common::Rigidd T = Pose(t);
    const double sp = Speed(t);
    // Tangential plus centripetal acceleration, plus gravity, in the body frame.
    const Eigen::Vector3d a_world = Accel(t) * T.R.col(0) - sp * sp / (r * r) * T.p;
    const Eigen::Vector3d f = T.R.transpose() * (a_world + Eigen::Vector3d(0, 0, 9.81));
    const double ng = rng ? 2e-3 : 0.0, na = rng ? 1e-2 : 0.0;
    for (int k = 0; k < 3; ++k) {
      s.specific_force_mps2[k] = f[k] + (rng ? na * rng->Normal() : 0.0);
      s.angular_velocity_radps[k] = (k == 2 ? sp / r : 0.0) + (rng ? ng * rng->Normal() : 0.0);
    }
    return s;
  }
  hal::WheelEncoderSample Wheels(double t, const common::BaseGeometry& g, double ticks) const {
    hal::WheelEncoderSample s;
    s.t_s = t;
    const double arc = Arc(t), left = arc - 0.5 * g.track_m * arc / r, right = arc + 0.5 * g.track_m * arc / r;
    const double per_m = ticks / (2 * M_PI * g.wheel_radius_m);
    s.ticks = {static_cast<std::int64_t>(std::floor(left * per_m)), static_cast<std::int64_t>(std::floor(right * per_m)),
               static_cast<std::int64_t>(std::floor(left * per_m)), static_cast<std::int64_t>(std::floor(right * per_m))};
    return s;
  }
};

Extrinsics TestExtrinsics() {
  Extrinsics ex;
  ex.base.wheel_radius_m = 0.165;
  ex.base.track_m = 0.58;
  ex.base.wheel_base_m = 0.48;
  ex.T_base_lidar.p = {-0.26, 0.0, 1.1};
  return ex;
}

class MheDrive : public ::testing::Test {
 protected:
  void Run(double seconds, double pose_delay_s, int every_nth_pose = 1, bool moving = true) {
    Extrinsics ex = TestExtrinsics();
    MheParams p;
    mhe = std::make_unique<MovingHorizonEstimator>(p, ex);
    Circle c;
    if (!moving) c.v = 0.0;
    circle = c;
    common::Rigidd start = c.Pose(0.0);
    start.p += Eigen::Vector3d(0.1, -0.1, 0.0);
    mhe->Initialize(0.0, start);
    common::Rng rng(9);
    struct Pending {
      double due, t;
      common::Rigidd T;
    };
    std::vector<Pending> pending;
    const int steps = static_cast<int>(seconds / 0.004);
    for (int i = 1; i <= steps; ++i) {
      const double t = i * 0.004;
      mhe->AddImu(c.Imu(t, &rng));
      if (i % 5 == 0) mhe->AddWheelEncoders(c.Wheels(t, ex.base, ex.wheel_ticks_per_rev));   // 50 Hz
      bool changed = mhe->CreateDueKeyframes() > 0;
      // A lidar pose per keyframe, noisy, arriving after the delay.
      if (i % 25 == 0 && ((i / 25) % every_nth_pose == 1 || every_nth_pose == 1)) {
        common::Rigidd T = c.Pose(t) * ex.T_base_lidar;
        T.p += Eigen::Vector3d(0.003 * rng.Normal(), 0.003 * rng.Normal(), 0.003 * rng.Normal());
        pending.push_back({t + pose_delay_s, t, T});
      }
      for (auto it = pending.begin(); it != pending.end();) {
        if (it->due <= t + 1e-9) {
          mhe->AddLidarPose(it->t, it->T, Mat6::Identity() * 1e-5);
          changed = true;
          it = pending.erase(it);
        } else {
          ++it;
        }
      }
      if (changed) {
        mhe->Optimize();
        costs.push_back(mhe->TotalCost());
        const auto s = mhe->StateAt(t);
        errors.push_back((mhe->BasePose(*s).p - c.Pose(t).p).norm());
        if (t <= 20.0) p_at_20s = mhe->BasePose(*s).p;
        if (getenv("MHE_DEBUG") && (static_cast<int>(std::lround(t * 250)) % 1250 == 0)) {
          const Eigen::Vector3d pe = mhe->BasePose(*s).p;
          std::printf("t=%.1f p=%.4f %.4f %.4f err=%.4f cost=%.3f v=%.4f %.4f ba=%.4f %.4f\n", t, pe.x(), pe.y(), pe.z(), errors.back(), costs.back(), s->v.x(), s->v.y(), s->ba.x(), s->ba.y());
        }
        windows.push_back(mhe->newest_keyframe_time() - mhe->oldest_keyframe_time());
      }
    }
  }
  std::unique_ptr<MovingHorizonEstimator> mhe;
  Circle circle;
  std::vector<double> costs, errors, windows;
  Eigen::Vector3d p_at_20s = Eigen::Vector3d::Zero();
};

TEST_F(MheDrive, TracksTheDriveAndKeepsTheCostBoundedOverALongRun) {
  Run(200.0, 0.12);
  ASSERT_GT(costs.size(), 1500u);
  EXPECT_EQ(mhe->stats().keyframes, 2001);
  EXPECT_EQ(mhe->stats().marginalized, 2001 - MheParams{}.window_size);
  // The window never grows.
  for (double w : windows) EXPECT_LE(w, (MheParams{}.window_size - 1) * 0.1 + 1e-9);
  // The cost of the window stays at the level of its first minutes.
  const auto half = costs.begin() + static_cast<std::ptrdiff_t>(costs.size() / 2);
  const double early = *std::max_element(costs.begin() + 100, half);
  const double late = *std::max_element(half, costs.end());
  EXPECT_LT(late, 3.0 * early) << "early max " << early << ", late max " << late;
  // And the estimate stays accurate after the rough start.
  const double worst = *std::max_element(errors.begin() + 100, errors.end());
  EXPECT_LT(worst, 0.01);
}

TEST_F(MheDrive, LatePoseMeasurementsLandAtTheirScanTime) {
  Run(30.0, 0.35);   // results 3.5 keyframes late
  EXPECT_EQ(mhe->stats().pose_rejected, 0);
  EXPECT_GT(mhe->stats().pose_updates, 250);
  const double worst = *std::max_element(errors.begin() + 100, errors.end());
  EXPECT_LT(worst, 0.01);
}

TEST_F(MheDrive, StandstillHoldsThePoseWithoutLidar) {
  // A single lidar pose at 0.1 s, then IMU and still wheels only. Once the rough
  // start has settled (20 s), the estimate must not wander: issue #3 allows 2 mm
  // over 60 s.
  Run(80.0, 0.12, 100000, false);
  const auto s_end = mhe->StateAt(80.0);
  const double drift = (mhe->BasePose(*s_end).p - p_at_20s).norm();
  EXPECT_LT(drift, 0.002);
}

TEST(Mhe, GatesAWildPoseMeasurement) {
  MovingHorizonEstimator mhe(MheParams{}, TestExtrinsics());
  Circle c;
  mhe.Initialize(0.0, c.Pose(0.0));
  // Half a second of consistent data, then a pose 1 m off.
  for (int i = 1; i <= 125; ++i) {
    mhe.AddImu(c.Imu(i * 0.004, nullptr));
    if (mhe.CreateDueKeyframes() > 0) {
      const double t = mhe.newest_keyframe_time();
      ASSERT_EQ(mhe.AddLidarPose(t, c.Pose(t) * TestExtrinsics().T_base_lidar, Mat6::Identity() * 1e-5),
                PoseUpdate::kApplied);
      mhe.Optimize();
    }
  }
  common::Rigidd T = c.Pose(0.5) * TestExtrinsics().T_base_lidar;
  T.p.x() += 1.0;
  EXPECT_EQ(mhe.AddLidarPose(0.5, T, Mat6::Identity() * 1e-5), PoseUpdate::kRejectedGate);
  EXPECT_EQ(mhe.AddLidarPose(7.0, T, Mat6::Identity() * 1e-5), PoseUpdate::kNoKeyframe);
}

}  // namespace
}  // namespace waco::estimation
