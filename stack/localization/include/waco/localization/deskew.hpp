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

// Points of `scan` in the lidar frame at `t_ref_s`. The trajectory is sampled at
// `knots` instants over the sweep and interpolated in between (a 0.1 s sweep
// turns at most a few degrees; 32 knots leave sub-millimetre interpolation error).
std::vector<Eigen::Vector3f> Deskew(const hal::LidarScan& scan, double t_ref_s, const LidarTrajectory& T_fixed_lidar,
                                    int knots = 32);

// The raw points (no motion compensation), for comparison.
std::vector<Eigen::Vector3f> RawPoints(const hal::LidarScan& scan);

}  // namespace waco::localization
