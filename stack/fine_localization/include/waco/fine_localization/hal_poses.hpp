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
#include <functional>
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
  double standoff_m = 0.25;        // flange to wall along the normal (m)
  double tilt_rad = 0.10;          // orientation variation between poses (rad)
  double spread_m = 0.05;          // position variation between poses (m)
  double height_offset_m = -0.15;  // head height relative to the task point (m): lower is inside the arm's reach
  // Yaw of the whole scan away from square-on (rad; the lateral beam is always
  // turned away from the task wall). With 0 the poses are symmetric about the
  // wall normal and a rotational calibration error of a side sensor cancels to
  // first order; a mean incidence turns it into a position error growing with
  // the distance to the lateral reference (docs/hal.md).
  double yaw_offset_rad = 0.0;
  // Visibility (HalFlangePosesChecked): a pose is kept only if each beam is
  // predicted, from the as-planned model, to meet a surface within
  // max_beam_range_m no more obliquely than HAL's max_incidence_rad less
  // incidence_margin_rad; otherwise the yaw part of the variation is halved for
  // all poses alike, up to max_yaw_halvings times.
  double max_beam_range_m = 30.0;       // the sensor modules' range (m)
  double incidence_margin_rad = 0.1;    // (rad)
  int max_yaw_halvings = 5;
  template <class V>
  void VisitFields(V& v) {
    v("num_poses", num_poses);
    v("standoff_m", standoff_m);
    v("tilt_rad", tilt_rad);
    v("spread_m", spread_m);
    v("height_offset_m", height_offset_m);
    v("yaw_offset_rad", yaw_offset_rad);
    v("max_beam_range_m", max_beam_range_m);
    v("incidence_margin_rad", incidence_margin_rad);
    v("max_yaw_halvings", max_yaw_halvings);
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

// HalFlangePoses whose every pose `usable` accepts (given the flange pose in the
// building frame; in the station: all three beams predicted to return from the
// model). The variation about the vertical is what loses beams: turned toward
// the task wall by more than about (its distance from the wall) / (the lateral
// reference's distance), the lateral beam grazes the task wall and does not
// return (docs/hal.md). So that yaw is scaled down for all poses alike (they
// stay symmetric about the nominal, which cancels a side sensor's rotational
// calibration error to first order).
struct CheckedHalPoses {
  std::vector<common::Rigidd> poses;
  double yaw_scale = 1.0;      // of params.tilt_rad, about the vertical
  bool all_usable = false;     // false: even the smallest scale left some pose unusable
};
CheckedHalPoses HalFlangePosesChecked(const TaskGeometry& task, const HalPoseParams& params,
                                      const std::array<Eigen::Matrix3d, 3>& R_flange_lds,
                                      const std::function<bool(const common::Rigidd& T_building_flange)>& usable);

// Flange poses for a calibration scan: `count` random orientations within
// `max_tilt_rad` of the head orientation facing `task`, at positions within
// `spread_m` of the nominal standoff pose.
std::vector<common::Rigidd> CalibrationFlangePoses(const TaskGeometry& task, const HalPoseParams& params, int count,
                                                   double max_tilt_rad, const std::array<Eigen::Matrix3d, 3>& R_flange_lds,
                                                   common::Rng& rng);

}  // namespace waco::fine_localization
