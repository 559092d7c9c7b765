#include "waco/runner/scripted_driver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>


namespace waco::runner {

namespace {

// Steps that last duration_s (touch and lds end on their own condition).
bool Timed(DriverAction a) { return a != DriverAction::kTouch && a != DriverAction::kLds; }

}  // namespace


void RequireDriverActions(const YAML::Node& steps, const common::ConfigContext& ctx) {
  if (!steps || !steps.IsSequence()) return;   // absent, or the reader names what is wrong with it
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (steps[i].IsMap() && !steps[i]["action"])
      common::ThrowConfigError(ctx.Index(i), steps[i],
                               "a step needs an action, one of: " + common::EnumChoices<DriverAction>());
}

void DriverStep::Validate() const {
  common::RequireNonNegative(duration_s, "duration_s");
  if (Timed(action) && !(duration_s > 0))
    throw std::invalid_argument(std::string("duration_s must be positive for action '") + ToString(action) + "'");
  if (action == DriverAction::kArm && q_rad.size() != 6)
    throw std::invalid_argument("q_rad (or q_deg) needs 6 joint angles for action 'arm', got " +
                                std::to_string(q_rad.size()));
  if (action == DriverAction::kTouch) {
    common::RequirePositive(v_mps, "v_mps");
    common::RequirePositive(stop_range_m, "stop_range_m");
    common::RequirePositive(timeout_s, "timeout_s");
  }
  if (action == DriverAction::kTouch || action == DriverAction::kLds) common::RequirePositive(trigger_hz, "trigger_hz");
  if (action == DriverAction::kLds && count < 1) throw std::invalid_argument("count must be at least 1");
}

ScriptedDriver::ScriptedDriver(hal::RobotInterface& robot, const common::BaseGeometry& base,
                               std::vector<DriverStep> steps)
    : robot_(robot), info_(robot.Info()), base_(base), steps_(std::move(steps)) {}

void ScriptedDriver::StartStep(double t_s) {
  started_ = true;
  step_t0_ = t_s;
  triggers_sent_ = 0;
  last_trigger_t_ = -1e9;
  q_from_ = q_meas_;
  std::ostringstream msg;
  msg << "driver step " << index_ << ": " << ToString(steps_[index_].action);
  events_.push_back({t_s, msg.str()});
}

hal::ArmCommand ScriptedDriver::ArmTowards(const DriverStep& s, double elapsed) const {
  const double u = std::clamp(elapsed / s.duration_s, 0.0, 1.0);
  const double p = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));          // quintic, zero vel/acc at ends
  const double dp = 30.0 * u * u * (1.0 - u) * (1.0 - u) / s.duration_s;
  hal::ArmCommand arm;
  arm.mode = hal::ArmMode::kJointPosition;
  // The feed-forward within the joint's speed limit (the arm refuses more; its
  // firmware clamps its reference's speed to the limit anyway).
  const hal::ArmVector& vmax = info_.arm_velocity_limit_radps;
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    arm.position_rad[j] = q_from_[j] + p * (s.q_rad[j] - q_from_[j]);
    arm.velocity_radps[j] = std::clamp(dp * (s.q_rad[j] - q_from_[j]), -vmax[j], vmax[j]);
  }
  return arm;
}

bool ScriptedDriver::LaserStep(const DriverStep& s, double t, double elapsed, hal::Commands& cmd, double& v) {
  const bool touch = s.action == DriverAction::kTouch;
  if (t - last_trigger_t_ >= 1.0 / s.trigger_hz - 1e-9 && (touch || triggers_sent_ < s.count)) {
    std::uint32_t id = 0;
    if (robot_.TriggerLaserDistance(id) != hal::Status::kOk) ++hal_errors_;
    last_trigger_t_ = t;
    ++triggers_sent_;
  }
  if (!touch) return triggers_sent_ >= s.count && elapsed >= s.count / s.trigger_hz + 0.1;
  v = s.v_mps;
  bool finished = false;
  for (const auto& r : readings_.laser_distances)
    if (r.range_m[0] && *r.range_m[0] <= s.stop_range_m) {
      finished = true;
      std::ostringstream msg;
      msg << "touch: lds_0 reads " << *r.range_m[0] << " m, stopping";
      events_.push_back({t, msg.str()});
    }
  if (!finished && elapsed >= s.timeout_s) {
    finished = true;
    events_.push_back({t, "touch: timeout before lds_0 reached the stop range"});
  }
  return finished;
}

void ScriptedDriver::Tick(double t) {
  if (robot_.Read(readings_) != hal::Status::kOk) ++hal_errors_;
  if (readings_.arm) {
    q_meas_ = readings_.arm->position_rad;
    have_arm_ = true;
  }
  hal::Commands cmd;
  if (Done()) {
    cmd.wheels = hal::WheelVelocityCommand{};
    if (robot_.Write(cmd) != hal::Status::kOk) ++hal_errors_;
    return;
  }
  if (!started_) {
    if (!have_arm_) return;   // wait for the first arm state so that arm moves start where the arm is
    StartStep(t);
  }
  const DriverStep& s = steps_[index_];
  const double elapsed = t - step_t0_;
  double v = 0.0, w = 0.0;
  bool finished = false;
  switch (s.action) {
    case DriverAction::kDrive: v = s.v_mps; break;
    case DriverAction::kTurn: w = s.omega_radps; break;
    case DriverAction::kArc:
      v = s.v_mps;
      w = s.omega_radps;
      break;
    case DriverAction::kStop: break;
    case DriverAction::kArm: cmd.arm = ArmTowards(s, elapsed); break;
    case DriverAction::kTouch:
    case DriverAction::kLds: finished = LaserStep(s, t, elapsed, cmd, v); break;
  }
  if (Timed(s.action)) finished = elapsed >= s.duration_s - 1e-9;
  if (finished) v = w = 0.0;
  const auto wheels = base_.WheelVelocities(v, w);
  cmd.wheels = hal::WheelVelocityCommand{wheels};
  if (robot_.Write(cmd) != hal::Status::kOk) ++hal_errors_;
  if (finished) {
    ++index_;
    started_ = false;
    if (!Done()) StartStep(t);
  }
}

}  // namespace waco::runner
