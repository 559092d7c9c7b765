#include "waco/control/whole_body_controller.hpp"

#include "waco/common/data_path.hpp"
#include <stdexcept>

namespace waco::control {

void WholeBodyControllerParams::Validate() const {
  base.Validate();
  arm.Validate();
  for (double v : arm_reflected_inertia_kgm2) common::RequireNonNegative(v, "arm_reflected_inertia_kgm2");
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

std::string DefaultControlConfigPath() { return common::DataPath("stack/control/config/control.yaml"); }

WholeBodyController::WholeBodyController(const common::RobotModel& robot, const WholeBodyControllerParams& params)
    : dynamics_(robot, params.arm_reflected_inertia_kgm2),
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
  if (params_.arm_mode == ArmMode::kPosition) arm = ArmTorqueController::PositionCommand(arm.position_rad, arm.velocity_radps);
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
