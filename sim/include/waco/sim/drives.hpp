#pragma once
// Drive properties that a URDF cannot hold (robot_models/waco/drives.yaml):
// wheel motor limits and gains, reflected rotor inertias, joint friction, the arm
// firmware's position-controller gains, the marker spring. The simulator uses all
// of it; the stack uses only the reflected inertias (its inverse dynamics). Sensor
// resolutions are sensor parameters (sim/sensors), reported to the stack through
// hal::HardwareInfo.

#include <array>
#include <string>

namespace waco::sim {

// Per wheel.
struct WheelDriveParams {
  double max_velocity_radps = 6.0;   // wheel speed limit of the motor controller
  double max_torque_Nm = 30.0;       // motor torque limit
  // The base motor controller's PI wheel-velocity loop (firmware emulation).
  double velocity_kp_Nm_per_radps = 20.0;
  double velocity_ki_Nm_per_rad = 200.0;
  double reflected_inertia_kgm2 = 0.10;    // rotor inertia at the wheel (MuJoCo armature)
  double tyre_friction = 0.9;              // sliding friction coefficient of wheel contacts, both tangent directions
  double tyre_rolling_friction_m = 0.002;  // MuJoCo rolling friction: resisting torque per unit normal force (m)
  template <class V>
  void VisitFields(V& v) {
    v("max_velocity_radps", max_velocity_radps);
    v("max_torque_Nm", max_torque_Nm);
    v("velocity_kp_Nm_per_radps", velocity_kp_Nm_per_radps);
    v("velocity_ki_Nm_per_rad", velocity_ki_Nm_per_rad);
    v("reflected_inertia_kgm2", reflected_inertia_kgm2);
    v("tyre_friction", tyre_friction);
    v("tyre_rolling_friction_m", tyre_rolling_friction_m);
  }
  void Validate() const;
};

// Per joint j1..j6.
struct ArmDriveParams {
  using A6 = std::array<double, 6>;
  A6 reflected_inertia_kgm2{0.08, 0.08, 0.08, 0.02, 0.02, 0.02};   // rotor inertia x gear^2 (MuJoCo armature)
  A6 joint_friction_Nm{0.4, 0.6, 0.4, 0.15, 0.15, 0.15};          // dry friction (MuJoCo frictionloss)
  A6 joint_damping_Nms_per_rad{0.3, 0.3, 0.3, 0.1, 0.1, 0.1};     // viscous damping
  // The firmware's joint-position PID (position mode).
  A6 position_kp_Nm_per_rad{600, 800, 500, 80, 80, 40};
  A6 position_kd_Nms_per_rad{40, 50, 30, 4, 4, 2};
  A6 position_ki_Nm_per_rads{1200, 1600, 1000, 160, 160, 80};
  template <class V>
  void VisitFields(V& v) {
    v("reflected_inertia_kgm2", reflected_inertia_kgm2);
    v("joint_friction_Nm", joint_friction_Nm);
    v("joint_damping_Nms_per_rad", joint_damping_Nms_per_rad);
    v("position_kp_Nm_per_rad", position_kp_Nm_per_rad);
    v("position_kd_Nms_per_rad", position_kd_Nms_per_rad);
    v("position_ki_Nm_per_rads", position_ki_Nm_per_rads);
  }
  void Validate() const;
};

// The marker's spring joint (marker_spring).
struct MarkerParams {
  double spring_stiffness_N_per_m = 400.0;
  double spring_damping_Ns_per_m = 4.0;
  double dot_threshold_m = 0.001;   // compression at which a dot is recorded (m)
  template <class V>
  void VisitFields(V& v) {
    v("spring_stiffness_N_per_m", spring_stiffness_N_per_m);
    v("spring_damping_Ns_per_m", spring_damping_Ns_per_m);
    v("dot_threshold_m", dot_threshold_m);
  }
  void Validate() const;
};

struct DriveParams {
  WheelDriveParams wheels;
  ArmDriveParams arm;
  MarkerParams marker;
  template <class V>
  void VisitFields(V& v) {
    v("wheels", wheels);
    v("arm", arm);
    v("marker", marker);
  }
};

// Loads drives.yaml; throws common::ConfigError naming file and field.
DriveParams LoadDriveParams(const std::string& path);

// The shipped drives.yaml (common::DataPath).
std::string DefaultDrivesPath();

}  // namespace waco::sim
