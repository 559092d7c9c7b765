#pragma once
// Sensor-head poses for HAL and for the head's self-calibration.
//
// HAL: the head faces the task wall (lds_0, the tool axis, into the wall), one
// side beam points along the wall at the lateral reference and the other down at
// the floor, so that the three beams constrain the three axes of the base
// position. The poses vary by a few degrees and centimetres so that the beams hit
// different spots (robust to local roughness) from different angles.
//
// Self-calibration: many orientations around a corner of three known planes, so
// that every sensor's tilt and offset become observable.

#include <array>
#include <vector>

#include "waco/common/geometry.hpp"
#include "waco/common/random.hpp"

namespace waco::fine_localization {

// Where the work is: a point on the task wall, the wall's outward unit normal,
// and the horizontal unit direction from the task point toward the lateral
// reference wall.
struct TaskGeometry {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d wall_normal = Eigen::Vector3d::UnitY();
  Eigen::Vector3d lateral_direction = -Eigen::Vector3d::UnitX();
};

struct HalPoseParams {
  int num_poses = 6;               // the paper's count
  double standoff_m = 0.25;        // flange to wall along the normal
  double tilt_rad = 0.10;          // orientation variation between poses
  double spread_m = 0.05;          // position variation between poses
  double height_offset_m = -0.15;  // head height relative to the task point: lower is inside the arm's reach
  // Yaw of the whole scan away from square-on. With 0 the poses are symmetric
  // about the wall normal and a rotational calibration error of a side sensor
  // cancels to first order; a set-up with a mean incidence on the lateral
  // reference (like the paper's, evidently) turns that error into a position
  // error of range * sin(incidence) * angle, growing with the distance. The
  // lateral beam is always turned away from the task wall.
  double yaw_offset_rad = 0.0;
  template <class V>
  void VisitFields(V& v) {
    v("num_poses", num_poses);
    v("standoff_m", standoff_m);
    v("tilt_rad", tilt_rad);
    v("spread_m", spread_m);
    v("height_offset_m", height_offset_m);
    v("yaw_offset_rad", yaw_offset_rad);
  }
  void Validate() const;
};

// The head orientation that points lds_0 into the wall, one side beam at the
// lateral reference and the other at the floor: the mapping of lds_1/lds_2 to
// lateral/down is chosen so that the frame is right-handed. R_flange_lds gives
// each sensor's beam direction (z) in the flange frame.
Eigen::Matrix3d HeadOrientation(const TaskGeometry& task, const std::array<Eigen::Matrix3d, 3>& R_flange_lds);

// Flange poses (building frame) for one HAL scan.
std::vector<common::Rigidd> HalFlangePoses(const TaskGeometry& task, const HalPoseParams& params,
                                           const std::array<Eigen::Matrix3d, 3>& R_flange_lds);

// Flange poses for a calibration scan: `count` random orientations within
// `max_tilt_rad` of the head orientation facing `task`, at positions within
// `spread_m` of the nominal standoff pose.
std::vector<common::Rigidd> CalibrationFlangePoses(const TaskGeometry& task, const HalPoseParams& params, int count,
                                                   double max_tilt_rad, const std::array<Eigen::Matrix3d, 3>& R_flange_lds,
                                                   common::Rng& rng);

}  // namespace waco::fine_localization
