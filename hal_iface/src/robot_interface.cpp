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
}  // namespace

std::string ValidateCommand(const Commands& c) {
  std::ostringstream err;
  if (c.wheels && !AllFinite(c.wheels->velocity_radps, "wheels.velocity_radps", err)) return err.str();
  if (c.arm) {
    if (!AllFinite(c.arm->position_rad, "arm.position_rad", err)) return err.str();
    if (!AllFinite(c.arm->velocity_radps, "arm.velocity_radps", err)) return err.str();
    if (!AllFinite(c.arm->torque_Nm, "arm.torque_Nm", err)) return err.str();
  }
  return {};
}

}  // namespace waco::hal
