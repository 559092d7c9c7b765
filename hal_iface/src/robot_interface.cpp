#include "waco/hal_iface/robot_interface.hpp"

#include <cmath>
#include <sstream>

namespace waco::hal {

const char* ToString(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kNotConfigured: return "not configured";
    case Status::kNotActive: return "not active";
    case Status::kInvalidCommand: return "invalid command";
    case Status::kDeviceError: return "device error";
  }
  return "unknown";
}

const char* ToString(Device d) {
  switch (d) {
    case Device::kImu: return "imu";
    case Device::kBase: return "base";
    case Device::kLidar: return "lidar";
    case Device::kArm: return "arm";
    case Device::kLaserHead: return "laser_head";
  }
  return "unknown";
}

const char* ToString(DeviceHealth h) {
  switch (h) {
    case DeviceHealth::kOk: return "ok";
    case DeviceHealth::kStale: return "stale";
    case DeviceHealth::kFault: return "fault";
    case DeviceHealth::kEmergencyStop: return "emergency_stop";
    case DeviceHealth::kHolding: return "holding";
  }
  return "unknown";
}

Device WorstDevice(const DeviceStatuses& devices) {
  // Severity: emergency stop > fault > stale > holding > ok.
  auto rank = [](DeviceHealth h) {
    switch (h) {
      case DeviceHealth::kOk: return 0;
      case DeviceHealth::kHolding: return 1;
      case DeviceHealth::kStale: return 2;
      case DeviceHealth::kFault: return 3;
      case DeviceHealth::kEmergencyStop: return 4;
    }
    return 0;
  };
  int best = 0;
  for (int i = 1; i < kNumDevices; ++i)
    if (rank(devices[i].health) > rank(devices[best].health)) best = i;
  return static_cast<Device>(best);
}

namespace {
template <std::size_t N>
bool AllFinite(const std::array<double, N>& v, const char* what, std::ostringstream& err) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(v[i])) {
      err << what << "[" << i << "] = " << v[i] << " is not finite";
      return false;
    }
  }
  return true;
}

template <std::size_t N>
bool Within(const std::array<double, N>& v, const std::array<double, N>& lo, const std::array<double, N>& hi,
            const char* what, std::ostringstream& err) {
  for (std::size_t i = 0; i < N; ++i) {
    if (v[i] < lo[i] || v[i] > hi[i]) {
      err << what << "[" << i << "] = " << v[i] << " is outside [" << lo[i] << ", " << hi[i] << "]";
      return false;
    }
  }
  return true;
}

template <std::size_t N>
std::array<double, N> Negated(const std::array<double, N>& v) {
  std::array<double, N> n{};
  for (std::size_t i = 0; i < N; ++i) n[i] = -v[i];
  return n;
}
}  // namespace

std::string ValidateCommand(const Commands& c, const HardwareInfo& info) {
  std::ostringstream err;
  if (c.wheels) {
    if (!AllFinite(c.wheels->velocity_radps, "wheels.velocity_radps", err)) return err.str();
    std::array<double, kNumWheels> hi;
    hi.fill(info.wheel_velocity_limit_radps);
    if (!Within(c.wheels->velocity_radps, Negated(hi), hi, "wheels.velocity_radps", err)) return err.str();
  }
  if (c.arm) {
    const ArmCommand& a = *c.arm;
    if (!AllFinite(a.position_rad, "arm.position_rad", err)) return err.str();
    if (!AllFinite(a.velocity_radps, "arm.velocity_radps", err)) return err.str();
    if (!AllFinite(a.torque_Nm, "arm.torque_Nm", err)) return err.str();
    if (a.mode == ArmMode::kJointPosition) {
      if (!Within(a.position_rad, info.arm_position_lower_rad, info.arm_position_upper_rad, "arm.position_rad", err))
        return err.str();
      if (!Within(a.velocity_radps, Negated(info.arm_velocity_limit_radps), info.arm_velocity_limit_radps,
                  "arm.velocity_radps", err))
        return err.str();
    } else if (!Within(a.torque_Nm, Negated(info.arm_torque_limit_Nm), info.arm_torque_limit_Nm, "arm.torque_Nm", err)) {
      return err.str();
    }
  }
  return {};
}

}  // namespace waco::hal
