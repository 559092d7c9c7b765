#include "waco/manager/manager.hpp"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/common/profile.hpp"
#include "waco/fine_localization/hal_poses.hpp"
#include "waco/localization/deskew.hpp"
#include "waco/mpc/approach.hpp"

namespace waco::manager {

namespace {
// The arm's velocity guard allows for the robot's command latency.
control::WholeBodyControllerParams WithRobotLatency(control::WholeBodyControllerParams p, const hal::HardwareInfo& info) {
  p.arm.command_latency_s = std::max(p.arm.command_latency_s, info.command_latency_s);
  return p;
}
}  // namespace

namespace {

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << 1e3 * m << " mm";
  return s.str();
}

planning::Pose2 ToPose2(const common::Rigidd& T) { return planning::ToPose2(T); }

constexpr double kReachableTolerance_m = 0.05;   // the rest state leaves the tool at most this far from its pre-pose
constexpr double kReplanPeriod_s = 1.0;          // without a path, planning is retried this often
constexpr double kArrivedSpeed_mps = 0.02;       // a navigate task is done in its goal region below this speed
constexpr double kStoppedSpeed_mps = 0.01;       // below this after the plan's end (and a stall window): stopped short

}  // namespace

void ManagerParams::Validate() const {
  common::RequirePositive(pre_pose_standoff_m, "pre_pose_standoff_m");
  common::RequirePositive(rest_base_distance_m, "rest_base_distance_m");
  common::RequireInRange(rest_pose_margin_m, 0.0, 0.5, "rest_pose_margin_m");
  common::RequireInRange(approach_timeout_handover_m, 0.0, 0.1, "approach_timeout_handover_m");
  common::RequirePositive(ee_tracking_switch_distance_m, "ee_tracking_switch_distance_m");
  if (!(approach_max_plan_left_s >= 0.0)) throw std::invalid_argument("approach_max_plan_left_s must be >= 0");
  common::RequirePositive(goal_position_tolerance_m, "goal_position_tolerance_m");
  common::RequirePositive(goal_yaw_tolerance_rad, "goal_yaw_tolerance_rad");
  common::RequirePositive(no_path_timeout_s, "no_path_timeout_s");
  common::RequirePositive(navigate_timeout_s, "navigate_timeout_s");
  common::RequirePositive(approach_timeout_s, "approach_timeout_s");
  common::RequirePositive(station_timeout_s, "station_timeout_s");
  common::RequirePositive(estimator_max_sigma_m, "estimator_max_sigma_m");
  common::RequirePositive(estimator_startup_s, "estimator_startup_s");
  common::RequirePositive(estimator_grace_s, "estimator_grace_s");
  if (reach_hold_s < 0.0) throw std::invalid_argument("reach_hold_s must be >= 0");
  common::RequirePositive(cycle_s, "cycle_s");
  if (stop_settle_s < 0.0) throw std::invalid_argument("stop_settle_s must be >= 0");
  tracking_watch.Validate();
}

const char* ToString(TaskType t) {
  switch (t) {
    case TaskType::kNavigate: return "navigate";
    case TaskType::kReach: return "reach";
    case TaskType::kMark: return "mark";
  }
  return "?";
}

const char* ToString(Mode m) {
  switch (m) {
    case Mode::kIdle: return "idle";
    case Mode::kPlanning: return "planning";
    case Mode::kNavigating: return "navigating";
    case Mode::kApproaching: return "approaching";
    case Mode::kHolding: return "holding";
    case Mode::kStation: return "station";
    case Mode::kStopped: return "stopped";
    case Mode::kPaused: return "paused";
    case Mode::kDone: return "done";
  }
  return "?";
}

Manager::Manager(hal::RobotInterface& robot, hal::RobotInterface& station_robot, const common::RobotModel& model,
                 const common::BuildingModel* as_planned,
                 const mpc::MpcParams& mpc, const control::WholeBodyControllerParams& control,
                 const ManagerParams& params, EstimateSource estimate)
    : tracking_watch_(params.tracking_watch),
      robot_(robot),
      station_robot_(station_robot),
      model_(model),
      as_planned_(as_planned),
      params_(params),
      estimate_(std::move(estimate)),
      motion_(std::make_unique<WholeBodyMotion>(model, mpc, WithRobotLatency(control, robot.Info()), params.motion)),
      navigator_(std::make_unique<planning::Navigator>(params.navigation,
                                                       params.seed_map_from_model ? as_planned : nullptr)),
      hold_controller_(model, control),
      chain_ee_(model.Chain("arm_base", "ee")),
      T_base_armbase_(model.FixedTransform("base_link", "arm_base")),
      T_base_lidar_(model.FixedTransform("base_link", "lidar")) {
  params_.Validate();
  for (int i = 0; i < 3; ++i) R_flange_lds_[i] = model.FixedTransform("flange", "lds_" + std::to_string(i)).R;
}

Manager::~Manager() = default;

void Manager::AddTask(ManagedTask task) {
  if (task.type == TaskType::kNavigate) {
    const planning::Pose2& g = task.base_goal;
    if (!std::isfinite(g.x_m) || !std::isfinite(g.y_m) || !std::isfinite(g.yaw_rad)) {
      std::ostringstream m;
      m << "task " << task.id << ": base_goal (" << g.x_m << ", " << g.y_m << ", " << g.yaw_rad
        << " rad) must be finite";
      throw std::invalid_argument(m.str());
    }
    task.base_goal.yaw_rad = common::WrapHeading(g.yaw_rad);
  }
  task.status = TaskStatus::kPending;
  tasks_.push_back(std::move(task));
  // Added after every task was handled (an operator's submit_task): it runs next;
  // not after a stop that ended the mission (it stays pending).
  if (mode_ == Mode::kDone && !mission_stop_) {
    current_ = static_cast<int>(tasks_.size()) - 2;
    mode_ = Mode::kIdle;
  }
}

bool Manager::EstimateOk(double t, estimation::BaseEstimate* out, std::string* why) const {
  const auto e = estimate_ ? estimate_(t) : std::nullopt;
  if (!e) {
    *why = "estimator lost: no estimate";
    return false;
  }
  if (!e->T_building_base.p.allFinite() || !e->T_building_base.R.allFinite()) {
    *why = "estimator lost: non-finite pose";
    return false;
  }
  if (e->health == estimation::EstimatorHealth::kLost) {   // the estimator's own verdict (docs/faults.md)
    *why = "estimator lost: " + e->health_reason;
    return false;
  }
  const Eigen::Matrix3d P = e->covariance.topLeftCorner<3, 3>();
  const double sigma = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues().maxCoeff()));
  if (!(sigma <= params_.estimator_max_sigma_m)) {
    *why = "estimator lost: position sigma " + Mm(sigma) + " above " + Mm(params_.estimator_max_sigma_m);
    return false;
  }
  *out = *e;
  return true;
}

void Manager::ReadRobot(double t) {
  if (robot_.Read(readings_) != hal::Status::kOk) {
    // Not active (or gone): nothing arrived, and nothing can be trusted.
    readings_.devices[static_cast<int>(hal::Device::kBase)] = {hal::DeviceHealth::kFault,
                                                               "robot: " + robot_.LastError()};
    return;
  }
  if (readings_.arm) {
    arm_ = *readings_.arm;
  }
  if (readings_.lidar_scans.empty() || !estimate_) return;
  for (hal::LidarScan& scan : readings_.lidar_scans) {
    const auto at_start = estimate_(scan.t_start_s);
    if (!at_start) continue;
    // What reads the estimate and the arm is taken here; the de-skewing and the
    // self filter run with the map insertion (on the navigator's worker when
    // pipelined) from these copies.
    const localization::LidarTrajectory traj = [&](double ts) -> common::Rigidd {
      const auto e = estimate_(ts);
      return (e ? e->T_building_base : at_start->T_building_base) * T_base_lidar_;
    };
    localization::SweepMotion motion = localization::SampleSweepMotion(scan, scan.t_start_s, traj);
    planning::Navigator::PointSource points = [scan = std::move(scan), motion = std::move(motion),
                                               arm = ArmSkeletonInLidar()] {
      std::vector<Eigen::Vector3f> pts = localization::Deskew(scan, motion);
      arm.RemoveHits(&pts);
      return pts;
    };
    const auto now = estimate_(t);
    const planning::Pose2 pose = ToPose2(now ? now->T_building_base : at_start->T_building_base);
    const planning::NavUpdate u =
        navigator_->OnScan(at_start->T_building_base * T_base_lidar_, std::move(points), pose, t);
    if (u.map_updated) {
      ++stats_.map_updates;
      stats_.map_update_ms.push_back(u.scan.wall_ms);   // the insertion (on the worker when pipelined)
    }
    if (u.plan) stats_.planning_ms.push_back(1e3 * u.plan->planning_s);
    if (u.replanned) {
      ++stats_.replans;
      Log(t, std::string("re-planned: ") + planning::ToString(u.status));
    }
  }
}

void ArmSkeleton::RemoveHits(std::vector<Eigen::Vector3f>* pts) const {
  if (joints.size() < 2 || radius_m <= 0.f) return;
  float reach = 0.f;   // nothing beyond the farthest joint plus the radius can be the arm
  for (const auto& j : joints) reach = std::max(reach, j.norm());
  reach += radius_m;
  const float r2 = radius_m * radius_m;
  auto near_arm = [&](const Eigen::Vector3f& p) {
    if (p.squaredNorm() > reach * reach) return false;
    for (std::size_t i = 0; i + 1 < joints.size(); ++i) {
      const Eigen::Vector3f a = joints[i], ab = joints[i + 1] - a;
      const float L2 = ab.squaredNorm();
      const float u = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.f, 1.f) : 0.f;
      if ((a + u * ab - p).squaredNorm() < r2) return true;
    }
    return false;
  };
  pts->erase(std::remove_if(pts->begin(), pts->end(), near_arm), pts->end());
}

ArmSkeleton Manager::ArmSkeletonInLidar() const {
  ArmSkeleton s;
  if (!arm_ || params_.self_filter_radius_m <= 0) return s;
  // The arm base, each joint frame, the tool.
  std::vector<common::Rigidd> frames;
  chain_ee_.Frames(arm_->position_rad.data(), frames);
  const common::Rigidd T_lidar_armbase = T_base_lidar_.Inverse() * T_base_armbase_;
  s.joints.push_back(T_lidar_armbase.p.cast<float>());
  for (const auto& F : frames) s.joints.push_back((T_lidar_armbase * F).p.cast<float>());
  s.radius_m = static_cast<float>(params_.self_filter_radius_m);
  return s;
}

std::vector<mpc::BasePlanSample> Manager::PlanFromTrajectory() const {
  std::vector<mpc::BasePlanSample> plan;
  const auto& traj = navigator_->trajectory();
  for (const auto& s : traj.samples()) plan.push_back({s.t_s, s.x_m, s.y_m, s.yaw_rad});
  if (rest_pose_ && !traj.empty()) {
    // The final straight, from where the navigator's trajectory ends.
    const planning::Pose2 from = traj.samples().back().pose();
    const planning::BaseTrajectory last = planning::TimeParameterize(
        {from, *rest_pose_}, params_.navigation.planner.limits, false, traj.end_time_s(), params_.navigation.sample_period_s);
    for (std::size_t i = 1; i < last.samples().size(); ++i) {
      const auto& s = last.samples()[i];
      plan.push_back({s.t_s, s.x_m, s.y_m, s.yaw_rad});
    }
  }
  return plan;
}

void Manager::WriteHold() {
  last_torque_cmd_.reset();
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{};
  if (!hold_q_ && arm_) hold_q_ = arm_->position_rad;
  if (hold_q_) c = hold_controller_.HoldPosition(*hold_q_);
  if (robot_.Write(c) != hal::Status::kOk && c.arm) {
    // The hold was refused (a non-finite arm reading): stop the wheels at least.
    hal::Commands wheels;
    wheels.wheels = hal::WheelVelocityCommand{};
    robot_.Write(wheels);
  }
}

void Manager::WriteMotion(double t, const estimation::BaseEstimate& est) {
  if (!arm_) return;
  BaseState b;
  b.T_building_base = est.T_building_base;
  b.v_building_mps = est.v_building_mps;
  b.omega_building_radps = est.T_building_base.R * est.omega_base_radps;
  const hal::Commands c = motion_->Step(t, b, *arm_);
  robot_.Write(c);
  last_torque_cmd_.reset();
  if (c.arm && c.arm->mode == hal::ArmMode::kTorque) last_torque_cmd_ = c.arm->torque_Nm;
  hold_q_.reset();
}

void Manager::SafeStop(double t, const std::string& why) {
  motion_->Idle();
  station_.reset();
  hold_q_.reset();
  if (arm_) hold_q_ = arm_->position_rad;
  WriteHold();
  mode_ = Mode::kStopped;
  t_mode_ = t;
  stops_.push_back({t, why});
  Log(t, "safe stop: " + why);
}

void Manager::FinishTask(double t, TaskStatus status, const std::string& reason) {
  if (current_ < 0 || current_ >= static_cast<int>(tasks_.size())) return;
  ManagedTask& task = tasks_[current_];
  if (!task_interface::CanTransition(task.status, status))
    throw std::logic_error(std::string("task ") + task.id + ": " + task_interface::ToString(task.status) + " -> " +
                           task_interface::ToString(status));
  task.status = status;
  task.reason = reason;
  task.t_end_s = t;
  Log(t, "task " + task.id + " " + task_interface::ToString(status) + (reason.empty() ? "" : ": " + reason));
  navigator_->ClearGoal();
  if (status == TaskStatus::kDone) {
    motion_->Idle();
    hold_q_.reset();
    mode_ = Mode::kStopped;   // settle, then the next task
    t_mode_ = t;
  } else {
    SafeStop(t, reason);
  }
}

void Manager::StartTask(double t) {
  int next = current_ + 1;
  while (next < static_cast<int>(tasks_.size()) && tasks_[next].status != TaskStatus::kPending) ++next;
  current_ = next;
  if (current_ >= static_cast<int>(tasks_.size())) {
    if (mode_ != Mode::kDone) Log(t, "all tasks handled");
    mode_ = Mode::kDone;
    return;
  }
  ManagedTask& task = tasks_[current_];
  task.status = TaskStatus::kActive;
  task.t_start_s = t;
  t_no_path_ = -1.0;   // every task gets its own no-path wait
  Log(t, "task " + task.id + " (" + ToString(task.type) + ") started");
  if (task.type == TaskType::kNavigate) {
    approach_pose_ = task.base_goal;
    rest_pose_.reset();
    EnterPlanning(t);
    return;
  }
  if (task.type == TaskType::kMark && !as_planned_) {
    FinishTask(t, TaskStatus::kFailed, "marking needs the building model (HAL ray-traces against it)");
    return;
  }
  if (PlanRestPose(t, task)) EnterPlanning(t);
}

bool Manager::PlanRestPose(double t, ManagedTask& task) {
  // The tool's pre-pose in front of the task point, and the MPC's rest state for
  // it: the base pose the navigator brings the robot to.
  const auto& g = task.geometry;
  common::Rigidd T_tool;
  T_tool.R = fine_localization::HeadOrientation(g, R_flange_lds_);
  T_tool.p = g.point_m + params_.pre_pose_standoff_m * g.wall_normal;
  task.T_building_tool_goal = T_tool;
  ee_goal_.p = T_tool.p;
  ee_goal_.q = Eigen::Quaterniond(T_tool.R).normalized();
  const Eigen::Vector3d base_guess = g.point_m + params_.rest_base_distance_m * g.wall_normal;
  const mpc::MpcParams& mp = motion_->mpc_params();
  const mpc::StateVector guess = mpc::MakeState(base_guess.x(), base_guess.y(),
                                                std::atan2(-g.wall_normal.y(), -g.wall_normal.x()),
                                                mp.posture_joints_rad);
  const mpc::ApproachResult rest = mpc::ApproachState(motion_->mpc().model(), mp, ee_goal_, guess);
  if (!rest.ok || rest.ee_position_error_m > kReachableTolerance_m) {
    FinishTask(t, TaskStatus::kFailed,
               "target out of reach: the closest rest state leaves the tool " + Mm(rest.ee_position_error_m) +
                   " from its pre-pose" + (rest.message.empty() ? "" : " (" + rest.message + ")"));
    return false;
  }
  rest_pose_ = planning::Pose2{rest.x[mpc::kIx], rest.x[mpc::kIy], rest.x[mpc::kItheta]};
  approach_pose_ = {rest_pose_->x_m - params_.final_straight_m * std::cos(rest_pose_->yaw_rad),
                    rest_pose_->y_m - params_.final_straight_m * std::sin(rest_pose_->yaw_rad), rest_pose_->yaw_rad};
  if (!FinalStraightFree(t)) return false;
  std::ostringstream m;
  m.precision(2);
  m << std::fixed << "rest state: base (" << rest_pose_->x_m << ", " << rest_pose_->y_m << ", "
    << rest_pose_->yaw_rad * 180 / M_PI << " deg), tool " << 1e3 * rest.ee_position_error_m << " mm / "
    << rest.ee_angle_error_rad * 180 / M_PI << " deg from its pre-pose";
  Log(t, m.str());
  return true;
}

bool Manager::FinalStraightFree(double t) {
  // The straight must be free in the map (the navigator checks everything else).
  planning::FootprintParams fp = params_.navigation.planner.footprint;
  fp.margin_m = params_.rest_pose_margin_m;
  const planning::FootprintChecker checker(navigator_->map().Grid(), fp);
  const planning::BaseTrajectory straight =
      planning::TimeParameterize({approach_pose_, *rest_pose_}, params_.navigation.planner.limits, false, 0.0);
  const long hit = planning::FirstCollision(checker, straight, 0);
  if (hit < 0) return true;
  const planning::Pose2 at = straight.samples()[static_cast<std::size_t>(hit)].pose();
  std::ostringstream m;
  m.precision(2);
  m << std::fixed << "the base pose for the task, or the straight drive to it, is blocked in the map (at " << at.x_m
    << ", " << at.y_m << ")";
  FinishTask(t, TaskStatus::kFailed, m.str());
  return false;
}

planning::GoalRegion Manager::GoalFor(const ManagedTask& task) const {
  planning::GoalRegion goal;
  goal.pose = approach_pose_;
  goal.position_tolerance_m = params_.goal_position_tolerance_m;
  goal.yaw_tolerance_rad = params_.goal_yaw_tolerance_rad;
  if (task.type == TaskType::kNavigate) {
    if (task.goal_position_tolerance_m) goal.position_tolerance_m = *task.goal_position_tolerance_m;
    if (task.goal_yaw_tolerance_rad) goal.yaw_tolerance_rad = *task.goal_yaw_tolerance_rad;
  }
  return goal;
}

void Manager::EnterPlanning(double t) {
  mode_ = Mode::kPlanning;
  t_mode_ = t;
  estimation::BaseEstimate est;
  std::string why;
  if (!EstimateOk(t, &est, &why)) {
    FinishTask(t, TaskStatus::kFailed, why);
    return;
  }
  const planning::GoalRegion goal = GoalFor(tasks_[current_]);
  const planning::NavStatus s = navigator_->SetGoal(goal, ToPose2(est.T_building_base), t);
  if (navigator_->last_plan()) stats_.planning_ms.push_back(1e3 * navigator_->last_plan()->planning_s);
  Log(t, std::string("plan: ") + planning::ToString(s));
}

void Manager::Pause(double t) {
  if (mode_ == Mode::kPaused || mode_ == Mode::kDone) return;
  paused_from_ = mode_;
  motion_->Idle();
  hold_q_.reset();
  if (arm_) hold_q_ = arm_->position_rad;
  station_.reset();   // station work restarts on resume (its moves are timed)
  mode_ = Mode::kPaused;
  t_mode_ = t;
  WriteHold();
  Log(t, "paused by the operator");
}

void Manager::Resume(double t) {
  if (mode_ != Mode::kPaused) return;
  Log(t, "resumed by the operator");
  if (paused_from_ == Mode::kIdle || paused_from_ == Mode::kStopped || current_ < 0 ||
      current_ >= static_cast<int>(tasks_.size()) || tasks_[current_].status != TaskStatus::kActive) {
    mode_ = Mode::kStopped;
    t_mode_ = t;
    return;
  }
  if (paused_from_ == Mode::kStation || paused_from_ == Mode::kHolding) {
    // Back to the approach: the tool is near its pre-pose, the station restarts.
    mode_ = Mode::kApproaching;
    t_mode_ = t;
    approach_plan_end_s_ = -1e300;   // no base plan: the time limit counts from now
    motion_->Reach(ee_goal_, {}, t);
    return;
  }
  t_no_path_ = -1.0;   // a fresh plan: a fresh no-path wait
  estimation::BaseEstimate est;
  std::string why;
  if (!EstimateOk(t, &est, &why)) {
    // Nothing to plan from yet (a short dropout): Tick rides it out standing
    // still, or fails the task after the grace period; planning is retried at
    // once when the estimate is back.
    navigator_->ClearGoal();
    mode_ = Mode::kPlanning;
    t_mode_ = t - 1.0;
    Log(t, "resume: waiting for the estimate (" + why + ")");
    return;
  }
  EnterPlanning(t);
}

void Manager::Skip(double t, const std::string& why) {
  if (current_ < 0 || current_ >= static_cast<int>(tasks_.size()) || tasks_[current_].status != TaskStatus::kActive)
    return;
  const bool paused = mode_ == Mode::kPaused;
  FinishTask(t, TaskStatus::kSkipped, why);
  if (paused) {
    // Still paused: the next task waits for the operator's Resume.
    paused_from_ = Mode::kStopped;
    mode_ = Mode::kPaused;
  }
}

void Manager::Abort(double t, const std::string& why) {
  for (auto& task : tasks_)
    if (task.status == TaskStatus::kPending || task.status == TaskStatus::kActive) {
      task.status = TaskStatus::kSkipped;
      task.reason = why;
      task.t_end_s = t;
    }
  SafeStop(t, why);
  mode_ = Mode::kDone;
  Log(t, "aborted: " + why);
}

// Tick: the estimate's watch, then one handler per mode. Planning and
// navigating share the plan check (a re-plan while navigating can lose the
// path): TickPlanning, then, with a plan to follow, TickNavigating.
bool Manager::CheckDevices(double t) {
  if (mission_stop_) {
    WriteHold();
    return true;
  }
  for (const hal::Device d : {hal::Device::kImu, hal::Device::kBase, hal::Device::kLidar, hal::Device::kArm}) {
    const hal::DeviceStatus& st = readings_.device(d);
    if (st.health == hal::DeviceHealth::kOk || st.health == hal::DeviceHealth::kHolding) continue;
    device_stop_ = std::string(hal::ToString(d)) + " " + hal::ToString(st.health) +
                   (st.detail.empty() ? "" : ": " + st.detail);
    device_stop_t_s_ = t;
    EndMission(t, "device_lost", "device lost: " + device_stop_, TaskStatus::kFailed);
    return true;
  }
  return false;
}

void Manager::EndMission(double t, const std::string& status, const std::string& reason, TaskStatus active_becomes) {
  if (mission_stop_) return;   // the first stop stands
  mission_stop_ = MissionStop{status, reason, t};
  if (current_ >= 0 && current_ < static_cast<int>(tasks_.size()) && tasks_[current_].status == TaskStatus::kActive)
    FinishTask(t, active_becomes, reason);
  Abort(t, reason);
}

void Manager::EmergencyStop(double t, const std::string& why) { EndMission(t, "estop", why, TaskStatus::kSkipped); }

void Manager::Interrupt(double t, const std::string& why) { EndMission(t, "interrupted", why, TaskStatus::kSkipped); }

bool Manager::WatchTracking(double t, const std::optional<hal::ArmVector>& torque_in_effect) {
  const control::ArmTorqueController& loop = motion_->controller().arm();
  if (!arm_ || !loop.initialized()) {
    tracking_watch_.Reset();
    return true;
  }
  hal::ArmVector q_ref{};
  for (int j = 0; j < hal::kNumArmJoints; ++j) q_ref[j] = loop.q_ref()[j];
  // The torque check needs this cycle's reading, taken while the last cycle's command was applied.
  const bool fresh = readings_.arm.has_value();
  const auto fault = tracking_watch_.Update(t, q_ref, arm_->position_rad, fresh ? torque_in_effect : std::nullopt,
                                            arm_->torque_Nm);
  if (!fault) return true;
  EndMission(t, "arm_fault", "arm fault: " + fault->Describe(), TaskStatus::kFailed);
  return false;
}

namespace {
const common::profile::Section kReadRobot("manager.read_robot");
const common::profile::Section kWatchEstimate("manager.watch_estimate");
const common::profile::Section kModeTick("manager.mode_tick");
}  // namespace

void Manager::Tick(double t) {
  {
    common::profile::Scope read(kReadRobot);
    ReadRobot(t);
  }
  if (CheckDevices(t)) return;
  {
    common::profile::Scope watch(kWatchEstimate);
    if (!WatchEstimate(t)) return;
  }
  common::profile::Scope mode_tick(kModeTick);
  switch (mode_) {
    case Mode::kIdle:
      WriteHold();
      StartTask(t);
      return;
    case Mode::kDone:
    case Mode::kPaused:
      WriteHold();
      return;
    case Mode::kStopped:
      WriteHold();
      if (t - t_mode_ >= params_.stop_settle_s) StartTask(t);
      return;
    case Mode::kStation:
      TickStation(t);
      return;
    default:
      break;
  }
  estimation::BaseEstimate est;
  std::string why;
  if (!EstimateOk(t, &est, &why)) {
    FinishTask(t, TaskStatus::kFailed, why);
    return;
  }
  switch (mode_) {
    case Mode::kPlanning:
    case Mode::kNavigating:
      if (TickPlanning(t, est)) TickNavigating(t, est);
      return;
    case Mode::kApproaching:
      TickApproaching(t, est);
      return;
    case Mode::kHolding:
      TickHolding(t, est);
      return;
    default:
      return;
  }
}

bool Manager::WatchEstimate(double t) {
  // Wait for the first good estimate, ride out short losses standing still,
  // give up on the task after the grace period. Not while paused, done or at
  // the station (the base stands; HAL corrects the estimate there).
  if (mode_ == Mode::kDone || mode_ == Mode::kPaused || mode_ == Mode::kStation) return true;
  estimation::BaseEstimate probe;
  std::string why;
  if (EstimateOk(t, &probe, &why)) {
    had_good_estimate_ = true;
    t_estimate_bad_ = -1.0;
    return true;
  }
  if (t_estimate_bad_ < 0.0) t_estimate_bad_ = t;
  const double allowed = had_good_estimate_ ? params_.estimator_grace_s : params_.estimator_startup_s;
  if (t - t_estimate_bad_ <= allowed) {
    WriteHold();
    return false;
  }
  t_estimate_bad_ = t;   // the next task gets its own grace period
  if (mode_ == Mode::kIdle || mode_ == Mode::kStopped) StartTask(t);
  if (current_ >= 0 && current_ < static_cast<int>(tasks_.size()) && tasks_[current_].status == TaskStatus::kActive)
    FinishTask(t, TaskStatus::kFailed, why);
  return false;
}

bool Manager::TickPlanning(double t, const estimation::BaseEstimate& est) {
  const planning::NavStatus ns = navigator_->status();
  if (ns == planning::NavStatus::kFollowing || ns == planning::NavStatus::kArrived) {
    t_no_path_ = -1.0;
    if (mode_ == Mode::kPlanning || navigator_->trajectory_id() != trajectory_id_) {
      trajectory_id_ = navigator_->trajectory_id();
      motion_->TrackBase(PlanFromTrajectory());
      mode_ = Mode::kNavigating;
      t_mode_ = t;
    }
    return true;
  }
  // No path (walled in, or a person in the way): stand still, the navigator
  // retries on map updates; the manager retries planning every second.
  if (t_no_path_ < 0.0) {
    t_no_path_ = t;
    const planning::Pose2 at = ToPose2(est.T_building_base);
    std::ostringstream m;
    m << "no path: " << planning::ToString(ns) << " from (" << at.x_m << ", " << at.y_m << ", "
      << at.yaw_rad * 180.0 / M_PI << " deg)"
      << (navigator_->no_path_reason().empty() ? "" : ": " + navigator_->no_path_reason());
    Log(t, m.str());
    stops_.push_back({t, "holding: " + m.str()});   // the hold below, until a path or the timeout
  }
  if (t - t_no_path_ > params_.no_path_timeout_s) {
    t_no_path_ = -1.0;
    const std::string& doors = navigator_->no_path_reason();   // the doors that explain it, if any
    FinishTask(t, TaskStatus::kFailed,
               std::string("no path to the approach pose: ") + planning::ToString(ns) + (doors.empty() ? "" : ": " + doors));
    return false;
  }
  if (mode_ == Mode::kNavigating) {
    motion_->Idle();
    mode_ = Mode::kPlanning;
  }
  if (t - t_mode_ >= kReplanPeriod_s) EnterPlanning(t);
  WriteHold();
  return false;
}

void Manager::TickNavigating(double t, const estimation::BaseEstimate& est) {
  const ManagedTask& task = tasks_[current_];
  if (t - task.t_start_s > params_.navigate_timeout_s) {
    FinishTask(t, TaskStatus::kFailed, "navigation timed out");
    return;
  }
  const double plan_end = navigator_->trajectory().end_time_s() + motion_->plan_delay_s();
  if (task.type == TaskType::kNavigate) {
    if (CheckGoalReached(t, est, plan_end)) return;
  } else {
    MaybeStartApproach(t, est, plan_end);
  }
  WriteMotionOrFail(t, est);
}

bool Manager::CheckGoalReached(double t, const estimation::BaseEstimate& est, double plan_end) {
  const planning::Pose2 pose = ToPose2(est.T_building_base);
  const planning::GoalRegion goal = GoalFor(tasks_[current_]);
  const double speed = est.v_building_mps.norm();
  if (t >= plan_end && goal.Contains(pose) && speed < kArrivedSpeed_mps) {
    FinishTask(t, TaskStatus::kDone, "");
    return true;
  }
  if (t >= plan_end + params_.motion.stall_window_s && speed < kStoppedSpeed_mps && !goal.Contains(pose)) {
    EnterPlanning(t);   // stopped short of the goal: plan the rest
    return true;
  }
  return false;
}

void Manager::MaybeStartApproach(double t, const estimation::BaseEstimate& est, double plan_end) {
  // Tool-to-target distance, as the paper switches modes.
  std::vector<double> q(arm_ ? 6 : 0);
  if (arm_) for (int j = 0; j < 6; ++j) q[j] = arm_->position_rad[j];
  double tool_distance = 1e9;
  if (arm_) {
    const common::Rigidd T_tool = est.T_building_base * T_base_armbase_ * chain_ee_.Pose<double>(q.data());
    tool_distance = (T_tool.p - ee_goal_.p).norm();
  }
  const bool tool_close = tool_distance < params_.ee_tracking_switch_distance_m &&
                          plan_end - t <= params_.approach_max_plan_left_s;
  if (!tool_close && t < plan_end - params_.motion.shape_arm_before_end_s) return;
  std::vector<mpc::BasePlanSample> plan = PlanFromTrajectory();
  approach_plan_end_s_ = plan.empty() ? t : plan.back().t_s;
  motion_->Reach(ee_goal_, std::move(plan), t);
  mode_ = Mode::kApproaching;
  t_mode_ = t;
  Log(t, "approach: end-effector tracking, tool " + Mm(tool_distance) + " from its pre-pose");
}

bool Manager::WriteMotionOrFail(double t, const estimation::BaseEstimate& est) {
  const std::optional<hal::ArmVector> torque_in_effect = last_torque_cmd_;   // while this cycle's reading was taken
  WriteMotion(t, est);
  if (!WatchTracking(t, torque_in_effect)) return false;
  if (motion_->status() != MotionStatus::kFailed) return true;
  FinishTask(t, TaskStatus::kFailed, "whole-body motion failed: " + motion_->failure());
  return false;
}

void Manager::TickApproaching(double t, const estimation::BaseEstimate& est) {
  if (!WriteMotionOrFail(t, est)) return;
  ManagedTask& task = tasks_[current_];
  const MotionStatus ms = motion_->status();
  // The base plan's part of an approach is driving: bounded like navigation,
  // so a plan clock held back for good (the yaw hold) cannot stop the limit.
  const double t_clock = std::min(std::max(t_mode_, approach_plan_end_s_ + motion_->plan_delay_s()),
                                  t_mode_ + params_.navigate_timeout_s);
  const bool timed_out = t - t_clock > params_.approach_timeout_s;
  // A mark approach that creeps on (slower than the stall test) but is close:
  // the station's IK finishes it, as after a stall.
  const bool hand_over =
      timed_out && task.type == TaskType::kMark && motion_->ee_error_m() <= params_.approach_timeout_handover_m;
  if (timed_out && !hand_over) {
    FinishTask(t, TaskStatus::kFailed, "approach timed out with the tool " + Mm(motion_->ee_error_m()) +
                                           " from its pre-pose");
    return;
  }
  if (ms != MotionStatus::kReached && ms != MotionStatus::kStalled && !hand_over) return;
  task.reach_error_m = motion_->ee_error_m();
  task.reach_error_rad = motion_->ee_error_rad();
  Log(t, std::string("approach ") + (hand_over ? "timed out" : ToString(ms)) + ": tool " + Mm(task.reach_error_m) +
             " from its pre-pose");
  if (task.type == TaskType::kReach) {
    mode_ = Mode::kHolding;
    t_mode_ = t;
    return;
  }
  EnterStation(t, est);
}

void Manager::EnterStation(double t, const estimation::BaseEstimate& est) {
  // Station work from the estimate: HAL, marking by IK, stow.
  const ManagedTask& task = tasks_[current_];
  motion_->Idle();
  // Stow into the MPC's navigation posture (x_j's arm part) unless the
  // configuration names one: the next drive starts from it.
  StationParams station = params_.station;
  if (station.stow_rad.empty()) {
    const auto& q = motion_->mpc_params().default_joints_rad;
    station.stow_rad.assign(q.data(), q.data() + q.size());
  }
  station_ = std::make_unique<StationExecutor>(station_robot_, model_, *as_planned_, station, head_calibration_);
  station_->SetBasePose(est.T_building_base, Eigen::Matrix3d(est.covariance.topLeftCorner<3, 3>()));
  if (task.hal) station_->QueueHal(task.geometry);
  for (const auto& d : task.dots) station_->QueueMark(d);
  station_->QueueStow();
  mode_ = Mode::kStation;
  t_mode_ = t;
}

void Manager::TickHolding(double t, const estimation::BaseEstimate& est) {
  if (!WriteMotionOrFail(t, est)) return;
  if (t - t_mode_ < params_.reach_hold_s) return;
  ManagedTask& task = tasks_[current_];
  task.reach_error_m = motion_->ee_error_m();
  task.reach_error_rad = motion_->ee_error_rad();
  FinishTask(t, TaskStatus::kDone, "");
}

void Manager::TickStation(double t) {
  ManagedTask& task = tasks_[current_];
  station_->Tick(t);
  if (station_->state() == StationState::kDone || station_->state() == StationState::kFailed) {
    if (!station_->hal_results().empty()) task.hal_result = station_->hal_results().back();
    task.marks = station_->marks();
    for (const auto& e : station_->events()) Log(e.t_s, e.what);
    const bool ok = station_->state() == StationState::kDone;
    const std::string failure = station_->failure();
    station_.reset();
    FinishTask(t, ok ? TaskStatus::kDone : TaskStatus::kFailed, ok ? "" : failure);
    return;
  }
  if (t - t_mode_ > params_.station_timeout_s) FinishTask(t, TaskStatus::kFailed, "station work timed out");
}

}  // namespace waco::manager
