#pragma once
// WholeBodyController: the motion controller between the MPC and the hal (paper
// Sec. III-E). Input: the MPC's input u = (v_b, dtheta_b, dq0..dq5) and the
// measured base velocities (estimator) and arm state; output: one hal::Commands
// with wheel velocity set-points and an arm torque command (or, in position
// mode, a joint-position command).

#include <array>
#include <string>
#include <utility>

#include "waco/common/robot_model.hpp"
#include "waco/control/arm_controller.hpp"
#include "waco/control/base_controller.hpp"

namespace waco::control {

// How the arm is commanded: joint torques from the inverse dynamics and feedback
// (kTorque), or the MPC's joint velocities integrated and sent as joint positions
// to the arm's own position controller (kPosition).
enum class ArmMode { kTorque, kPosition };
constexpr std::array<std::pair<ArmMode, const char*>, 2> EnumValues(ArmMode) {
  return {{{ArmMode::kTorque, "torque"}, {ArmMode::kPosition, "position"}}};
}

struct WholeBodyControllerParams {
  BaseControllerParams base;
  ArmControllerParams arm;
  ArmMode arm_mode = ArmMode::kTorque;
  // The stack's model of the Jaco2's reflected rotor inertias, j1..j6 (kg m^2),
  // used by the inverse dynamics (Kinova K-75 / K-58 actuators).
  std::array<double, 6> arm_reflected_inertia_kgm2{0.08, 0.08, 0.08, 0.02, 0.02, 0.02};
  template <class V>
  void VisitFields(V& v) {
    v("base", base);
    v("arm", arm);
    v("arm_mode", arm_mode);
    v("arm_reflected_inertia_kgm2", arm_reflected_inertia_kgm2);
  }
  void Validate() const;
};

// Reads a `control:` mapping's contents; throws common::ConfigError.
WholeBodyControllerParams LoadControlParams(const YAML::Node& node, const common::ConfigContext& ctx);
// Reads the `control:` key of a YAML file; the shipped one is DefaultControlConfigPath().
WholeBodyControllerParams LoadControlParamsFile(const std::string& path);
std::string DefaultControlConfigPath();

struct WholeBodyReference {
  BaseVelocity base;
  hal::ArmVector dq_radps{};
};

struct WholeBodyMeasurement {
  BaseVelocity base;                 // from the estimator
  hal::ArmJointState arm;            // from the hal
  BaseMotion arm_base;               // gravity (and motion) in arm_base coordinates
};

class WholeBodyController {
 public:
  WholeBodyController(const common::RobotModel& robot, const WholeBodyControllerParams& params);

  hal::Commands Step(const WholeBodyReference& reference, const WholeBodyMeasurement& measured, double dt_s);
  // Final positioning / HAL: base at rest, arm in joint-position mode at q.
  hal::Commands HoldPosition(const hal::ArmVector& q_rad);
  void Reset();

  const ArmDynamics& dynamics() const { return dynamics_; }
  const BaseVelocityController& base() const { return base_; }
  const ArmTorqueController& arm() const { return arm_; }

 private:
  ArmDynamics dynamics_;
  WholeBodyControllerParams params_;
  BaseVelocityController base_;
  ArmTorqueController arm_;
};

}  // namespace waco::control
