#pragma once
// ScriptedDriver: a stand-in for the stack that plays a fixed list of steps
// (drive, turn, arc, stop, arm, touch, lds) through hal::RobotInterface only, so
// that the simulator's every sensor and actuator can be exercised before the
// autonomy stack exists. Base velocities go to the wheels through a two-wheel
// differential-drive model; arm targets are reached with a quintic profile in
// joint-position mode.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "waco/common/base_geometry.hpp"
#include "waco/common/config.hpp"
#include "waco/hal_iface/robot_interface.hpp"
#include "waco/runner/lockstep.hpp"

namespace waco::runner {

// What a step does.
//   drive  v_mps for duration_s           turn   omega_radps for duration_s
//   arc    v_mps and omega_radps          stop   duration_s
//   arm    joint target q_rad reached in duration_s (smooth profile, position mode)
//   touch  drive forward at v_mps while triggering the laser head at trigger_hz,
//          stop when lds_0 reads stop_range_m or less (or after timeout_s)
//   lds    trigger the laser head `count` times at trigger_hz, standing still
enum class DriverAction { kDrive, kTurn, kArc, kStop, kArm, kTouch, kLds };
constexpr std::array<std::pair<DriverAction, const char*>, 7> EnumValues(DriverAction) {
  return {{{DriverAction::kDrive, "drive"},
           {DriverAction::kTurn, "turn"},
           {DriverAction::kArc, "arc"},
           {DriverAction::kStop, "stop"},
           {DriverAction::kArm, "arm"},
           {DriverAction::kTouch, "touch"},
           {DriverAction::kLds, "lds"}}};
}
inline const char* ToString(DriverAction action) { return common::EnumName(action); }
// Throws std::invalid_argument naming the value and the allowed names.
inline DriverAction ParseDriverAction(const std::string& name) {
  return common::ParseEnum<DriverAction>(name, "action");
}
// `action` has no default: throws a common::ConfigError at the first step of a
// `driver:` list (`steps`, at `ctx`) that gives none.
void RequireDriverActions(const YAML::Node& steps, const common::ConfigContext& ctx);

// One step of the scripted driver (scenario `driver:` list; `action` is required).
struct DriverStep {
  DriverAction action = DriverAction::kStop;
  double duration_s = 0.0;         // s; > 0 for drive, turn, arc, stop, arm
  double v_mps = 0.0;              // m/s; base forward speed (drive, arc, touch)
  double omega_radps = 0.0;        // rad/s; base yaw rate (turn, arc)
  std::vector<double> q_rad;       // rad; arm joint target, 6 values (arm)
  double stop_range_m = 0.065;     // m; touch ends when lds_0 reads this or less
  double timeout_s = 30.0;         // s; touch ends after this at the latest
  double trigger_hz = 10.0;        // Hz; laser head trigger rate (touch, lds)
  int count = 1;                   // laser head triggers (lds)
  template <class V>
  void VisitFields(V& v) {
    v("action", action);
    v("duration_s", duration_s);
    v("v_mps", v_mps);
    v("omega_radps", omega_radps);
    v("q_rad", q_rad);
    v("stop_range_m", stop_range_m);
    v("timeout_s", timeout_s);
    v("trigger_hz", trigger_hz);
    v("count", count);
  }
  void Validate() const;
};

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
  // The arm's joint-position command `elapsed` s into an arm step.
  hal::ArmCommand ArmTowards(const DriverStep& step, double elapsed_s) const;
  // A touch or lds step: triggers the laser head when due (and sets a touch's
  // forward speed `v_mps`); returns whether the step is over.
  bool LaserStep(const DriverStep& step, double t_s, double elapsed_s, hal::Commands& cmd, double& v_mps);
  hal::RobotInterface& robot_;
  hal::HardwareInfo info_;   // the robot's limits, read once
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
