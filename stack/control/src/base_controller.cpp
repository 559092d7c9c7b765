#include "waco/control/base_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace waco::control {

BaseVelocity MeasuredBaseVelocity(const Eigen::Matrix3d& R, const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  return {R.col(0).dot(v), w.z()};
}

void BaseControllerParams::Validate() const {
  common::RequireNonNegative(ki_v_per_s, "ki_v_per_s");
  common::RequireNonNegative(ki_omega_per_s, "ki_omega_per_s");
  common::RequireNonNegative(max_integral_v_mps, "max_integral_v_mps");
  common::RequireNonNegative(max_integral_omega_radps, "max_integral_omega_radps");
  common::RequirePositive(max_wheel_velocity_radps, "max_wheel_velocity_radps");
  common::RequireNonNegative(idle_threshold, "idle_threshold");
}

BaseVelocityController::BaseVelocityController(const common::BaseGeometry& geometry, const BaseControllerParams& params)
    : geometry_(geometry), params_(params) {
  params_.Validate();
  if (!(geometry_.wheel_radius_m > 0.0) || !(geometry_.track_m > 0.0))
    throw std::invalid_argument("BaseVelocityController: wheel radius and track must be positive");
}

void BaseVelocityController::Reset() { i_v_ = i_w_ = 0.0; }

hal::WheelVelocityCommand BaseVelocityController::Wheels(double v, double w) const {
  hal::WheelVelocityCommand c;
  c.velocity_radps = geometry_.WheelVelocities(v, w);
  return c;
}

hal::WheelVelocityCommand BaseVelocityController::FeedForward(const BaseVelocity& d) const {
  hal::WheelVelocityCommand c = Wheels(d.v_mps, d.omega_radps);
  for (double& x : c.velocity_radps)
    x = std::clamp(x, -params_.max_wheel_velocity_radps, params_.max_wheel_velocity_radps);
  return c;
}

hal::WheelVelocityCommand BaseVelocityController::Step(const BaseVelocity& d, const BaseVelocity& m, double dt) {
  const double idle = params_.idle_threshold;
  if (std::abs(d.v_mps) <= idle && std::abs(d.omega_radps) <= idle) {
    Reset();
    return FeedForward(d);
  }
  const double ev = d.v_mps - m.v_mps, ew = d.omega_radps - m.omega_radps;
  const double iv = std::clamp(i_v_ + params_.ki_v_per_s * ev * dt, -params_.max_integral_v_mps,
                               params_.max_integral_v_mps);
  const double iw = std::clamp(i_w_ + params_.ki_omega_per_s * ew * dt, -params_.max_integral_omega_radps,
                               params_.max_integral_omega_radps);
  // Conditional integration: keep the update unless it drives a wheel further
  // into saturation.
  const hal::WheelVelocityCommand trial = Wheels(d.v_mps + iv, d.omega_radps + iw);
  const hal::WheelVelocityCommand before = Wheels(d.v_mps + i_v_, d.omega_radps + i_w_);
  bool worse = false;
  for (int i = 0; i < hal::kNumWheels; ++i) {
    const double lim = params_.max_wheel_velocity_radps;
    if (std::abs(trial.velocity_radps[i]) > lim && std::abs(trial.velocity_radps[i]) > std::abs(before.velocity_radps[i]))
      worse = true;
  }
  if (!worse) {
    i_v_ = iv;
    i_w_ = iw;
  }
  hal::WheelVelocityCommand c = Wheels(d.v_mps + i_v_, d.omega_radps + i_w_);
  for (double& x : c.velocity_radps)
    x = std::clamp(x, -params_.max_wheel_velocity_radps, params_.max_wheel_velocity_radps);
  return c;
}

}  // namespace waco::control
