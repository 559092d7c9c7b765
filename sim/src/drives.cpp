#include "waco/sim/drives.hpp"

#include "waco/common/config.hpp"
#include "waco/common/data_path.hpp"

namespace waco::sim {

using common::ConfigContext;
using common::LoadParams;
using common::LoadYamlFile;
using common::RequireNonNegative;
using common::RequirePositive;

void WheelDriveParams::Validate() const {
  RequirePositive(max_velocity_radps, "max_velocity_radps");
  RequirePositive(max_torque_Nm, "max_torque_Nm");
  RequirePositive(velocity_kp_Nm_per_radps, "velocity_kp_Nm_per_radps");
  RequireNonNegative(velocity_ki_Nm_per_rad, "velocity_ki_Nm_per_rad");
  RequireNonNegative(reflected_inertia_kgm2, "reflected_inertia_kgm2");
  RequirePositive(tyre_friction, "tyre_friction");
  RequireNonNegative(tyre_rolling_friction_m, "tyre_rolling_friction_m");
}

void ArmDriveParams::Validate() const {
  for (int i = 0; i < 6; ++i) {
    RequireNonNegative(reflected_inertia_kgm2[i], "reflected_inertia_kgm2");
    RequireNonNegative(joint_friction_Nm[i], "joint_friction_Nm");
    RequireNonNegative(joint_damping_Nms_per_rad[i], "joint_damping_Nms_per_rad");
    RequirePositive(position_kp_Nm_per_rad[i], "position_kp_Nm_per_rad");
    RequireNonNegative(position_kd_Nms_per_rad[i], "position_kd_Nms_per_rad");
    RequireNonNegative(position_ki_Nm_per_rads[i], "position_ki_Nm_per_rads");
  }
}

void MarkerParams::Validate() const {
  RequirePositive(spring_stiffness_N_per_m, "spring_stiffness_N_per_m");
  RequireNonNegative(spring_damping_Ns_per_m, "spring_damping_Ns_per_m");
  RequirePositive(dot_threshold_m, "dot_threshold_m");
}

DriveParams LoadDriveParams(const std::string& path) {
  DriveParams p;
  LoadParams(LoadYamlFile(path), ConfigContext{path, ""}, p);
  return p;
}

std::string DefaultDrivesPath() { return common::DataPath("robot_models/waco/drives.yaml"); }

}  // namespace waco::sim
