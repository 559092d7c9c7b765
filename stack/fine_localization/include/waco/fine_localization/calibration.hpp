#pragma once
// Extrinsic self-calibration of the laser sensor head (beyond the paper; why:
// docs/hal.md). Standing near a corner of three known planes (floor and two walls
// of the as-planned model), the head is moved through many orientations; every
// sensor's tilt (two angles: a turn about its own beam is unobservable and
// harmless) and offset (three), the base position and a small base yaw are
// estimated jointly by robust least squares against the planes, with their
// covariance. The result is saved as YAML for the stack to use: the true sensor
// pose is the nominal (URDF) pose times the calibration's transform.

#include <array>
#include <string>
#include <vector>

#include "waco/common/config.hpp"
#include "waco/fine_localization/hal.hpp"

namespace waco::fine_localization {

struct SensorCalibration {
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();   // roll, pitch, yaw in the sensor frame
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();       // in the sensor frame
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Zero();   // 1-sigma of rotation_rad
  Eigen::Vector3d offset_sigma_m = Eigen::Vector3d::Zero();       // 1-sigma of offset_m
  template <class V>
  void VisitFields(V& v) {
    v("rotation_rad", rotation_rad);
    v("offset_m", offset_m);
    v("rotation_sigma_rad", rotation_sigma_rad);
    v("offset_sigma_m", offset_sigma_m);
  }
  // A calibration corrects assembly errors: each rotation within kMaxRotationRad,
  // each offset within kMaxOffsetM, sigmas >= 0.
  static constexpr double kMaxRotationRad = 0.1;   // 5 x CalibrationParams' rotation prior (5.7 deg)
  static constexpr double kMaxOffsetM = 0.05;      // 5 x CalibrationParams' offset prior
  void Validate() const;
  // T_nominal_true: the sensor's true pose in its nominal frame.
  common::Rigidd Transform() const;
};

struct HeadCalibration {
  std::array<SensorCalibration, 3> sensors{};   // lds_0..lds_2
  double rms_residual_m = 0.0;                  // of the beams at the solution
  int beams_used = 0;
  std::string note;                             // summary: beams, rms, whether the planes settled
  template <class V>
  void VisitFields(V& v) {
    v("sensors", sensors);
    v("rms_residual_m", rms_residual_m);
    v("beams_used", beams_used);
    v("note", note);
  }
};

// Atomic YAML output; loading throws common::ConfigError naming file and field.
void SaveHeadCalibration(const HeadCalibration& calibration, const std::string& path);
HeadCalibration LoadHeadCalibration(const std::string& path);

// Priors are zero-mean 1-sigma, about the nominal head and the initial base pose.
struct CalibrationParams {
  double rotation_prior_sigma_rad = 0.02;   // of each sensor's tilt: ~1 deg, how far off a hand-assembled head may be
  double offset_prior_sigma_m = 0.01;       // of each sensor's offset (m)
  double base_position_prior_sigma_m = 0.05;   // of the base position (m)
  double base_yaw_prior_sigma_rad = 0.005;     // of the base yaw (rad)
  double cauchy_scale_m = 0.002;            // scale of the Cauchy loss on beam residuals (m)
  double noise_sigma_m = 0.0005;            // the sensors' range noise (m): weighs beams against the priors
  int max_plane_iterations = 10;            // re-ray-trace rounds
  double max_incidence_rad = 1.2;           // beams meeting their plane more obliquely are not used
  int max_solver_iterations = 100;          // Ceres iterations per plane assignment
  int min_beams = 30;                       // usable beams below this: no calibration
  template <class V>
  void VisitFields(V& v) {
    v("noise_sigma_m", noise_sigma_m);
    v("rotation_prior_sigma_rad", rotation_prior_sigma_rad);
    v("offset_prior_sigma_m", offset_prior_sigma_m);
    v("base_position_prior_sigma_m", base_position_prior_sigma_m);
    v("base_yaw_prior_sigma_rad", base_yaw_prior_sigma_rad);
    v("cauchy_scale_m", cauchy_scale_m);
    v("max_plane_iterations", max_plane_iterations);
    v("max_incidence_rad", max_incidence_rad);
    v("max_solver_iterations", max_solver_iterations);
    v("min_beams", min_beams);
  }
  void Validate() const;
};

struct CalibrationResult {
  bool ok = false;
  HeadCalibration calibration;
  common::Rigidd T_building_base;   // the jointly estimated base pose (nuisance)
  int plane_iterations = 0;
  std::string message;
};

class HeadCalibrator {
 public:
  HeadCalibrator(const common::BuildingModel& as_planned, const CalibrationParams& params);
  // `beams` carry the nominal sensor poses (URDF + joint encoders).
  CalibrationResult Calibrate(const common::Rigidd& T_building_base_initial, const std::vector<LaserMeasurement>& beams) const;

  // Whether a head pose is worth measuring: every beam is predicted to meet a
  // modelled plane within `max_range_m`, no more obliquely than max_incidence.
  // Oblique hits far away are what make a sensor's tilt observable (a tilt moves
  // the spot by range x angle) and separate it from its offset.
  bool UsefulPose(const common::Rigidd& T_building_flange, const std::array<common::Rigidd, 3>& T_flange_lds,
                  double max_range_m = 12.0) const;

  // Picks `count` of the candidate head poses (building frame) that together
  // determine the calibration best: greedy D-optimal design on the predicted
  // beams' Jacobians with respect to the 19 unknowns (base position and yaw,
  // five per sensor), starting from the priors. Returns indices into candidates.
  std::vector<std::size_t> SelectInformativePoses(const common::Rigidd& T_building_base,
                                                  const std::vector<common::Rigidd>& candidates_building_flange,
                                                  const std::array<common::Rigidd, 3>& T_flange_lds, int count) const;

  // The predicted range residual of a beam, templated (Jacobian tests).
  template <class T>
  static T Residual(const T* p, const T* yaw, const T* c, const Eigen::Matrix3d& R0, const common::Rigidd& T_base_lds,
                    double range_m, const Eigen::Vector3d& plane_point, const Eigen::Vector3d& plane_normal);

 private:
  const common::BuildingModel& model_;
  common::RayCaster caster_;
  CalibrationParams params_;
};

template <class T>
T HeadCalibrator::Residual(const T* p, const T* yaw, const T* c, const Eigen::Matrix3d& R0,
                           const common::Rigidd& T_base_lds, double range_m, const Eigen::Vector3d& plane_point,
                           const Eigen::Vector3d& plane_normal) {
  using V3 = Eigen::Matrix<T, 3, 1>;
  using M3 = Eigen::Matrix<T, 3, 3>;
  // Sensor error: roll c0, pitch c1 (about the sensor's x and y), offset c2..c4.
  const M3 dR = common::AxisAngle<T>(Eigen::Vector3d::UnitX(), c[0]) * common::AxisAngle<T>(Eigen::Vector3d::UnitY(), c[1]);
  const V3 dt(c[2], c[3], c[4]);
  const M3 R_base_true = T_base_lds.R.cast<T>() * dR;
  const V3 t_base_true = T_base_lds.R.cast<T>() * dt + T_base_lds.p.cast<T>();
  const M3 R = common::RotZ<T>(yaw[0]) * R0.cast<T>();
  const V3 o = V3(p[0], p[1], p[2]) + R * t_base_true;
  const V3 d = R * R_base_true.col(2);
  const V3 n = plane_normal.cast<T>();
  return T(range_m) - (plane_point.cast<T>() - o).dot(n) / d.dot(n);
}

}  // namespace waco::fine_localization
