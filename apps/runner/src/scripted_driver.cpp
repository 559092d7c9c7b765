#include "waco/runner/scripted_driver.hpp"

#include <cmath>
#include <sstream>

namespace waco::runner {

ScriptedDriver::ScriptedDriver(hal::RobotInterface& robot, const common::BaseGeometry& base,
                               std::vector<DriverStep> steps)
    : robot_(robot), base_(base), steps_(std::move(steps)) {}

void ScriptedDriver::StartStep(double t_s) {
  started_ = true;
  step_t0_ = t_s;
  triggers_sent_ = 0;
  last_trigger_t_ = -1e9;
  q_from_ = q_meas_;
  std::ostringstream msg;
  msg << "driver step " << index_ << ": " << steps_[index_].action;
  events_.push_back({t_s, msg.str()});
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
  if (s.action == "drive") {
    v = s.v_mps;
  } else if (s.action == "turn") {
    w = s.omega_radps;
  } else if (s.action == "arc") {
    v = s.v_mps;
    w = s.omega_radps;
  } else if (s.action == "arm") {
    const double u = std::clamp(elapsed / s.duration_s, 0.0, 1.0);
    const double p = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));          // quintic, zero vel/acc at ends
    const double dp = 30.0 * u * u * (1.0 - u) * (1.0 - u) / s.duration_s;
    hal::ArmCommand arm;
    arm.mode = hal::ArmMode::kJointPosition;
    for (int j = 0; j < hal::kNumArmJoints; ++j) {
      arm.position_rad[j] = q_from_[j] + p * (s.q_rad[j] - q_from_[j]);
      arm.velocity_radps[j] = dp * (s.q_rad[j] - q_from_[j]);
    }
    cmd.arm = arm;
  } else if (s.action == "touch" || s.action == "lds") {
    if (t - last_trigger_t_ >= 1.0 / s.trigger_hz - 1e-9 && (s.action == "touch" || triggers_sent_ < s.count)) {
      cmd.trigger_laser_distance = true;
      last_trigger_t_ = t;
      ++triggers_sent_;
    }
    if (s.action == "touch") {
      v = s.v_mps;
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
      if (finished) v = 0.0;
    } else {
      finished = triggers_sent_ >= s.count && elapsed >= s.count / s.trigger_hz + 0.1;
    }
  }
  if (s.action != "touch" && s.action != "lds") finished = elapsed >= s.duration_s - 1e-9;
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
