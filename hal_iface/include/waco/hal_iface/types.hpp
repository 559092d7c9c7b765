#pragma once
// Typed, timestamped readings and commands exchanged between the stack and a robot
// (simulated, mocked, or real). No simulator or driver type appears here.
//
// Time: every stamp is `t_s`, seconds on the robot clock (RobotInterface::Now()),
// monotonic, starting at 0 when the interface is activated.
// Frames: each reading is expressed in the frame of the sensor that produced it,
// named as in robot_models/waco/waco.urdf (imu, lidar, lds_0..2); wheel and arm
// joints are named and ordered as in the URDF.
// Units: SI (m, rad, s, N m); no degrees anywhere in this interface.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace waco::hal {

inline constexpr int kNumWheels = 4;   // order: front_left, front_right, rear_left, rear_right
inline constexpr int kNumArmJoints = 6;
inline constexpr int kNumLaserSensors = 3;
inline constexpr int kNumLidarRings = 16;

using Vec3 = std::array<double, 3>;
using ArmVector = std::array<double, kNumArmJoints>;

// One IMU sample, in the `imu` frame. Accelerometer reads specific force
// (at rest and level: +9.81 m/s^2 along z).
struct ImuSample {
  double t_s = 0.0;
  Vec3 angular_velocity_radps{};
  Vec3 specific_force_mps2{};
};

// Cumulative encoder counts of the four wheels, counted positive when the wheel
// drives the robot forward.
struct WheelEncoderSample {
  double t_s = 0.0;
  std::array<std::int64_t, kNumWheels> ticks{};
};

// One LiDAR return in the `lidar` frame. Points with no return are not reported,
// as the VLP-16 driver does.
struct LidarPoint {
  float x_m = 0.f, y_m = 0.f, z_m = 0.f;
  float intensity = 0.f;       // 0..255, driver units
  float t_offset_s = 0.f;      // time of the firing after LidarScan::t_start_s
  std::uint8_t ring = 0;       // 0 = lowest beam (-15 deg) ... 15 = highest (+15 deg)
};

// One revolution of the spinning LiDAR. Points are in firing order.
struct LidarScan {
  double t_start_s = 0.0;      // time of the first firing of the sweep
  double t_end_s = 0.0;        // time of the last firing of the sweep
  std::uint32_t sequence = 0;  // revolution counter
  std::vector<LidarPoint> points;
};

// Arm joint state as the arm's own encoders and torque sensors report it.
struct ArmJointState {
  double t_s = 0.0;
  ArmVector position_rad{};
  ArmVector velocity_radps{};
  ArmVector torque_Nm{};
  bool position_mode = true;   // true while the arm is in joint-position mode
};

// One triggered measurement of the three laser distance sensors (lds_0..2), each
// along +z of its frame. `std::nullopt` is an explicit no-return (out of range,
// glass, too steep an incidence).
struct LaserDistanceReading {
  double t_s = 0.0;            // time of the measurement (not of its arrival)
  std::uint32_t trigger_id = 0;
  std::array<std::optional<double>, kNumLaserSensors> range_m{};
};

// Everything that arrived since the previous RobotInterface::Read().
struct Readings {
  double t_s = 0.0;                          // robot clock at the time of the read
  std::vector<ImuSample> imu;
  std::vector<WheelEncoderSample> wheel_encoders;
  std::vector<LidarScan> lidar_scans;
  std::vector<LaserDistanceReading> laser_distances;
  std::optional<ArmJointState> arm;          // most recent arm state, if any
  void Clear() {
    imu.clear();
    wheel_encoders.clear();
    lidar_scans.clear();
    laser_distances.clear();
    arm.reset();
  }
};

// Wheel angular velocity set-points for the base motor controller, positive forward.
struct WheelVelocityCommand {
  std::array<double, kNumWheels> velocity_radps{};
};

enum class ArmMode { kJointPosition, kTorque };

// In kJointPosition the arm's internal controller tracks position_rad (with
// velocity_radps as feed-forward); in kTorque it applies torque_Nm, clamped to the
// joint torque limits.
struct ArmCommand {
  ArmMode mode = ArmMode::kJointPosition;
  ArmVector position_rad{};
  ArmVector velocity_radps{};
  ArmVector torque_Nm{};
};

// Commands for one write. Unset optionals leave the previous command in force.
struct Commands {
  std::optional<WheelVelocityCommand> wheels;
  std::optional<ArmCommand> arm;
  bool trigger_laser_distance = false;   // request one measurement of all three sensors
};

// Static facts about the connected hardware that the stack needs to interpret the
// readings. Geometry (frames, wheel radius, limits) comes from the URDF instead.
struct HardwareInfo {
  std::string implementation;            // "sim", "mock", "hil", ...
  double wheel_encoder_ticks_per_rev = 0.0;
  double imu_rate_hz = 0.0;
  double wheel_encoder_rate_hz = 0.0;
  double lidar_rate_hz = 0.0;
  double arm_state_rate_hz = 0.0;
  std::array<std::string, kNumWheels> wheel_joint_names{};
  std::array<std::string, kNumArmJoints> arm_joint_names{};
};

}  // namespace waco::hal
