#include "mission_stack.hpp"

#include <algorithm>

#include "mission_tasks.hpp"
#include "support/truth_estimate.hpp"
#include "waco/common/profile.hpp"
#include "waco/common/config.hpp"
#include "waco/fine_localization/calibration.hpp"

namespace waco::runner {

ManagerComponent::ManagerComponent(manager::Manager& m, std::vector<OperatorCommand> commands)
    : m_(m), commands_(std::move(commands)) {
  std::stable_sort(commands_.begin(), commands_.end(),
                   [](const OperatorCommand& a, const OperatorCommand& b) { return a.t_s < b.t_s; });
}

void ManagerComponent::Tick(double t) {
  while (next_ < commands_.size() && commands_[next_].t_s <= t + 1e-9) {
    switch (*commands_[next_++].command) {   // validated: always set
      case OperatorCommandType::kPause: m_.Pause(t); break;
      case OperatorCommandType::kResume: m_.Resume(t); break;
      case OperatorCommandType::kSkip: m_.Skip(t); break;
      case OperatorCommandType::kAbort: m_.Abort(t); break;
      case OperatorCommandType::kEstop: m_.EmergencyStop(t); break;
    }
  }
  m_.Tick(t);
}

MissionStack::MissionStack(const Scenario& s, const World& world, hal::Multiplexer& mux,
                           const hal::HardwareInfo& info, const sim::SimRobot* sim, const Resume* resume)
    : tasks(MakeTaskInterface(s.stack_model)) {
  static const common::profile::Section kSetup("run.stack_setup");
  common::profile::Scope setup(kSetup);
  if (s.stack.localization == LocalizationSource::kEstimator) {
    estimator = std::make_unique<EstimatorComponent>(mux.NewClient("estimator"),
                                                     MakeEstimatorNode(s, world.robot, info.wheel_encoder_ticks_per_rev));
    const estimation::EstimatorNode* n = &estimator->node();
    source = [n](double t) { return n->Estimate(t); };
  } else {
    if (!sim) throw common::ConfigError(s.file + ": stack.localization: truth needs the in-process simulator (--robot sim)");
    source = test::GroundTruthEstimate(*sim);
  }
  // The station work reads only at stations and uses arm states and laser
  // distances: it takes nothing else (no sweeps held through a drive).
  hal::RobotInterface& station = mux.NewClient("station", hal::Streams::kArm | hal::Streams::kLaserDistance);
  manager = std::make_unique<manager::Manager>(mux.NewClient("manager"), station, world.robot,
                                               &s.stack_model, s.stack.mpc, s.stack.control, s.stack.manager, source);
  if (!s.stack.calibration_file.empty())
    manager->SetHeadCalibration(fine_localization::LoadHeadCalibration(s.stack.calibration_file));
  rejected = AssembleMission(s, *world.as_built, tasks, *manager, resume);
  component = std::make_unique<ManagerComponent>(*manager, s.mission.operator_commands);
}

}  // namespace waco::runner
