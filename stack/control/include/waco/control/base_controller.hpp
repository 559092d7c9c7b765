#pragma once
// The base part of the whole-body motion controller (paper Sec. III-E): the MPC's
// base velocities become feed-forward wheel velocities through a two-wheel
// differential-drive model, plus a term from the integrated error between the
// desired and the measured linear and angular base velocity, which compensates
// the skid-steer slip (the four-wheel base turns at 30-60% of the rate the
// two-wheel model predicts):
//
//   I_v += ki_v (v_des - v_meas) dt,   I_w += ki_w (w_des - w_meas) dt
//   v_wheel = DiffDrive(v_des, w_des) + DiffDrive(I_v, I_w)
//
// Anti-windup: the integrals are bounded, and frozen while a wheel command
// saturates in the direction of the error. While both desired velocities are
// zero the integrals are cleared (the base is to stand still).

#include "waco/common/base_geometry.hpp"
#include "waco/common/config.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::control {

struct BaseVelocity {
  double v_mps = 0.0;        // forward speed of base_link
  double omega_radps = 0.0;  // yaw rate
};

// The measured base velocity from an estimate in the building frame: the speed
// along base_link's x axis and the yaw rate (building z component).
BaseVelocity MeasuredBaseVelocity(const Eigen::Matrix3d& R_building_base, const Eigen::Vector3d& v_building_mps,
                                  const Eigen::Vector3d& omega_building_radps);

struct BaseControllerParams {
  double ki_v_per_s = 2.0;                 // integral gain on the speed error
  double ki_omega_per_s = 4.0;             // integral gain on the yaw-rate error
  double max_integral_v_mps = 0.3;         // bound of the speed integral I_v (m/s)
  double max_integral_omega_radps = 2.0;   // bound of the yaw-rate integral I_w (rad/s; docs/mpc_control.md)
  double max_wheel_velocity_radps = 6.0;   // wheel command limit (rad/s), drives.yaml wheels.max_velocity_radps
  double idle_threshold = 1e-4;            // |v_des| (m/s) and |w_des| (rad/s) below: clear the integrals
  template <class V>
  void VisitFields(V& v) {
    v("ki_v_per_s", ki_v_per_s);
    v("ki_omega_per_s", ki_omega_per_s);
    v("max_integral_v_mps", max_integral_v_mps);
    v("max_integral_omega_radps", max_integral_omega_radps);
    v("max_wheel_velocity_radps", max_wheel_velocity_radps);
    v("idle_threshold", idle_threshold);
  }
  void Validate() const;
};

class BaseVelocityController {
 public:
  BaseVelocityController(const common::BaseGeometry& geometry, const BaseControllerParams& params);

  void Reset();
  hal::WheelVelocityCommand Step(const BaseVelocity& desired, const BaseVelocity& measured, double dt_s);
  // The feed-forward part alone (what a controller without slip compensation sends).
  hal::WheelVelocityCommand FeedForward(const BaseVelocity& desired) const;

  double integral_v_mps() const { return i_v_; }
  double integral_omega_radps() const { return i_w_; }
  const BaseControllerParams& params() const { return params_; }

 private:
  hal::WheelVelocityCommand Wheels(double v, double w) const;
  common::BaseGeometry geometry_;
  BaseControllerParams params_;
  double i_v_ = 0.0, i_w_ = 0.0;
};

}  // namespace waco::control
