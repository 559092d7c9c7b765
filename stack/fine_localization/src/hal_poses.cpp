#include "waco/fine_localization/hal_poses.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "waco/common/config.hpp"

namespace waco::fine_localization {

void HalPoseParams::Validate() const {
  if (num_poses < 2 || num_poses > 64) throw std::invalid_argument("num_poses must be in 2..64");
  common::RequireInRange(standoff_m, 0.08, 1.0, "standoff_m");
  common::RequireInRange(tilt_rad, 0.0, 0.5, "tilt_rad");
  common::RequireInRange(spread_m, 0.0, 0.3, "spread_m");
  common::RequireInRange(yaw_offset_rad, -0.6, 0.6, "yaw_offset_rad");
  common::RequirePositive(max_beam_range_m, "max_beam_range_m");
  common::RequireInRange(incidence_margin_rad, 0.0, 1.0, "incidence_margin_rad");
  if (max_yaw_halvings < 0 || max_yaw_halvings > 20) throw std::invalid_argument("max_yaw_halvings must be in 0..20");
}

Eigen::Matrix3d HeadOrientation(const TaskGeometry& task, const std::array<Eigen::Matrix3d, 3>& R_flange_lds) {
  const Eigen::Vector3d front = -task.wall_normal.normalized();
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d lateral = task.lateral_direction - task.lateral_direction.dot(front) * front;
  lateral.normalize();
  // Beam directions in the flange frame.
  const Eigen::Vector3d b0 = R_flange_lds[0].col(2), b1 = R_flange_lds[1].col(2), b2 = R_flange_lds[2].col(2);
  // Find R (building <- flange) with R b0 = front and either (R b1 = lateral,
  // R b2 = down) or (R b1 = down, R b2 = lateral), whichever is a rotation.
  for (int swap = 0; swap < 2; ++swap) {
    Eigen::Matrix3d B, W;
    B << b0, b1, b2;
    W << front, swap ? down : lateral, swap ? lateral : down;
    const Eigen::Matrix3d R = W * B.inverse();
    if (R.determinant() > 0.5) {
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
      return svd.matrixU() * svd.matrixV().transpose();
    }
  }
  throw std::invalid_argument("HeadOrientation: the sensor beams are not orthogonal");
}

namespace {
common::Rigidd NominalHeadPose(const TaskGeometry& task, const HalPoseParams& params, const Eigen::Matrix3d& R) {
  common::Rigidd T;
  T.R = R;
  T.p = task.point_m + params.standoff_m * task.wall_normal.normalized() + Eigen::Vector3d(0, 0, params.height_offset_m);
  return T;
}
}  // namespace

namespace {
// The HAL scan with the variation about the vertical scaled by yaw_scale.
std::vector<common::Rigidd> ScaledHalPoses(const TaskGeometry& task, const HalPoseParams& params,
                                           const std::array<Eigen::Matrix3d, 3>& R_flange_lds, double yaw_scale) {
  params.Validate();
  // The yaw offset turns the lateral beam away from the task wall, never into it.
  const Eigen::Vector3d front = -task.wall_normal.normalized();
  const double away = Eigen::Vector3d::UnitZ().cross(task.lateral_direction).dot(front) > 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(away * params.yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            HeadOrientation(task, R_flange_lds);
  const common::Rigidd nominal = NominalHeadPose(task, params, R);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d side = task.lateral_direction.normalized();
  // Tilts about the vertical and the lateral axis, and offsets, spread around the nominal pose.
  std::vector<common::Rigidd> out;
  for (int k = 0; k < params.num_poses; ++k) {
    const double a = 2.0 * M_PI * k / params.num_poses;
    common::Rigidd T = nominal;
    const Eigen::Matrix3d tilt =
        Eigen::AngleAxisd(yaw_scale * params.tilt_rad * std::cos(a), up).toRotationMatrix() *
        Eigen::AngleAxisd(params.tilt_rad * std::sin(a), side).toRotationMatrix();
    T.R = tilt * R;
    T.p += params.spread_m * (std::cos(a) * side + std::sin(a) * up);
    out.push_back(T);
  }
  return out;
}
}  // namespace

std::vector<common::Rigidd> HalFlangePoses(const TaskGeometry& task, const HalPoseParams& params,
                                           const std::array<Eigen::Matrix3d, 3>& R_flange_lds) {
  return ScaledHalPoses(task, params, R_flange_lds, 1.0);
}

CheckedHalPoses HalFlangePosesChecked(const TaskGeometry& task, const HalPoseParams& params,
                                      const std::array<Eigen::Matrix3d, 3>& R_flange_lds,
                                      const std::function<bool(const common::Rigidd& T_building_flange)>& usable) {
  CheckedHalPoses out;
  for (int h = 0; h <= params.max_yaw_halvings; ++h) {
    out.yaw_scale = std::ldexp(1.0, -h);
    out.poses = ScaledHalPoses(task, params, R_flange_lds, out.yaw_scale);
    out.all_usable = std::all_of(out.poses.begin(), out.poses.end(), usable);
    if (out.all_usable) break;
  }
  return out;
}

std::vector<common::Rigidd> CalibrationFlangePoses(const TaskGeometry& task, const HalPoseParams& params, int count,
                                                   double max_tilt_rad, const std::array<Eigen::Matrix3d, 3>& R_flange_lds,
                                                   common::Rng& rng) {
  const Eigen::Matrix3d R = HeadOrientation(task, R_flange_lds);
  const common::Rigidd nominal = NominalHeadPose(task, params, R);
  std::vector<common::Rigidd> out;
  for (int k = 0; k < count; ++k) {
    Eigen::Vector3d axis(rng.Normal(), rng.Normal(), rng.Normal());
    axis.normalize();
    common::Rigidd T = nominal;
    T.R = Eigen::AngleAxisd(rng.Uniform(0.0, max_tilt_rad), axis).toRotationMatrix() * R;
    T.p += params.spread_m * Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    out.push_back(T);
  }
  return out;
}

}  // namespace waco::fine_localization
