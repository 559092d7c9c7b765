#pragma once
// WholeBodyMotion: the whole-body MPC and the motion controller as one loop (paper
// Sec. III-D.2, III-E), run by the manager at the MPC rate (100 Hz). Two modes:
//
//   TrackBase  alpha = 0: the MPC follows a base plan (the navigator's
//              trajectory) with the arm in its default (stowed) posture;
//   Reach      alpha ramps to 1 over `alpha_transition_s`: the MPC tracks an
//              end-effector goal. The arm is shaped into the working posture
//              (x_d) `shape_arm_before_end_s` before the base plan ends, and
//              the switch starts `switch_before_end_s` before it ends, so that
//              base and arm move together and the switch starts from the
//              right joint-space branch (see mpc/approach.hpp).
//
// Inputs each cycle: the estimator's base state (building frame) and the arm's
// joint readings; output: hal::Commands (wheel velocities, arm torques). The
// reach is `kReached` once the end-effector error computed from the estimate
// and forward kinematics stays within tolerance for `settle_s`, `kStalled` when
// it stops improving outside tolerance (the manager then finishes by IK in
// joint-position mode, as the paper does).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/common/robot_model.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/mpc/mpc.hpp"

namespace waco::manager {

struct WholeBodyMotionParams {
  double mpc_period_s = 0.01;              // s; MPC solve period (the paper's 100 Hz); the controller runs at every Step
  double shape_arm_before_end_s = 3.0;     // s; the arm turns to the working posture this long before the plan ends
  double switch_before_end_s = -0.5;       // s; the switch to alpha = 1 starts this long before the plan ends
                                           //    (negative: after) ...
  double switch_position_tolerance_m = 0.02;   // m; ... once the base is this close to the plan's end ...
  double switch_yaw_tolerance_rad = 0.026;     // rad (1.5 deg); ... and this close in yaw ...
  double switch_timeout_s = 5.0;               // s; ... or this long after the plan's end
  double alpha_transition_s = 2.0;         // s; alpha ramps from its value to 1 over this
  double reached_position_m = 0.005;       // m; kReached: the end-effector error within this ...
  double reached_angle_rad = 0.00873;      // rad (0.5 deg); ... and this ...
  double settle_s = 0.5;                   // s; ... for this long
  // kStalled: the pose error (position + stall_angle_weight_m x angle) has not
  // improved by stall_improvement_m within stall_window_s.
  double stall_window_s = 5.0;             // s
  double stall_improvement_m = 0.0005;     // m
  double stall_angle_weight_m = 0.2;       // m/rad
  int max_solve_failures = 5;              // consecutive failed MPC solves: kFailed
  // s; a longer gap between two Steps (the station drove the arm in position
  // mode meanwhile) restarts the controller from the measurement and steps it
  // by mpc_period_s.
  double max_step_gap_s = 0.1;
  // rad; while the base plan drives, its clock slows when the base's yaw lags
  // the plan by more than plan_slow_yaw_rad and stops at plan_stop_yaw_rad.
  // Turns in place are not held (the MPC lags them by design).
  double plan_slow_yaw_rad = 0.05;
  double plan_stop_yaw_rad = 0.15;
  template <class V>
  void VisitFields(V& v) {
    v("mpc_period_s", mpc_period_s);
    v("shape_arm_before_end_s", shape_arm_before_end_s);
    v("switch_before_end_s", switch_before_end_s);
    v("switch_position_tolerance_m", switch_position_tolerance_m);
    v("switch_yaw_tolerance_rad", switch_yaw_tolerance_rad);
    v("switch_timeout_s", switch_timeout_s);
    v("alpha_transition_s", alpha_transition_s);
    v("reached_position_m", reached_position_m);
    v("reached_angle_rad", reached_angle_rad);
    v("settle_s", settle_s);
    v("stall_window_s", stall_window_s);
    v("stall_improvement_m", stall_improvement_m);
    v("stall_angle_weight_m", stall_angle_weight_m);
    v("max_solve_failures", max_solve_failures);
    v("max_step_gap_s", max_step_gap_s);
    v("plan_slow_yaw_rad", plan_slow_yaw_rad);
    v("plan_stop_yaw_rad", plan_stop_yaw_rad);
  }
  void Validate() const;
};

// The base as the estimator reports it, in the building frame.
struct BaseState {
  common::Rigidd T_building_base;
  Eigen::Vector3d v_building_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_building_radps = Eigen::Vector3d::Zero();
};

enum class MotionStatus { kIdle, kTracking, kReaching, kReached, kStalled, kFailed };
const char* ToString(MotionStatus s);

class WholeBodyMotion {
 public:
  WholeBodyMotion(const common::RobotModel& robot, const mpc::MpcParams& mpc,
                  const control::WholeBodyControllerParams& control, const WholeBodyMotionParams& params);

  // Follows a base plan (times on the robot clock) with the default posture.
  // A new plan starts with its clock on time (plan_delay_s() = 0).
  void TrackBase(std::vector<mpc::BasePlanSample> plan);
  // Brings the end effector to `ee_goal` (building frame), along `plan` when
  // given (its end should be the MPC's rest state for the goal), from now. The
  // plan is the one being tracked (extended): its clock keeps its delay.
  void Reach(const mpc::Pose& ee_goal, std::vector<mpc::BasePlanSample> plan, double t_s);
  void Idle();

  // One controller cycle at robot time t_s; the MPC solves when its period has
  // elapsed (in between, its plan with feedback gives the input). Returns the
  // commands to write.
  hal::Commands Step(double t_s, const BaseState& base, const hal::ArmJointState& arm);

  MotionStatus status() const { return status_; }
  const std::string& failure() const { return failure_; }
  // The end-effector error from the estimate (m, rad), updated by Step.
  double ee_error_m() const { return ee_error_m_; }
  double ee_error_rad() const { return ee_error_rad_; }
  // Per MPC solve: wall time, and the thread's CPU time (what the solver
  // computes; preemption on a loaded machine does not count).
  const std::vector<double>& solve_ms() const { return solve_ms_; }
  const std::vector<double>& solve_cpu_ms() const { return solve_cpu_ms_; }
  const std::vector<double>& controller_us() const { return controller_us_; }
  const mpc::WholeBodyMpc& mpc() const { return *mpc_; }
  const mpc::MpcParams& mpc_params() const { return mpc_params_; }
  // The motion controller (its arm loop's position reference: the tracking watch's input).
  const control::WholeBodyController& controller() const { return controller_; }
  double alpha(double t_s) const { return reference_.alpha.At(t_s); }
  // How far the base plan's clock is behind the robot clock (s): the plan is
  // read at t - plan_delay_s(). Add it to the plan's times (its end).
  double plan_delay_s() const { return reference_.base_plan_delay_s; }

 private:
  // The parts of Step, in order.
  double StepPeriod(double t_s);   // dt of this Step; a long gap restarts the controller
  void AdvancePlanClock(double t_s, double dt, const mpc::StateVector& x);   // the yaw-lag hold
  void ScheduleReach(double t_s, const mpc::StateVector& x);   // shape the arm, then switch alpha
  bool SolveIfDue(double t_s, const mpc::StateVector& x);      // false: too many failed solves (kFailed)
  hal::Commands Control(const mpc::InputVector& u, const BaseState& base, const hal::ArmJointState& arm, double dt);
  void UpdateReachStatus(double t_s, const mpc::StateVector& x);   // kReaching | kReached | kStalled

  mpc::MpcParams mpc_params_;
  WholeBodyMotionParams params_;
  std::unique_ptr<mpc::WholeBodyMpc> mpc_;
  control::WholeBodyController controller_;
  common::Rigidd T_base_armbase_;
  mpc::Reference reference_;
  MotionStatus status_ = MotionStatus::kIdle;
  std::string failure_;
  bool switched_ = false, shaped_ = false;
  double t_last_ = -1.0, t_last_solve_ = -1e300;
  double ee_error_m_ = 0.0, ee_error_rad_ = 0.0;
  double t_within_ = -1.0;
  double t_best_ = 0.0, best_error_m_ = 1e300;
  int solve_failures_ = 0;
  std::vector<double> solve_ms_, solve_cpu_ms_, controller_us_;
};

}  // namespace waco::manager
