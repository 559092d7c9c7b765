#pragma once
// The arm part of the whole-body motion controller (paper Sec. III-E): the MPC's
// joint velocities are integrated to position references and differentiated and
// low-passed to acceleration references; the three levels are tracked in torque
// mode by inverse dynamics plus feedback on the position and velocity errors
// (which absorbs the unmodelled joint friction), clamped to the torque limits:
//
//   dq_ref = slew(dq_mpc, max_accel dt),   q_ref += dq_ref dt,
//   ddq_ref = LPF((dq_ref - dq_ref_prev) / dt)
//   tau = ID(q, dq, ddq_ref) + Kp (q_ref - q) + Kd (dq_ref - dq),   |tau| <= tau_max
//
// q_ref is the reference for the end of the control period (the torque is held
// over it), (q, dq) the latest measurement.
//
// Velocity guard: the position feedback that closes a lag (friction) asks a joint
// for about dq_ref + (Kp / Kd) (q_ref - q); at a joint commanded near its velocity
// limit that would drive it past the limit. So the lag the reference keeps in
// the direction of motion is at most (v_cap - |dq_ref|) Kd / Kp, with v_cap =
// velocity_guard_scale x the joint's URDF limit: a lag the limit does not allow
// to close is dropped (the reference slides back towards the measurement). The
// low-passed acceleration reference lags the slewed velocity reference, so at the
// end of a ramp to the limit it would go on accelerating the joint: the
// acceleration fed to the inverse dynamics is kept within what takes the
// measured velocity to +-v_cap in one control period.
//
// Anti-windup: q_ref is kept within max_tracking_error_rad of the measured
// position and within the joint's position limits. In joint-position mode (HAL,
// final positioning) the command is passed to the arm's own position controller.

#include <array>

#include "waco/common/config.hpp"
#include "waco/control/arm_dynamics.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::control {

struct ArmControllerParams {
  using A6 = std::array<double, kArmDof>;
  // Feedback gains (1/4 to 1/2 of the firmware's position gains, drives.yaml): the
  // model carries the load, the feedback the unmodelled friction (0.15-0.6 N m).
  // Tested at 100 Hz with the arm readings of the hal.
  A6 kp_Nm_per_rad{150.0, 250.0, 150.0, 60.0, 60.0, 40.0};
  A6 kd_Nms_per_rad{12.0, 18.0, 10.0, 2.5, 2.5, 1.5};
  double accel_filter_cutoff_hz = 8.0;     // first-order low-pass on the differentiated velocity
  // Slew limit of the velocity reference: the MPC's joint rates can step from
  // rest to the limit between two cycles (a new target), which the torque loop
  // would chase with saturated torques and overshoot the velocity limits.
  double max_accel_radps2 = 3.0;
  double max_tracking_error_rad = 0.2;     // q_ref is pulled back to within this of q
  double torque_limit_scale = 1.0;         // of the URDF effort limits (40/80/40/20/20/20 N m)
  // The velocity guard's bound v_cap, as a fraction of the URDF velocity limits.
  double velocity_guard_scale = 1.0;
  // The longest time a torque command may stay applied beyond its cycle (the
  // robot's command latency and the executor's lateness): the velocity guard
  // keeps the joint speed under v_cap over dt plus this. 0 in lockstep; the
  // manager raises it to the robot's hal::HardwareInfo::command_latency_s.
  double command_latency_s = 0.0;
  template <class V>
  void VisitFields(V& v) {
    v("kp_Nm_per_rad", kp_Nm_per_rad);
    v("kd_Nms_per_rad", kd_Nms_per_rad);
    v("accel_filter_cutoff_hz", accel_filter_cutoff_hz);
    v("max_accel_radps2", max_accel_radps2);
    v("max_tracking_error_rad", max_tracking_error_rad);
    v("torque_limit_scale", torque_limit_scale);
    v("velocity_guard_scale", velocity_guard_scale);
    v("command_latency_s", command_latency_s);
  }
  void Validate() const;
};

class ArmTorqueController {
 public:
  ArmTorqueController(const ArmDynamics& dynamics, const ArmControllerParams& params);

  // Starts the references at the measured position, at rest.
  void Reset(const hal::ArmVector& q_measured_rad);
  // The next Step starts the references from its measurement.
  void Restart() { initialized_ = false; }
  bool initialized() const { return initialized_; }

  // One control period of dt_s with the MPC's joint velocities (rad/s). Resets
  // itself from `measured` on the first call.
  hal::ArmCommand Step(const hal::ArmJointState& measured, const hal::ArmVector& dq_ref_radps, double dt_s,
                       const BaseMotion& base = {});

  // Joint-position mode: the arm's internal controller tracks q (with dq as feed-forward).
  static hal::ArmCommand PositionCommand(const hal::ArmVector& q_rad, const hal::ArmVector& dq_ff_radps = {});

  const ArmVec& q_ref() const { return q_ref_; }
  const ArmVec& dq_ref() const { return dq_ref_; }
  const ArmVec& ddq_ref() const { return ddq_ref_; }
  const ArmVec& tau_feedforward() const { return tau_ff_; }   // of the last step
  const ArmVec& tau_feedback() const { return tau_fb_; }
  bool saturated() const { return saturated_; }              // a joint hit its torque limit in the last step
  bool velocity_guarded() const { return guarded_; }         // the velocity guard moved q_ref in the last step
  const ArmControllerParams& params() const { return params_; }

 private:
  const ArmDynamics& dyn_;
  ArmControllerParams params_;
  ArmVec kp_, kd_, tau_max_;
  bool initialized_ = false;
  ArmVec q_ref_ = ArmVec::Zero(), dq_ref_ = ArmVec::Zero(), ddq_ref_ = ArmVec::Zero();
  ArmVec tau_ff_ = ArmVec::Zero(), tau_fb_ = ArmVec::Zero();
  bool saturated_ = false, guarded_ = false;

  // The velocity guard (see the file comment): moves q_ref, and returns the
  // acceleration for the inverse dynamics; sets guarded_.
  ArmVec GuardVelocity(const ArmVec& q, const ArmVec& dq, double dt);
};

}  // namespace waco::control
