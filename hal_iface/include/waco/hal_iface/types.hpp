#pragma once
// Typed, timestamped readings and commands exchanged between the stack and a robot
// (simulated, mocked, or real). No simulator or driver type appears here.
//
// Time: every reading carries `t_s`, the time of the measurement, and
// `t_arrival_s`, when the implementation received it, both in seconds on the
// robot clock (RobotInterface::Now()): monotonic, 0 at Activate(). How a device's
// own clock (the VLP-16's microseconds past the hour, the MTi's SampleTimeFine)
// is mapped onto it is the driver's business; docs/hil_wire.md says how ours do.
// Frames: each reading is expressed in the frame of the sensor that produced it,
// named as in robot_models/waco/waco.urdf (imu, lidar, lds_0..2); wheel and arm
// joints are named and ordered as in the URDF.
// Units: SI (m, rad, s, N m); no degrees anywhere in this interface.

#include <array>
#include <cstdint>
#include <limits>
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
  double t_arrival_s = 0.0;
  Vec3 angular_velocity_radps{};
  Vec3 specific_force_mps2{};
};

// Cumulative encoder counts of the four wheels, counted positive when the wheel
// drives the robot forward.
struct WheelEncoderSample {
  double t_s = 0.0;
  double t_arrival_s = 0.0;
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
  double t_arrival_s = 0.0;    // when the whole sweep had arrived
  std::uint32_t sequence = 0;  // revolution counter
  std::vector<LidarPoint> points;
};

// Arm joint state as the arm's own encoders and torque sensors report it.
struct ArmJointState {
  double t_s = 0.0;
  double t_arrival_s = 0.0;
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
  double t_arrival_s = 0.0;
  std::uint32_t trigger_id = 0;  // the id RobotInterface::TriggerLaserDistance returned
  std::array<std::optional<double>, kNumLaserSensors> range_m{};
};

// The devices behind the interface, each with its own health.
enum class Device : std::uint8_t { kImu, kBase, kLidar, kArm, kLaserHead };
inline constexpr int kNumDevices = 5;

// kOk: streaming and accepting commands. kStale: nothing arrived within the
// device's staleness limit (a dead or unplugged device; "no sweep yet" after
// Activate is kOk until the limit passes). kFault: the device reported a fault
// or its link is gone. kEmergencyStop: the device is in emergency stop.
// kHolding: the device stopped itself because commands stopped (its command
// watchdog: the base stands still, the arm holds); it resumes with the next
// command. docs/hal_iface.md gives the stack's policy for each.
enum class DeviceHealth : std::uint8_t { kOk, kStale, kFault, kEmergencyStop, kHolding };

struct DeviceStatus {
  DeviceHealth health = DeviceHealth::kOk;
  std::string detail;   // empty when kOk; otherwise what the implementation saw
};
using DeviceStatuses = std::array<DeviceStatus, kNumDevices>;

// Everything that arrived since the previous RobotInterface::Read().
struct Readings {
  double t_s = 0.0;                          // robot clock at the time of the read
  std::vector<ImuSample> imu;
  std::vector<WheelEncoderSample> wheel_encoders;
  std::vector<LidarScan> lidar_scans;
  std::vector<LaserDistanceReading> laser_distances;
  std::optional<ArmJointState> arm;          // most recent arm state, if any
  DeviceStatuses devices{};                  // health at the time of the read (a state, not an event)
  const DeviceStatus& device(Device d) const { return devices[static_cast<int>(d)]; }
  void Clear() {
    imu.clear();
    wheel_encoders.clear();
    lidar_scans.clear();
    laser_distances.clear();
    arm.reset();
    devices = {};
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

// Commands for one write. Unset optionals leave the previous command in force,
// until the implementation's command watchdog (HardwareInfo::command_timeout_s)
// stops the base and holds the arm.
struct Commands {
  std::optional<WheelVelocityCommand> wheels;
  std::optional<ArmCommand> arm;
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
  // Command watchdog: without a fresh wheel command for this long the base
  // stops; without a fresh arm command the arm holds where it is (0: none).
  double command_timeout_s = 0.0;
  // The longest time from Write() to the device applying the command, plus
  // how late the executor's cycles may run: a command stays in force for up
  // to a cycle plus this (0: applied at once, lockstep).
  double command_latency_s = 0.0;
  // Limits a command must respect (ValidateCommand); +-inf where there is none.
  double wheel_velocity_limit_radps = std::numeric_limits<double>::infinity();
  ArmVector arm_position_lower_rad = Filled(-std::numeric_limits<double>::infinity());
  ArmVector arm_position_upper_rad = Filled(std::numeric_limits<double>::infinity());
  ArmVector arm_velocity_limit_radps = Filled(std::numeric_limits<double>::infinity());
  ArmVector arm_torque_limit_Nm = Filled(std::numeric_limits<double>::infinity());
  static ArmVector Filled(double v) {
    ArmVector a;
    a.fill(v);
    return a;
  }
};

const char* ToString(Device device);
const char* ToString(DeviceHealth health);

}  // namespace waco::hal
