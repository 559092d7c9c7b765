#pragma once
// Motion compensation of a LiDAR sweep: every point is moved from the sensor pose
// at its own firing time to the pose at a reference time, using a trajectory of
// the lidar (from the estimator: IMU-propagated over the sweep). Only the motion
// within the sweep matters, so the trajectory may be in any fixed frame.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "waco/common/geometry.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::localization {

// Pose of the lidar at time t in some fixed frame.
using LidarTrajectory = std::function<common::Rigidd(double t_s)>;

// The lidar's motion over one sweep, sampled: T_ref_lidar(t), the pose at t in
// the lidar frame at the reference time, at `knots` instants evenly spaced from
// the sweep's first firing (t0_s) to its last (t1_s).
struct SweepMotion {
  double t0_s = 0.0, t1_s = 0.0;
  std::vector<Eigen::Quaterniond> q_ref_lidar;   // consecutive ones on the same hemisphere
  std::vector<Eigen::Vector3d> p_ref_lidar_m;
};
// A 0.1 s sweep turns at most a few degrees; 32 knots leave sub-millimetre
// interpolation error.
SweepMotion SampleSweepMotion(const hal::LidarScan& scan, double t_ref_s, const LidarTrajectory& T_fixed_lidar,
                              int knots = 32);

// Points of `scan` in the lidar frame at the motion's reference time, the
// motion interpolated between its knots. Pure: the sampling above needs the
// trajectory's owner, this part does not (it may run on another thread).
std::vector<Eigen::Vector3f> Deskew(const hal::LidarScan& scan, const SweepMotion& motion);

// Points of `scan` in the lidar frame at `t_ref_s`: the two steps above.
std::vector<Eigen::Vector3f> Deskew(const hal::LidarScan& scan, double t_ref_s, const LidarTrajectory& T_fixed_lidar,
                                    int knots = 32);

// The raw points (no motion compensation), for comparison.
std::vector<Eigen::Vector3f> RawPoints(const hal::LidarScan& scan);

}  // namespace waco::localization
