#pragma once
// MockRobot: a RobotInterface with no physics, for unit tests of controllers and
// managers. It mirrors commands into states (as ros2_control's GenericSystem):
//   - wheel velocity commands are integrated into wheel angles and encoder ticks;
//   - in joint-position mode the arm state jumps to the commanded position and
//     reports the commanded velocity; in torque mode each joint integrates
//     ddq = tau / unit_inertia;
//   - IMU samples read gravity and zero rate (level and still, whatever the wheels do);
//   - a laser trigger answers at once with the ranges set by SetLaserRanges();
//   - every device reports the health set by SetHealth() (kOk by default).
// Time advances only through Advance(dt), so tests are exact.

#include <array>
#include <optional>

#include "waco/hal_iface/robot_interface.hpp"

namespace waco::hal {

class MockRobot final : public RobotInterface {
 public:
  struct Params {
    double wheel_encoder_ticks_per_rev = 4096.0;
    double imu_rate_hz = 250.0;
    double wheel_encoder_rate_hz = 100.0;
    double arm_state_rate_hz = 100.0;
    double unit_inertia_kgm2 = 1.0;   // torque-mode joint inertia
    void Validate() const;
  };

  MockRobot();
  explicit MockRobot(const Params& params);

  Status Configure() override;
  Status Activate() override;
  Status Deactivate() override;
  Status Read(Readings& out) noexcept override;
  Status Write(const Commands& commands) noexcept override;
  Status TriggerLaserDistance(std::uint32_t& id) noexcept override;
  double Now() const noexcept override { return t_s_; }
  HardwareInfo Info() const override;
  LifecycleState State() const noexcept override { return state_; }
  std::string LastError() const override { return last_error_; }

  // Test controls.
  void Advance(double dt_s);
  void SetLaserRanges(const std::array<std::optional<double>, kNumLaserSensors>& r) { laser_ranges_ = r; }
  void SetArmPosition(const ArmVector& q) { arm_q_ = q; }
  void SetHealth(Device d, DeviceStatus s) { health_[static_cast<int>(d)] = std::move(s); }
  const ArmCommand& LastArmCommand() const { return arm_cmd_; }
  const WheelVelocityCommand& LastWheelCommand() const { return wheel_cmd_; }

 private:
  Params params_;
  LifecycleState state_ = LifecycleState::kUnconfigured;
  std::string last_error_;
  double t_s_ = 0.0;
  double imu_count_ = 0, enc_count_ = 0, arm_count_ = 0;   // samples emitted per stream
  std::array<double, kNumWheels> wheel_angle_rad_{};
  WheelVelocityCommand wheel_cmd_{};
  ArmCommand arm_cmd_{};
  ArmVector arm_q_{}, arm_dq_{};
  std::array<std::optional<double>, kNumLaserSensors> laser_ranges_{};
  std::uint32_t trigger_count_ = 0;
  Readings pending_;
  DeviceStatuses health_{};
};

}  // namespace waco::hal
