#pragma once
// MovingHorizonEstimator: a sliding window of IMU states (pose, velocity, gyro and
// accelerometer biases) at regular keyframe times, solved by nonlinear least
// squares with Ceres (the ConFusion design of the paper, Sec. III-A):
//
//   - IMU process residuals between consecutive keyframes (preintegration);
//   - wheel odometry residuals from a differential-drive model, weak while the
//     wheels turn and strong when they stand still;
//   - absolute pose residuals from LiDAR ICP, attached to the keyframe at the
//     scan's time, however late they arrive (while it is in the window);
//   - the oldest keyframe marginalized into a prior (Schur complement) when the
//     window is full, so the cost stays bounded over a long run.
//
// StateAt(t) forward-propagates the newest state through the IMU samples after it,
// which is what the controller receives. Frames: building; the state is the IMU's
// pose; extrinsics from the URDF convert to base and lidar.

#include <ceres/ceres.h>

#include <array>
#include <deque>
#include <list>
#include <memory>
#include <optional>

#include "waco/common/base_geometry.hpp"
#include "waco/estimation/factors.hpp"
#include "waco/estimation/sensor_checks.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::estimation {

// 1-sigma of one odometry factor (one keyframe interval), in the base frame.
struct OdometryNoise {
  double moving_sigma_m = 0.02;            // forward and sideways, per keyframe interval ...
  double moving_sigma_per_m = 0.10;        // ... plus this fraction of the distance
  double lateral_sigma_per_rad = 0.10;     // sideways slip per radian turned (m/rad)
  double moving_yaw_sigma_rad = 0.02;      // yaw while moving ...
  double moving_yaw_sigma_per_rad = 0.8;   // ... plus this fraction of the turn (skid-steer: wheel yaw is far off)
  double planar_sigma_m = 0.01;            // z while moving
  double planar_sigma_rad = 0.01;          // roll, pitch while moving
  double standstill_sigma_m = 1e-4;        // all wheels still (<= 1 tick): the base stays put
  double standstill_sigma_rad = 1e-4;      // the same for roll, pitch, yaw
  template <class V>
  void VisitFields(V& v) {
    v("moving_sigma_m", moving_sigma_m);
    v("moving_sigma_per_m", moving_sigma_per_m);
    v("lateral_sigma_per_rad", lateral_sigma_per_rad);
    v("moving_yaw_sigma_rad", moving_yaw_sigma_rad);
    v("moving_yaw_sigma_per_rad", moving_yaw_sigma_per_rad);
    v("planar_sigma_m", planar_sigma_m);
    v("planar_sigma_rad", planar_sigma_rad);
    v("standstill_sigma_m", standstill_sigma_m);
    v("standstill_sigma_rad", standstill_sigma_rad);
  }
  void Validate() const;
};

// 1-sigma of the prior on the first keyframe (Initialize).
struct InitialUncertainty {
  double position_m = 0.3;
  double yaw_rad = 0.1;
  double tilt_rad = 0.02;
  double velocity_mps = 0.05;
  double gyro_bias_radps = 0.005;
  double accel_bias_mps2 = 0.1;
  template <class V>
  void VisitFields(V& v) {
    v("position_m", position_m);
    v("yaw_rad", yaw_rad);
    v("tilt_rad", tilt_rad);
    v("velocity_mps", velocity_mps);
    v("gyro_bias_radps", gyro_bias_radps);
    v("accel_bias_mps2", accel_bias_mps2);
  }
  void Validate() const;
};

struct MheParams {
  double keyframe_period_s = 0.1;     // (s) = the LiDAR sweep period, so scans land on keyframes
  int window_size = 6;   // keyframes in the window; 0.6 s covers the ICP latency (sweep + compute) with margin
  int max_iterations = 10;   // Ceres iterations per update, a cap: warm-started, most converge (1e-6) in a few
  double gravity_mps2 = 9.81;         // magnitude of gravity, along -z of the building
  ImuNoise imu;
  OdometryNoise odometry;
  InitialUncertainty initial;
  // ICP poses: covariance scaled and inflated (ICP's own is optimistic: it
  // ignores model errors), and gated against the prediction.
  double pose_covariance_scale = 10.0;   // factor on ICP's covariance
  double pose_min_sigma_m = 0.005;       // added in quadrature to its position sigma (m)
  double pose_min_sigma_rad = 0.001;     // and to its rotation sigma (rad)
  // Rejected when the position innovation exceeds max(pose_gate_min_m,
  // pose_gate_sigmas x the combined sigma of prediction and ICP).
  double pose_gate_sigmas = 6.0;
  double pose_gate_min_m = 0.05;
  WheelCheckParams wheels;   // the stuck-encoder check on every odometry interval (sensor_checks.hpp)
  template <class V>
  void VisitFields(V& v) {
    v("keyframe_period_s", keyframe_period_s);
    v("window_size", window_size);
    v("max_iterations", max_iterations);
    v("gravity_mps2", gravity_mps2);
    v("imu", imu);
    v("odometry", odometry);
    v("initial", initial);
    v("pose_covariance_scale", pose_covariance_scale);
    v("pose_min_sigma_m", pose_min_sigma_m);
    v("pose_min_sigma_rad", pose_min_sigma_rad);
    v("pose_gate_sigmas", pose_gate_sigmas);
    v("pose_gate_min_m", pose_gate_min_m);
    v("wheels", wheels);
  }
  void Validate() const;
};

struct Extrinsics {
  common::Rigidd T_base_imu;
  common::Rigidd T_base_lidar;
  common::BaseGeometry base;
  double wheel_ticks_per_rev = 4096.0;
};

enum class PoseUpdate { kApplied, kRejectedGate, kNoKeyframe };
const char* ToString(PoseUpdate u);

struct MheStats {
  int keyframes = 0;
  int marginalized = 0;
  int pose_updates = 0;
  int pose_rejected = 0;
  double last_cost = 0.0;
  int last_iterations = 0;
  double last_solve_ms = 0.0;        // wall time of the last Ceres solve
  double last_covariance_ms = 0.0;   // and of the covariance that followed
};

class MovingHorizonEstimator {
 public:
  MovingHorizonEstimator(const MheParams& params, const Extrinsics& extrinsics);
  ~MovingHorizonEstimator();

  // First keyframe at t with the base at T_building_base, level, at rest.
  void Initialize(double t_s, const common::Rigidd& T_building_base);
  bool initialized() const { return !window_.empty(); }

  // Samples must come in time order.
  void AddImu(const hal::ImuSample& s);
  void AddWheelEncoders(const hal::WheelEncoderSample& s);
  // Adds the keyframes whose time the IMU has reached; returns how many.
  int CreateDueKeyframes();
  // ICP: the lidar's pose at t_s (a keyframe time), covariance over [left
  // rotation in the building frame, translation about the building origin] as
  // ICP reports it.
  PoseUpdate AddLidarPose(double t_s, const common::Rigidd& T_building_lidar, const Mat6& covariance_icp);
  // Solves the window; returns false if Ceres failed.
  bool Optimize();

  // The IMU state at t (propagated from the keyframe before t), or nullopt
  // before the first keyframe.
  std::optional<NavState> StateAt(double t_s) const;
  common::Rigidd BasePose(const NavState& s) const;
  common::Rigidd LidarPose(const NavState& s) const;
  // Covariance of the newest keyframe's [position, rotation] (tangent, 6x6).
  Mat6 NewestPoseCovariance() const { return newest_cov_; }
  double newest_keyframe_time() const;
  double oldest_keyframe_time() const;
  const MheStats& stats() const { return stats_; }
  double TotalCost() const;
  const Extrinsics& extrinsics() const { return ex_; }
  // Wheels declared stuck (left out of the odometry), hal order.
  const std::array<bool, hal::kNumWheels>& stuck_wheels() const { return wheels_.stuck(); }
  // Odometry intervals that left out at least one wheel.
  int wheel_exclusions() const { return wheel_exclusions_; }

 private:
  struct Keyframe {
    double t_s = 0.0;
    std::array<double, kStateSize> x{};
    std::optional<std::array<std::int64_t, hal::kNumWheels>> ticks;
  };
  struct Factor {
    ceres::ResidualBlockId id;
    ceres::CostFunction* cost;   // owned by the problem
    std::vector<Keyframe*> states;
  };
  void AddFactor(ceres::CostFunction* cost, std::vector<Keyframe*> states);
  void Marginalize();
  NavState Propagate(const NavState& s, double t0, double t1) const;
  template <class F>
  void ForEachImuInterval(double t0, double t1, F&& f) const;
  std::optional<std::array<std::int64_t, hal::kNumWheels>> TicksAt(double t_s) const;
  // The odometry between two counts, from the wheels the stuck check lets through.
  OdometryMeasurement Odometry(const std::array<std::int64_t, 4>& a, const std::array<std::int64_t, 4>& b);
  void UpdateCovariance();

  MheParams params_;
  Extrinsics ex_;
  common::Rigidd T_imu_base_, T_imu_lidar_;
  Eigen::Vector3d gravity_;
  std::unique_ptr<ceres::Problem> problem_;
  StateManifold manifold_;
  std::deque<std::unique_ptr<Keyframe>> window_;
  std::list<Factor> factors_;
  std::deque<hal::ImuSample> imu_;
  std::deque<hal::WheelEncoderSample> encoders_;
  Mat6 newest_cov_ = Mat6::Identity();
  MheStats stats_;
  WheelConsistency wheels_;
  int wheel_exclusions_ = 0;
};

}  // namespace waco::estimation
