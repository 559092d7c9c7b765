#include "waco/hal_iface/mock_robot.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace waco::hal {

namespace {
constexpr double kGravity_mps2 = 9.81;
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

void MockRobot::Params::Validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("MockRobot::Params.") + name + " = " +
                                  std::to_string(v) + ": must be positive");
  };
  positive(wheel_encoder_ticks_per_rev, "wheel_encoder_ticks_per_rev");
  positive(imu_rate_hz, "imu_rate_hz");
  positive(wheel_encoder_rate_hz, "wheel_encoder_rate_hz");
  positive(arm_state_rate_hz, "arm_state_rate_hz");
  positive(unit_inertia_kgm2, "unit_inertia_kgm2");
}

MockRobot::MockRobot() : MockRobot(Params{}) {}
MockRobot::MockRobot(const Params& params) : params_(params) { params_.Validate(); }

Status MockRobot::Configure() {
  if (state_ == LifecycleState::kActive) return Status::kOk;
  state_ = LifecycleState::kInactive;
  return Status::kOk;
}

Status MockRobot::Activate() {
  if (state_ == LifecycleState::kUnconfigured) {
    last_error_ = "Activate() before Configure()";
    return Status::kNotConfigured;
  }
  state_ = LifecycleState::kActive;
  t_s_ = 0.0;
  imu_count_ = enc_count_ = arm_count_ = 0;
  return Status::kOk;
}

Status MockRobot::Deactivate() {
  wheel_cmd_ = {};
  arm_cmd_.mode = ArmMode::kJointPosition;
  arm_cmd_.position_rad = arm_q_;
  arm_dq_ = {};
  state_ = LifecycleState::kInactive;
  return Status::kOk;
}

Status MockRobot::Read(Readings& out) noexcept {
  out.Clear();
  if (state_ != LifecycleState::kActive) {
    last_error_ = "Read() while not active";
    return Status::kNotActive;
  }
  std::swap(out, pending_);
  pending_.Clear();
  out.t_s = t_s_;
  out.devices = health_;
  return Status::kOk;
}

Status MockRobot::Write(const Commands& commands) noexcept {
  if (state_ != LifecycleState::kActive) {
    last_error_ = "Write() while not active";
    return Status::kNotActive;
  }
  std::string why = ValidateCommand(commands, Info());
  if (!why.empty()) {
    last_error_ = why;
    return Status::kInvalidCommand;
  }
  if (commands.wheels) wheel_cmd_ = *commands.wheels;
  if (commands.arm) arm_cmd_ = *commands.arm;
  return Status::kOk;
}

Status MockRobot::TriggerLaserDistance(std::uint32_t& id) noexcept {
  if (state_ != LifecycleState::kActive) {
    last_error_ = "TriggerLaserDistance() while not active";
    return Status::kNotActive;
  }
  LaserDistanceReading r;
  r.t_s = r.t_arrival_s = t_s_;
  r.trigger_id = id = ++trigger_count_;
  r.range_m = laser_ranges_;
  pending_.laser_distances.push_back(r);
  return Status::kOk;
}

HardwareInfo MockRobot::Info() const {
  HardwareInfo info;
  info.implementation = "mock";
  info.wheel_encoder_ticks_per_rev = params_.wheel_encoder_ticks_per_rev;
  info.imu_rate_hz = params_.imu_rate_hz;
  info.wheel_encoder_rate_hz = params_.wheel_encoder_rate_hz;
  info.arm_state_rate_hz = params_.arm_state_rate_hz;
  info.wheel_joint_names = {"wheel_front_left", "wheel_front_right", "wheel_rear_left", "wheel_rear_right"};
  info.arm_joint_names = {"j1", "j2", "j3", "j4", "j5", "j6"};
  return info;
}

void MockRobot::Advance(double dt_s) {
  if (state_ != LifecycleState::kActive || !(dt_s > 0.0)) return;
  t_s_ += dt_s;
  for (int i = 0; i < kNumWheels; ++i) wheel_angle_rad_[i] += wheel_cmd_.velocity_radps[i] * dt_s;
  if (arm_cmd_.mode == ArmMode::kJointPosition) {
    arm_q_ = arm_cmd_.position_rad;
    arm_dq_ = arm_cmd_.velocity_radps;
  } else {
    for (int j = 0; j < kNumArmJoints; ++j) {
      arm_dq_[j] += arm_cmd_.torque_Nm[j] / params_.unit_inertia_kgm2 * dt_s;
      arm_q_[j] += arm_dq_[j] * dt_s;
    }
  }
  const double eps = 1e-9;
  while (imu_count_ / params_.imu_rate_hz <= t_s_ + eps) {
    ImuSample s;
    s.t_s = s.t_arrival_s = imu_count_++ / params_.imu_rate_hz;
    s.specific_force_mps2 = {0.0, 0.0, kGravity_mps2};
    pending_.imu.push_back(s);
  }
  while (enc_count_ / params_.wheel_encoder_rate_hz <= t_s_ + eps) {
    WheelEncoderSample s;
    s.t_s = s.t_arrival_s = enc_count_++ / params_.wheel_encoder_rate_hz;
    for (int i = 0; i < kNumWheels; ++i)
      s.ticks[i] = static_cast<std::int64_t>(
          std::floor(wheel_angle_rad_[i] / kTwoPi * params_.wheel_encoder_ticks_per_rev));
    pending_.wheel_encoders.push_back(s);
  }
  while (arm_count_ / params_.arm_state_rate_hz <= t_s_ + eps) {
    ArmJointState a;
    a.t_s = a.t_arrival_s = arm_count_++ / params_.arm_state_rate_hz;
    a.position_rad = arm_q_;
    a.velocity_radps = arm_dq_;
    a.torque_Nm = arm_cmd_.mode == ArmMode::kTorque ? arm_cmd_.torque_Nm : ArmVector{};
    a.position_mode = arm_cmd_.mode == ArmMode::kJointPosition;
    pending_.arm = a;
  }
}

}  // namespace waco::hal
