#include "waco/control/arm_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace waco::control {

void ArmControllerParams::Validate() const {
  for (int j = 0; j < kArmDof; ++j) {
    common::RequireNonNegative(kp_Nm_per_rad[j], "kp_Nm_per_rad");
    common::RequireNonNegative(kd_Nms_per_rad[j], "kd_Nms_per_rad");
  }
  common::RequirePositive(accel_filter_cutoff_hz, "accel_filter_cutoff_hz");
  common::RequirePositive(max_accel_radps2, "max_accel_radps2");
  common::RequirePositive(max_tracking_error_rad, "max_tracking_error_rad");
  common::RequireInRange(torque_limit_scale, 1e-3, 1.0, "torque_limit_scale");
  common::RequireInRange(velocity_guard_scale, 0.5, 1.0, "velocity_guard_scale");
  common::RequireInRange(command_latency_s, 0.0, 0.1, "command_latency_s");
}

ArmTorqueController::ArmTorqueController(const ArmDynamics& dynamics, const ArmControllerParams& params)
    : dyn_(dynamics), params_(params) {
  params_.Validate();
  kp_ = ToArmVec(params_.kp_Nm_per_rad);
  kd_ = ToArmVec(params_.kd_Nms_per_rad);
  tau_max_ = params_.torque_limit_scale * dyn_.effort_limit();
}

void ArmTorqueController::Reset(const hal::ArmVector& q) {
  q_ref_ = ToArmVec(q);
  dq_ref_.setZero();
  ddq_ref_.setZero();
  tau_ff_.setZero();
  tau_fb_.setZero();
  saturated_ = false;
  initialized_ = true;
}

hal::ArmCommand ArmTorqueController::Step(const hal::ArmJointState& measured, const hal::ArmVector& dq_cmd,
                                          double dt, const BaseMotion& base) {
  if (!initialized_) Reset(measured.position_rad);
  const ArmVec q = ToArmVec(measured.position_rad);
  const ArmVec dq = ToArmVec(measured.velocity_radps);
  ArmVec dq_new = ToArmVec(dq_cmd);
  if (dt > 0.0) {
    const double dv = params_.max_accel_radps2 * dt;
    for (int j = 0; j < kArmDof; ++j) dq_new[j] = std::clamp(dq_new[j], dq_ref_[j] - dv, dq_ref_[j] + dv);
    // Differentiate, then low-pass (first order, exact discretization).
    const ArmVec acc_raw = (dq_new - dq_ref_) / dt;
    const double a = 1.0 - std::exp(-2.0 * M_PI * params_.accel_filter_cutoff_hz * dt);
    ddq_ref_ += a * (acc_raw - ddq_ref_);
    q_ref_ += dq_new * dt;
  }
  dq_ref_ = dq_new;
  for (int j = 0; j < kArmDof; ++j) {
    q_ref_[j] = std::clamp(q_ref_[j], q[j] - params_.max_tracking_error_rad, q[j] + params_.max_tracking_error_rad);
    if (std::isfinite(dyn_.lower()[j])) q_ref_[j] = std::max(q_ref_[j], dyn_.lower()[j]);
    if (std::isfinite(dyn_.upper()[j])) q_ref_[j] = std::min(q_ref_[j], dyn_.upper()[j]);
  }
  const ArmVec ddq_guarded = GuardVelocity(q, dq, dt);
  tau_ff_ = dyn_.InverseDynamics(q, dq, ddq_guarded, base);
  tau_fb_ = kp_.cwiseProduct(q_ref_ - q) + kd_.cwiseProduct(dq_ref_ - dq);
  const ArmVec tau_total = tau_ff_ + tau_fb_;
  hal::ArmCommand cmd;
  cmd.mode = hal::ArmMode::kTorque;
  saturated_ = false;
  for (int j = 0; j < kArmDof; ++j) {
    const double tau = tau_total[j];
    const double clamped = std::clamp(tau, -tau_max_[j], tau_max_[j]);
    saturated_ = saturated_ || clamped != tau;
    cmd.torque_Nm[j] = clamped;
    cmd.position_rad[j] = q_ref_[j];
    cmd.velocity_radps[j] = dq_ref_[j];
  }
  return cmd;
}

ArmVec ArmTorqueController::GuardVelocity(const ArmVec& q, const ArmVec& dq, double dt) {
  guarded_ = false;
  ArmVec ddq = ddq_ref_;
  for (int j = 0; j < kArmDof; ++j) {
    const double cap = params_.velocity_guard_scale * dyn_.velocity_limit()[j];
    if (dt > 0.0) {
      const double horizon = dt + params_.command_latency_s;
      const double clamped = std::clamp(ddq[j], (-cap - dq[j]) / horizon, (cap - dq[j]) / horizon);
      guarded_ = guarded_ || clamped != ddq[j];
      ddq[j] = clamped;
    }
    if (kp_[j] <= 0.0) continue;
    const double max_lag = std::max(0.0, cap - std::abs(dq_ref_[j])) * kd_[j] / kp_[j];
    const double lag = q_ref_[j] - q[j];
    // Only a lag in the direction of motion asks for more speed.
    if (lag * dq_ref_[j] <= 0.0 || std::abs(lag) <= max_lag) continue;
    q_ref_[j] = q[j] + std::copysign(max_lag, lag);
    guarded_ = true;
  }
  return ddq;
}

hal::ArmCommand ArmTorqueController::PositionCommand(const hal::ArmVector& q, const hal::ArmVector& dq_ff) {
  hal::ArmCommand cmd;
  cmd.mode = hal::ArmMode::kJointPosition;
  cmd.position_rad = q;
  cmd.velocity_radps = dq_ff;
  cmd.torque_Nm.fill(0.0);
  return cmd;
}

}  // namespace waco::control
