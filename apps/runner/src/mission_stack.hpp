#pragma once
// The stack of a mission (private to the runner), as a twin run and a replay of
// its log both build it: the base estimate (the estimator node on its own
// client of the robot's multiplexer, or ground truth), the manager on the
// "manager" and "station" clients with the head calibration, the task
// interface, the scenario's tasks assembled, and the manager's component with
// the scenario's scripted operator commands. Clients are taken in the same
// order every time (estimator, manager, station), so a replay sees the robot as
// the run did. Pinned: the manager and its component refer to each other and
// to the task interface.

#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "waco/hal_iface/multiplexer.hpp"
#include "waco/manager/manager.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/stack_components.hpp"
#include "waco/runner/task_journal.hpp"
#include "waco/runner/world.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/task_interface/tasks.hpp"

namespace waco::runner {

// The manager, with the scenario's scripted operator commands applied at the
// first tick at or after their time.
class ManagerComponent final : public Component {
 public:
  ManagerComponent(manager::Manager& m, std::vector<OperatorCommand> commands);
  void Tick(double t) override;

 private:
  manager::Manager& m_;
  std::vector<OperatorCommand> commands_;
  std::size_t next_ = 0;
};

struct MissionStack {
  // `sim`: the in-process simulator, needed only for stack.localization: truth
  // (null otherwise; a ConfigError names the scenario when truth is asked for
  // without it). `resume`: a resumed run's journal, or null.
  MissionStack(const Scenario& s, const World& world, hal::Multiplexer& mux, const hal::HardwareInfo& info,
               const sim::SimRobot* sim, const Resume* resume);
  MissionStack(const MissionStack&) = delete;
  MissionStack& operator=(const MissionStack&) = delete;

  std::unique_ptr<EstimatorComponent> estimator;   // null with stack.localization: truth
  manager::EstimateSource source;                   // what the manager is given as its base estimate
  std::unique_ptr<manager::Manager> manager;
  task_interface::TaskInterface tasks;
  nlohmann::json rejected;                          // building tasks the task interface refused
  std::unique_ptr<ManagerComponent> component;
};

}  // namespace waco::runner
