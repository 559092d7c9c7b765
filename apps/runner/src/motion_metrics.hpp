#pragma once
// MotionMetrics: what the stack cannot see about its own motion, from ground
// truth at every physics step: arm joint position and velocity limits, the base
// speed limit, and how long base and arm moved, alone and at the same time
// (results.json: `limits` and mpc.motion).
//
// Limits are counted against the limit itself, plus a tolerance for what the
// integrator cannot resolve (LimitTolerance): a joint's or the base's velocity
// changes in steps of (acceleration x physics time step), so a velocity held at
// its limit by a controller may read one such step above it. The ratios report
// the largest measured value over its limit, whatever the tolerance.

#include <array>
#include <limits>

#include <nlohmann/json.hpp>

#include "waco/common/robot_model.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

struct LimitTolerance {
  double joint_position_rad = 0.0;   // beyond the URDF's position limits
  double joint_velocity_radps = 0.0; // beyond each joint's URDF velocity limit
  double base_speed_mps = 0.0;       // beyond the base speed limit
  // One physics step of velocity change at the given accelerations (the arm
  // controller's reference slew limit, the base's acceleration limit); positions:
  // one step at the joint's velocity limit.
  static LimitTolerance FromIntegrator(double physics_dt_s, double joint_accel_radps2, double base_accel_mps2,
                                       double joint_velocity_max_radps);
};

class MotionMetrics final : public Component {
 public:
  // The arm's limits come from `robot` (chain arm_base -> ee); the base speed
  // limit is the stack's (base_speed_max_mps, horizontal speed of base_link).
  // `sim` must outlive this object. Tick it every physics step.
  MotionMetrics(const TruthView& sim, const common::RobotModel& robot, double base_speed_max_mps,
                const LimitTolerance& tolerance);
  void Tick(double t_s) override { Observe(sim_.Truth()); }
  // One physics step's truth (what Tick reads in lockstep; a hil run's ground
  // truth channel delivers every step's sample here).
  void Observe(const sim::GroundTruth& g);
  // mpc.motion: {joint_position_violations, joint_velocity_violations,
  // base_speed_violations, limit_violations, simultaneous_motion_s,
  // base_moving_s, arm_moving_s}
  nlohmann::json Summary() const;
  // results.json `limits`: joint_velocity_max_ratio, base_speed_max_ratio (largest
  // measured value over its limit), the joint and time of each, violations (steps
  // over a limit plus its tolerance), the tolerances and the limits.
  nlohmann::json LimitsSummary() const;
  // From robot time `t_s` on (a safe stop), for `window_s`: when base and arm
  // came to rest and their largest speeds once settled (StopSummary; null when
  // unset). The first call counts.
  void WatchStopFrom(double t_s, double window_s = std::numeric_limits<double>::infinity()) {
    if (stop_t_s_ >= 0) return;
    stop_t_s_ = last_moving_after_stop_s_ = last_base_moving_s_ = last_arm_moving_s_ = t_s;
    stop_window_s_ = window_s;
  }
  // {stop_t_s, at_rest_after_s, base_at_rest_after_s, arm_at_rest_after_s,
  // base_speed_max_after_settle_mps, arm_speed_max_after_settle_radps, settle_s, window_s, rest}
  nlohmann::json StopSummary() const;

 private:
  const TruthView& sim_;
  double base_speed_max_mps_;
  LimitTolerance tol_;
  std::array<double, 6> lower_{}, upper_{}, vmax_{};
  int position_violations_ = 0, velocity_violations_ = 0, base_speed_violations_ = 0;
  double joint_velocity_max_ratio_ = 0, base_speed_max_ratio_ = 0, joint_position_max_excess_rad_ = 0;
  int joint_velocity_max_joint_ = -1;
  double joint_velocity_max_t_s_ = -1, base_speed_max_t_s_ = -1;
  double simultaneous_s_ = 0, base_moving_s_ = 0, arm_moving_s_ = 0, last_t_ = -1;
  static constexpr double kStopSettleS = 0.5;   // braking from 0.5 m/s at the planner's deceleration
  double stop_t_s_ = -1, last_moving_after_stop_s_ = -1, speed_after_stop_max_ = 0;
  double stop_window_s_ = 0, last_base_moving_s_ = -1, last_arm_moving_s_ = -1, arm_rate_after_stop_max_ = 0;
};

}  // namespace waco::runner
