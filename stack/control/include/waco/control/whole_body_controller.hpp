#pragma once
// WholeBodyController: the motion controller between the MPC and the hal (paper
// Sec. III-E). Input: the MPC's input u = (v_b, dtheta_b, dq0..dq5) and the
// measured base velocities (estimator) and arm state; output: one hal::Commands
// with wheel velocity set-points and an arm torque command (or, in position
// mode, a joint-position command).

#include <string>

#include "waco/common/drives.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/control/arm_controller.hpp"
#include "waco/control/base_controller.hpp"

namespace waco::control {

struct WholeBodyControllerParams {
  BaseControllerParams base;
  ArmControllerParams arm;
  std::string arm_mode = "torque";   // torque | position (MPC velocities integrated, sent as positions)
  template <class V>
  void VisitFields(V& v) {
    v("base", base);
    v("arm", arm);
    v("arm_mode", arm_mode);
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
  WholeBodyController(const common::RobotModel& robot, const common::DriveParams& drives,
                      const WholeBodyControllerParams& params);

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
