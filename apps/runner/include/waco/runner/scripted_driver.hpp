#pragma once
// ScriptedDriver: a stand-in for the stack that plays a fixed list of steps
// (drive, turn, arc, stop, arm, touch, lds) through hal::RobotInterface only, so
// that the simulator's every sensor and actuator can be exercised before the
// autonomy stack exists. Base velocities go to the wheels through a two-wheel
// differential-drive model; arm targets are reached with a quintic profile in
// joint-position mode.

#include <string>
#include <vector>

#include "waco/common/base_geometry.hpp"
#include "waco/hal_iface/robot_interface.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/scenario.hpp"

namespace waco::runner {

struct DriverEvent {
  double t_s = 0.0;
  std::string what;
};

class ScriptedDriver final : public Component {
 public:
  ScriptedDriver(hal::RobotInterface& robot, const common::BaseGeometry& base, std::vector<DriverStep> steps);
  void Tick(double t_s) override;
  bool Done() const { return index_ >= steps_.size(); }
  const std::vector<DriverEvent>& events() const { return events_; }
  int hal_errors() const { return hal_errors_; }

 private:
  void StartStep(double t_s);
  hal::RobotInterface& robot_;
  common::BaseGeometry base_;
  std::vector<DriverStep> steps_;
  std::size_t index_ = 0;
  bool started_ = false;
  double step_t0_ = 0.0;
  double last_trigger_t_ = -1e9;
  int triggers_sent_ = 0;
  bool have_arm_ = false;
  hal::ArmVector q_meas_{}, q_from_{};
  hal::Readings readings_;
  std::vector<DriverEvent> events_;
  int hal_errors_ = 0;
};

}  // namespace waco::runner
