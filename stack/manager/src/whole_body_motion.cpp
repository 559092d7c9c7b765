#include "waco/manager/whole_body_motion.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "waco/common/cpu_time.hpp"
#include "waco/common/config.hpp"
#include "waco/common/profile.hpp"

namespace waco::manager {

namespace {
constexpr double kDrivingEpsilon_m = 1e-5;   // plan displacement per step that counts as driving
}  // namespace

void WholeBodyMotionParams::Validate() const {
  if (shape_arm_before_end_s < 0.0) throw std::invalid_argument("shape_arm_before_end_s must be >= 0");
  common::RequireInRange(switch_before_end_s, -10.0, 10.0, "switch_before_end_s");
  common::RequirePositive(switch_position_tolerance_m, "switch_position_tolerance_m");
  common::RequirePositive(switch_yaw_tolerance_rad, "switch_yaw_tolerance_rad");
  common::RequirePositive(switch_timeout_s, "switch_timeout_s");
  common::RequirePositive(mpc_period_s, "mpc_period_s");
  common::RequirePositive(alpha_transition_s, "alpha_transition_s");
  common::RequirePositive(reached_position_m, "reached_position_m");
  common::RequirePositive(reached_angle_rad, "reached_angle_rad");
  if (settle_s < 0.0) throw std::invalid_argument("settle_s must be >= 0");
  common::RequirePositive(stall_window_s, "stall_window_s");
  common::RequirePositive(stall_improvement_m, "stall_improvement_m");
  if (stall_angle_weight_m < 0.0) throw std::invalid_argument("stall_angle_weight_m must be >= 0");
  if (max_solve_failures < 1) throw std::invalid_argument("max_solve_failures must be >= 1");
  common::RequirePositive(plan_slow_yaw_rad, "plan_slow_yaw_rad");
  if (!(plan_stop_yaw_rad > plan_slow_yaw_rad))
    throw std::invalid_argument("plan_stop_yaw_rad must exceed plan_slow_yaw_rad");
  if (!(max_step_gap_s > mpc_period_s))
    throw std::invalid_argument("max_step_gap_s = " + std::to_string(max_step_gap_s) +
                                " must exceed mpc_period_s (every step would restart the controller)");
}

const char* ToString(MotionStatus s) {
  switch (s) {
    case MotionStatus::kIdle: return "idle";
    case MotionStatus::kTracking: return "tracking";
    case MotionStatus::kReaching: return "reaching";
    case MotionStatus::kReached: return "reached";
    case MotionStatus::kStalled: return "stalled";
    case MotionStatus::kFailed: return "failed";
  }
  return "?";
}

WholeBodyMotion::WholeBodyMotion(const common::RobotModel& robot,
                                 const mpc::MpcParams& mpc, const control::WholeBodyControllerParams& control,
                                 const WholeBodyMotionParams& params)
    : mpc_params_(mpc),
      params_(params),
      mpc_(std::make_unique<mpc::WholeBodyMpc>(robot, mpc)),
      controller_(robot, control),
      T_base_armbase_(robot.FixedTransform("base_link", "arm_base")) {
  params_.Validate();
}

void WholeBodyMotion::TrackBase(std::vector<mpc::BasePlanSample> plan) {
  reference_ = mpc::Reference{};
  reference_.base_plan = std::move(plan);
  reference_.alpha = mpc::AlphaSchedule::Constant(0.0);
  status_ = MotionStatus::kTracking;
  switched_ = shaped_ = true;   // nothing to switch
  failure_.clear();
}

void WholeBodyMotion::Reach(const mpc::Pose& ee_goal, std::vector<mpc::BasePlanSample> plan, double t_s) {
  const double alpha_now = reference_.alpha.At(t_s);
  if (plan.empty()) reference_.base_plan_delay_s = 0.0;
  reference_.base_plan = std::move(plan);
  reference_.ee_goal = ee_goal;
  reference_.alpha = mpc::AlphaSchedule::Constant(alpha_now);
  reference_.plan_joints.reset();
  switched_ = shaped_ = false;
  status_ = MotionStatus::kReaching;
  failure_.clear();
  t_within_ = -1.0;
  best_error_m_ = 1e300;
  t_best_ = t_s;
}

void WholeBodyMotion::Idle() {
  reference_ = mpc::Reference{};
  status_ = MotionStatus::kIdle;
  mpc_->Reset();
  controller_.Reset();
}

hal::Commands WholeBodyMotion::Step(double t_s, const BaseState& base, const hal::ArmJointState& arm) {
  const double dt = StepPeriod(t_s);
  hal::Commands hold;
  hold.wheels = hal::WheelVelocityCommand{};
  if (status_ == MotionStatus::kIdle || status_ == MotionStatus::kFailed) return hold;

  mpc::JointVector q;
  for (int j = 0; j < mpc::kNq; ++j) q[j] = arm.position_rad[j];
  mpc::StateVector x = mpc::PlanarStateFromPose(base.T_building_base, q, &reference_.T_planar_base);
  if (!x.allFinite()) {
    status_ = MotionStatus::kFailed;
    failure_ = "non-finite state from the estimator or the arm readings";
    return hold;
  }
  AdvancePlanClock(t_s, dt, x);
  if (status_ == MotionStatus::kReaching || status_ == MotionStatus::kReached || status_ == MotionStatus::kStalled)
    ScheduleReach(t_s, x);
  if (!SolveIfDue(t_s, x)) return hold;
  const mpc::InputVector u = mpc_->InputAt(t_s, x);
  hal::Commands cmd = Control(u, base, arm, dt);
  if (reference_.ee_goal) UpdateReachStatus(t_s, x);
  return cmd;
}

double WholeBodyMotion::StepPeriod(double t_s) {
  double dt = params_.mpc_period_s;
  if (t_last_ >= 0.0 && t_s - t_last_ <= params_.max_step_gap_s)
    dt = std::max(1e-4, t_s - t_last_);
  else if (t_last_ >= 0.0)
    controller_.Reset();
  t_last_ = t_s;
  return dt;
}

void WholeBodyMotion::AdvancePlanClock(double t_s, double dt, const mpc::StateVector& x) {
  // The plan's clock: held back while the plan drives but the base's yaw still
  // lags it (a turn in place that ends late).
  if (reference_.base_plan.empty()) return;
  const double t_plan = t_s - reference_.base_plan_delay_s;
  const Eigen::Vector3d now = mpc::InterpolateBasePlan(reference_.base_plan, t_plan);
  const Eigen::Vector3d next = mpc::InterpolateBasePlan(reference_.base_plan, t_plan + dt);
  const bool driving = (next.head<2>() - now.head<2>()).norm() > kDrivingEpsilon_m;
  const double lag = std::abs(common::WrapAngle(x[mpc::kItheta] - now.z()));
  const double rate =
      std::clamp((params_.plan_stop_yaw_rad - lag) / (params_.plan_stop_yaw_rad - params_.plan_slow_yaw_rad), 0.0, 1.0);
  if (driving) reference_.base_plan_delay_s += dt * (1.0 - rate);
}

void WholeBodyMotion::ScheduleReach(double t_s, const mpc::StateVector& x) {
  // The schedule of a reach: shape the arm, then switch to end-effector tracking.
  const double t_end =
      reference_.base_plan.empty() ? t_s : reference_.base_plan.back().t_s + reference_.base_plan_delay_s;
  if (!shaped_ && t_s >= t_end - params_.shape_arm_before_end_s) {
    reference_.plan_joints = mpc_params_.posture_joints_rad;
    shaped_ = true;
  }
  bool arrived = reference_.base_plan.empty();
  if (!arrived) {
    const auto& e = reference_.base_plan.back();
    arrived = std::hypot(x[mpc::kIx] - e.x_m, x[mpc::kIy] - e.y_m) <= params_.switch_position_tolerance_m &&
              std::abs(common::WrapAngle(x[mpc::kItheta] - e.yaw_rad)) <= params_.switch_yaw_tolerance_rad;
  }
  // Without a base plan there is nothing to wait for: switch at once (with
  // t_end = now, a negative switch_before_end_s would never be reached).
  if (!switched_ && (reference_.base_plan.empty() || (t_s >= t_end - params_.switch_before_end_s &&
                                                      (arrived || t_s >= t_end + params_.switch_timeout_s)))) {
    reference_.alpha.SwitchTo(t_s, 1.0, params_.alpha_transition_s);
    switched_ = true;
  }
}

namespace {
const common::profile::Section kMpcSolve("mpc.solve");
const common::profile::Section kController("control.whole_body");
}  // namespace

bool WholeBodyMotion::SolveIfDue(double t_s, const mpc::StateVector& x) {
  if (!(t_s - t_last_solve_ >= params_.mpc_period_s - 1e-9 || !mpc_->has_solution())) return true;
  t_last_solve_ = t_s;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = common::ThreadCpuMs();
  const mpc::SolveInfo info = [&] {
    common::profile::Scope solve(kMpcSolve);
    return mpc_->Solve(t_s, x, reference_);
  }();
  solve_cpu_ms_.push_back(common::ThreadCpuMs() - cpu0);
  const auto t1 = std::chrono::steady_clock::now();
  solve_ms_.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  if (info.status != mpc::SolverStatus::kInvalidInput && info.status != mpc::SolverStatus::kNumericalFailure) {
    solve_failures_ = 0;
    return true;
  }
  if (++solve_failures_ < params_.max_solve_failures) return true;
  status_ = MotionStatus::kFailed;
  failure_ = std::string("MPC solve failed: ") + mpc::ToString(info.status);
  return false;
}

hal::Commands WholeBodyMotion::Control(const mpc::InputVector& u, const BaseState& base,
                                       const hal::ArmJointState& arm, double dt) {
  control::WholeBodyReference cref;
  cref.base = {u[mpc::kIv], u[mpc::kIomega]};
  for (int j = 0; j < mpc::kNq; ++j) cref.dq_radps[j] = u[mpc::kIdq + j];
  control::WholeBodyMeasurement m;
  m.base = control::MeasuredBaseVelocity(base.T_building_base.R, base.v_building_mps, base.omega_building_radps);
  m.arm = arm;
  m.arm_base = control::BaseMotion::Tilted(base.T_building_base.R * T_base_armbase_.R);
  const auto t2 = std::chrono::steady_clock::now();
  hal::Commands cmd = [&] {
    common::profile::Scope control(kController);
    return controller_.Step(cref, m, dt);
  }();
  controller_us_.push_back(
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t2).count());
  return cmd;
}

void WholeBodyMotion::UpdateReachStatus(double t_s, const mpc::StateVector& x) {
  const mpc::Pose at = mpc_->model().EePose(x, reference_.T_planar_base);
  ee_error_m_ = (at.p - reference_.ee_goal->p).norm();
  ee_error_rad_ = at.q.angularDistance(reference_.ee_goal->q);
  const bool full = switched_ && reference_.alpha.At(t_s) > 0.999;
  if (!full) {
    t_best_ = t_s;
    return;
  }
  const bool within = ee_error_m_ <= params_.reached_position_m && ee_error_rad_ <= params_.reached_angle_rad;
  if (within) {
    if (t_within_ < 0.0) t_within_ = t_s;
  } else {
    t_within_ = -1.0;
  }
  const double pose_error = ee_error_m_ + params_.stall_angle_weight_m * ee_error_rad_;
  if (pose_error < best_error_m_ - params_.stall_improvement_m) {
    best_error_m_ = pose_error;
    t_best_ = t_s;
  }
  if (t_within_ >= 0.0 && t_s - t_within_ >= params_.settle_s)
    status_ = MotionStatus::kReached;
  else if (!within && t_s - t_best_ > params_.stall_window_s)
    status_ = MotionStatus::kStalled;
  else
    status_ = MotionStatus::kReaching;
}

}  // namespace waco::manager
