#include "waco/control/whole_body_controller.hpp"

#include <stdexcept>

namespace waco::control {

void WholeBodyControllerParams::Validate() const {
  base.Validate();
  arm.Validate();
  if (arm_mode != "torque" && arm_mode != "position")
    throw std::invalid_argument("arm_mode = '" + arm_mode + "': must be 'torque' or 'position'");
}

WholeBodyControllerParams LoadControlParams(const YAML::Node& node, const common::ConfigContext& ctx) {
  WholeBodyControllerParams p;
  common::LoadParams(node, ctx, p);
  return p;
}

WholeBodyControllerParams LoadControlParamsFile(const std::string& path) {
  const common::YamlSection sec = common::LoadYamlSection(path, "control");
  return LoadControlParams(sec.node, sec.ctx);
}

std::string DefaultControlConfigPath() { return std::string(WACO_SOURCE_DIR) + "/stack/control/config/control.yaml"; }

WholeBodyController::WholeBodyController(const common::RobotModel& robot, const common::DriveParams& drives,
                                         const WholeBodyControllerParams& params)
    : dynamics_(robot, drives.arm),
      params_(params),
      base_(common::BaseGeometryFromModel(robot), params.base),
      arm_(dynamics_, params.arm) {
  params_.Validate();
}

void WholeBodyController::Reset() {
  base_.Reset();
  arm_.Restart();
}

hal::Commands WholeBodyController::Step(const WholeBodyReference& ref, const WholeBodyMeasurement& m, double dt) {
  hal::Commands c;
  c.wheels = base_.Step(ref.base, m.base, dt);
  hal::ArmCommand arm = arm_.Step(m.arm, ref.dq_radps, dt, m.arm_base);
  if (params_.arm_mode == "position") arm = ArmTorqueController::PositionCommand(arm.position_rad, arm.velocity_radps);
  c.arm = arm;
  return c;
}

hal::Commands WholeBodyController::HoldPosition(const hal::ArmVector& q) {
  base_.Reset();
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{};
  c.arm = ArmTorqueController::PositionCommand(q);
  arm_.Reset(q);
  return c;
}

}  // namespace waco::control
