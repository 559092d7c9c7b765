// The manager's transitions (stack/manager): the nominal sequence of a task,
// every failure path (each ends in a safe stop -- wheels at rest, the arm held in
// joint-position mode -- and a reason on the task, never a hang), operator
// commands in every mode, and the task-status rules (task_interface::CanTransition).
//
// Most cases run on hal::MockRobot with a fake estimator (the manager takes the
// estimate through a callback):
//   - the arm is "frozen" in torque mode (a huge unit inertia), so the whole-body
//     motion's torques do not move it; in joint-position mode (holds, station
//     work) the mock jumps to the commanded position, as it is documented to;
//   - the base either stands where the fake estimator puts it, or moves as a
//     kinematic differential drive integrating the commanded wheel velocities
//     (navigation tasks then really arrive).
// A reach or mark task is run with the base standing at the task's rest pose:
// with the arm at the rest state's joints the approach is reached at once, with
// the arm elsewhere it stalls (WholeBodyMotion's stall detection).
// One case drives a reach task through the real simulator (sim::SimRobot, ground
// truth as the estimate), as apps/runner/src/mission.cpp does.
//
// All seeds are fixed (the planner's seed and iteration budget, the simulator's
// seed); all times are simulated.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "support/fixtures.hpp"
#include "support/truth_estimate.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/hal_iface/mock_robot.hpp"
#include "waco/hal_iface/multiplexer.hpp"
#include "waco/manager/manager.hpp"
#include "waco/mpc/approach.hpp"
#include "waco/planning/trajectory.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/task_interface/tasks.hpp"

namespace waco::manager {
namespace {

using common::ComponentKind;
using planning::Pose2;
using task_interface::CanTransition;

constexpr double kDt = 0.01;

bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// ---------------------------------------------------------------------------
// Building models.

using test::AddBox;

constexpr double kRoomL = 8.0, kRoomW = 6.0, kRoomH = 3.0;

// An 8 x 6 x 3 m room; `extra` adds obstacles.
std::shared_ptr<common::BuildingModel> Room(const std::function<void(common::BuildingModel&)>& extra = {}) {
  auto m = std::make_shared<common::BuildingModel>(test::BoxRoomSite(kRoomL, kRoomW, kRoomH).model);
  if (extra) extra(*m);
  return m;
}

// A closed 2 x 2 m cell (walls 0.1 m thick, 2 m high) centred at (6.5, 4.5): a
// goal inside is free but walled in.
void AddClosedCell(common::BuildingModel& m) {
  const double x0 = 5.5, x1 = 7.5, y0 = 3.5, y1 = 5.5, t = 0.1, h = 2.0;
  AddBox(m, "cell_s", ComponentKind::kWall, {x0, y0, 0}, {x1, y0 + t, h});
  AddBox(m, "cell_n", ComponentKind::kWall, {x0, y1 - t, 0}, {x1, y1, h});
  AddBox(m, "cell_w", ComponentKind::kWall, {x0, y0, 0}, {x0 + t, y1, h});
  AddBox(m, "cell_e", ComponentKind::kWall, {x1 - t, y0, 0}, {x1, y1, h});
}

// A solid 1 x 1 x 1 m block centred at (1.5, 4.5).
void AddBlock(common::BuildingModel& m) { AddBox(m, "block", ComponentKind::kColumn, {1.0, 4.0, 0}, {2.0, 5.0, 1.0}); }

// A floor and one long wall (the face at y = 0), nothing else: a HAL scan at the
// wall has no lateral reference.
std::shared_ptr<common::BuildingModel> LoneWall() {
  auto m = std::make_shared<common::BuildingModel>();
  AddBox(*m, "floor", ComponentKind::kFloor, {-6, -0.2, -0.2}, {14, 8, 0});
  AddBox(*m, "wall_lone", ComponentKind::kWall, {-6, -0.2, 0}, {14, 0, 3});
  return m;
}

// The task point: on wall_ymin's face (y = 0), 1 m up, the lateral reference
// (wall_xmin) 4 m to the -x side.
fine_localization::TaskGeometry WallPoint(double z = 1.0) {
  fine_localization::TaskGeometry g;
  g.point_m = Eigen::Vector3d(4.0, 0.0, z);
  g.wall_normal = Eigen::Vector3d::UnitY();
  g.lateral_direction = -Eigen::Vector3d::UnitX();
  return g;
}

ManagedTask NavigateTask(const std::string& id, Pose2 goal) {
  ManagedTask t;
  t.id = id;
  t.type = TaskType::kNavigate;
  t.base_goal = goal;
  return t;
}

ManagedTask ReachTask(const std::string& id, const fine_localization::TaskGeometry& g) {
  ManagedTask t;
  t.id = id;
  t.type = TaskType::kReach;
  t.geometry = g;
  t.hal = false;
  return t;
}

ManagedTask MarkTask(const std::string& id, const fine_localization::TaskGeometry& g, bool hal) {
  ManagedTask t;
  t.id = id;
  t.type = TaskType::kMark;
  t.geometry = g;
  t.hal = hal;
  MarkJob dot;
  dot.id = id + "/0";
  dot.geometry = g;
  t.dots.push_back(dot);
  return t;
}

// Short timeouts, so that every failure path ends within seconds of simulated time.
ManagerParams FastParams() {
  ManagerParams p;
  p.no_path_timeout_s = 2.0;
  p.navigate_timeout_s = 40.0;
  p.approach_timeout_s = 20.0;
  p.station_timeout_s = 60.0;
  p.estimator_startup_s = 1.0;
  p.estimator_grace_s = 0.5;
  p.stop_settle_s = 0.2;
  p.reach_hold_s = 0.2;
  p.motion.switch_timeout_s = 0.5;
  p.motion.alpha_transition_s = 0.5;
  p.motion.settle_s = 0.2;
  p.motion.stall_window_s = 1.0;
  p.navigation.planner.time_limit_s = 0.5;
  // The mock's arm does not move in torque mode (FrozenArm) and reports the
  // commanded torque: the tracking watch would call every torque-mode motion
  // of it an arm fault. Wide here; ManagerArmFault tests it at its defaults.
  p.tracking_watch.max_error_rad = 10.0;
  return p;
}

// ---------------------------------------------------------------------------
// The fake estimator: a pose (fixed, or a kinematic differential drive moved by
// the commanded wheel velocities), available or not, with a chosen sigma.

struct FakeEstimator {
  Pose2 pose;
  bool available = true;
  double sigma_m = 0.002;
  double v_mps = 0.0, omega_radps = 0.0;

  std::optional<estimation::BaseEstimate> At(double t) const {
    if (!available) return std::nullopt;
    estimation::BaseEstimate e;
    e.t_s = t;
    e.T_building_base.R = common::RotZ(pose.yaw_rad);
    e.T_building_base.p = Eigen::Vector3d(pose.x_m, pose.y_m, 0.0);
    e.v_building_mps = Eigen::Vector3d(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad), 0.0) * v_mps;
    e.omega_base_radps = Eigen::Vector3d(0, 0, omega_radps);
    e.covariance = estimation::Mat6::Identity() * sigma_m * sigma_m;
    return e;
  }
  void Drive(const hal::WheelVelocityCommand& w, const common::BaseGeometry& g, double dt) {
    const double left = 0.5 * (w.velocity_radps[0] + w.velocity_radps[2]);
    const double right = 0.5 * (w.velocity_radps[1] + w.velocity_radps[3]);
    v_mps = g.wheel_radius_m * 0.5 * (left + right);
    omega_radps = g.wheel_radius_m * (right - left) / g.track_m;
    pose.x_m += v_mps * std::cos(pose.yaw_rad) * dt;
    pose.y_m += v_mps * std::sin(pose.yaw_rad) * dt;
    pose.yaw_rad = common::WrapAngle(pose.yaw_rad + omega_radps * dt);
  }
};

// A robot whose laser head never answers (wraps a MockRobot).
class SilentLaserHead final : public hal::RobotInterface {
 public:
  explicit SilentLaserHead(hal::MockRobot& r) : r_(r) {}
  hal::Status Configure() override { return r_.Configure(); }
  hal::Status Activate() override { return r_.Activate(); }
  hal::Status Deactivate() override { return r_.Deactivate(); }
  hal::Status Read(hal::Readings& out) noexcept override { return r_.Read(out); }
  hal::Status Write(const hal::Commands& c) noexcept override { return r_.Write(c); }
  hal::Status TriggerLaserDistance(std::uint32_t& id) noexcept override {
    id = ++ids_;   // accepted, never answered
    return hal::Status::kOk;
  }
  double Now() const noexcept override { return r_.Now(); }
  hal::HardwareInfo Info() const override { return r_.Info(); }
  hal::LifecycleState State() const noexcept override { return r_.State(); }
  std::string LastError() const override { return r_.LastError(); }

 private:
  hal::MockRobot& r_;
  std::uint32_t ids_ = 0;
};

hal::MockRobot::Params FrozenArm() {
  hal::MockRobot::Params p;
  p.unit_inertia_kgm2 = 1e12;   // torque mode: the arm does not move
  return p;
}

hal::ArmVector ToArm(const mpc::JointVector& q) {
  hal::ArmVector a;
  for (int j = 0; j < 6; ++j) a[j] = q[j];
  return a;
}

// ---------------------------------------------------------------------------
// The rig: MockRobot -> Multiplexer (manager, station and an observer client),
// the fake estimator, the manager; after every tick and operator command it
// checks each task's status change against CanTransition and records the modes.

struct RigOptions {
  std::shared_ptr<common::BuildingModel> model = Room();
  bool with_model = true;          // false: the manager gets no building model
  ManagerParams params = FastParams();
  Pose2 start{2.0, 3.0, 0.0};
  bool kinematic_base = true;      // false: the base stays where the estimator says
  bool silent_laser = false;
  std::optional<hal::ArmVector> arm_q;   // default: the MPC's default posture
  std::array<std::optional<double>, hal::kNumLaserSensors> laser_ranges{0.3, 0.3, 0.3};
};

class Rig {
 public:
  explicit Rig(RigOptions o = {})
      : opt_(std::move(o)),
        robot_(FrozenArm()),
        silent_(robot_),
        mux_(opt_.silent_laser ? static_cast<hal::RobotInterface&>(silent_) : robot_),
        manager_client_(mux_.NewClient("manager")),
        station_client_(mux_.NewClient("station")),
        observer_(mux_.NewClient("observer")),
        geometry_(common::BaseGeometryFromModel(test::Robot())) {
    EXPECT_EQ(manager_client_.Configure(), hal::Status::kOk);
    EXPECT_EQ(manager_client_.Activate(), hal::Status::kOk);
    mpc::MpcParams mpc;
    mpc.terms.base_terminal.enabled = true;   // as scenarios/mpc_reach_wall.yaml: the base gets to the plan's end
    // The mock starts in joint-position mode at zero: command the start posture.
    const hal::ArmVector q0 = opt_.arm_q ? *opt_.arm_q : ToArm(mpc.default_joints_rad);
    robot_.SetArmPosition(q0);
    hal::Commands c0;
    c0.arm = hal::ArmCommand{};
    c0.arm->mode = hal::ArmMode::kJointPosition;
    c0.arm->position_rad = q0;
    EXPECT_EQ(robot_.Write(c0), hal::Status::kOk);
    arm_q = q0;
    robot_.SetLaserRanges(opt_.laser_ranges);
    est.pose = opt_.start;
    mgr = std::make_unique<Manager>(manager_client_, station_client_, test::Robot(),
                                    opt_.with_model ? opt_.model.get() : nullptr, mpc,
                                    control::WholeBodyControllerParams{}, opt_.params,
                                    [this](double t) { return est.At(t); });
    modes.push_back(mgr->mode());
  }

  void Add(ManagedTask t) {
    mgr->AddTask(std::move(t));
    history.push_back({mgr->tasks().back().status});
  }

  double Now() const { return robot_.Now(); }

  void Tick() {
    robot_.Advance(kDt);
    if (opt_.kinematic_base) est.Drive(robot_.LastWheelCommand(), geometry_, kDt);
    mgr->Tick(robot_.Now());
    hal::Readings r;
    observer_.Read(r);
    if (r.arm) arm_q = r.arm->position_rad;
    Record();
  }
  // Ticks until `done` holds (checked after every tick); false after max_s.
  bool RunUntil(const std::function<bool()>& done, double max_s) {
    const double t_end = Now() + max_s;
    while (Now() < t_end - 1e-9) {
      Tick();
      if (done()) return true;
    }
    return false;
  }
  void RunFor(double s) { RunUntil([] { return false; }, s); }
  bool RunUntilDone(double max_s) { return RunUntil([this] { return mgr->Done(); }, max_s); }
  bool RunUntilMode(Mode m, double max_s) { return RunUntil([this, m] { return mgr->mode() == m; }, max_s); }

  void Pause() { mgr->Pause(Now()); Record(); }
  void Resume() { mgr->Resume(Now()); Record(); }
  void Skip() { mgr->Skip(Now()); Record(); }
  void Abort() { mgr->Abort(Now()); Record(); }
  void EmergencyStop() { mgr->EmergencyStop(Now()); Record(); }

  void Record() {
    const auto& tasks = mgr->tasks();
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const TaskStatus now = tasks[i].status, before = history[i].back();
      if (now == before) continue;
      // Started and ended within one tick (a failure at the start): its start
      // time shows it was active in between.
      if (before == TaskStatus::kPending && now != TaskStatus::kActive && tasks[i].t_start_s >= 0.0)
        history[i].push_back(TaskStatus::kActive);
      const TaskStatus from = history[i].back();
      if (from != before) {
        EXPECT_TRUE(CanTransition(before, from));
      }
      EXPECT_TRUE(CanTransition(from, now)) << "task " << tasks[i].id << ": " << task_interface::ToString(from)
                                              << " -> " << task_interface::ToString(now);
      history[i].push_back(now);
    }
    if (mgr->mode() != modes.back()) modes.push_back(mgr->mode());
  }

  // Task i failed with a reason that contains `reason_part`.
  const ManagedTask& ExpectFailed(const std::string& reason_part, int i = 0) const {
    const ManagedTask& t = task(i);
    EXPECT_EQ(t.status, TaskStatus::kFailed);
    EXPECT_TRUE(Contains(t.reason, reason_part)) << t.reason;
    return t;
  }

  bool Seen(Mode m) const { return std::find(modes.begin(), modes.end(), m) != modes.end(); }
  bool Logged(const std::string& part) const {
    for (const auto& e : mgr->events())
      if (Contains(e.what, part)) return true;
    return false;
  }
  const ManagedTask& task(int i) const { return mgr->tasks().at(i); }
  // The manager's event log, for failure messages.
  std::string Events() const {
    std::ostringstream s;
    s << "\nevents (mode " << ToString(mgr->mode()) << ", base " << est.pose.x_m << " " << est.pose.y_m << " "
      << est.pose.yaw_rad << "):";
    for (const auto& e : mgr->events()) s << "\n  " << e.t_s << " s: " << e.what;
    return s.str();
  }

  // Wheels at rest, the arm commanded to hold its position in joint-position mode.
  void ExpectSafeStop(const std::string& where) const {
    SCOPED_TRACE(where);
    for (int i = 0; i < hal::kNumWheels; ++i) EXPECT_EQ(robot_.LastWheelCommand().velocity_radps[i], 0.0) << "wheel " << i;
    EXPECT_EQ(robot_.LastArmCommand().mode, hal::ArmMode::kJointPosition);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(robot_.LastArmCommand().position_rad[j], arm_q[j], 1e-6) << "joint " << j;
  }

  hal::MockRobot& robot() { return robot_; }
  const ManagerParams& params() const { return opt_.params; }
  const common::BuildingModel& model() const { return *opt_.model; }

  FakeEstimator est;
  std::unique_ptr<Manager> mgr;
  std::vector<std::vector<TaskStatus>> history;   // per task: its statuses in order
  std::vector<Mode> modes;                         // the manager's modes in order (no repeats)
  hal::ArmVector arm_q{};                          // the arm's latest reported position

 private:
  RigOptions opt_;
  hal::MockRobot robot_;
  SilentLaserHead silent_;
  hal::Multiplexer mux_;
  hal::RobotInterface& manager_client_;
  hal::RobotInterface& station_client_;
  hal::RobotInterface& observer_;
  common::BaseGeometry geometry_;
};

// The rest state the manager computes for a task (the same solve as
// Manager::StartTask): the base pose and joints the MPC comes to rest at.
mpc::StateVector RestState(const fine_localization::TaskGeometry& g, const ManagerParams& p = FastParams()) {
  const common::RobotModel& robot = test::Robot();
  std::array<Eigen::Matrix3d, 3> R_flange_lds;
  for (int i = 0; i < 3; ++i) R_flange_lds[i] = robot.FixedTransform("flange", "lds_" + std::to_string(i)).R;
  mpc::Pose goal;
  goal.p = g.point_m + p.pre_pose_standoff_m * g.wall_normal;
  goal.q = Eigen::Quaterniond(fine_localization::HeadOrientation(g, R_flange_lds)).normalized();
  const mpc::MpcParams mp;
  const mpc::WholeBodyModel model(robot);
  const Eigen::Vector3d base_guess = g.point_m + p.rest_base_distance_m * g.wall_normal;
  const mpc::StateVector guess = mpc::MakeState(base_guess.x(), base_guess.y(),
                                                std::atan2(-g.wall_normal.y(), -g.wall_normal.x()),
                                                mp.posture_joints_rad);
  const mpc::ApproachResult r = mpc::ApproachState(model, mp, goal, guess);
  EXPECT_TRUE(r.ok) << r.message;
  return r.x;
}

Pose2 BaseOf(const mpc::StateVector& x) { return {x[mpc::kIx], x[mpc::kIy], x[mpc::kItheta]}; }
hal::ArmVector JointsOf(const mpc::StateVector& x) {
  hal::ArmVector q;
  for (int j = 0; j < 6; ++j) q[j] = x[mpc::kIq + j];
  return q;
}

// A rig standing at the rest pose of WallPoint(), frozen; the arm at the rest
// joints (the approach is reached at once) unless `arm_q` is given.
RigOptions AtRestPose(std::optional<hal::ArmVector> arm_q = std::nullopt) {
  RigOptions o;
  const mpc::StateVector x = RestState(WallPoint());
  o.start = BaseOf(x);
  o.kinematic_base = false;
  o.arm_q = arm_q ? *arm_q : JointsOf(x);
  return o;
}

hal::ArmVector DefaultJoints() { return ToArm(mpc::MpcParams{}.default_joints_rad); }

// ===========================================================================
// Nominal sequences.

TEST(ManagerNominal, NavigateTaskPlansDrivesAndArrives) {
  Rig rig;
  rig.Add(NavigateTask("goal", {5.0, 3.5, 0.5}));
  ASSERT_TRUE(rig.RunUntilDone(40.0)) << "mode " << ToString(rig.mgr->mode());
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
  EXPECT_TRUE(rig.task(0).reason.empty());
  const std::vector<Mode> expected{Mode::kIdle, Mode::kPlanning, Mode::kNavigating, Mode::kStopped, Mode::kDone};
  EXPECT_EQ(rig.modes, expected);
  EXPECT_EQ(rig.history[0], (std::vector<TaskStatus>{TaskStatus::kPending, TaskStatus::kActive, TaskStatus::kDone}));
  EXPECT_NEAR(rig.est.pose.x_m, 5.0, rig.params().goal_position_tolerance_m + 1e-6);
  EXPECT_NEAR(rig.est.pose.y_m, 3.5, rig.params().goal_position_tolerance_m + 1e-6);
  EXPECT_LE(rig.task(0).t_start_s, rig.task(0).t_end_s);
  rig.RunFor(0.1);
  rig.ExpectSafeStop("after all tasks");
}

// A goal heading of exactly 180 deg aborted the program inside OMPL (its SO(2)
// bounds are [-pi, pi)), and a start facing 180 deg could not be planned from.
// The same half turn given in another turn (540 deg) is the same goal. The base
// arrives within the navigator's goal tolerances, in position and heading.
TEST(ManagerNominal, NavigateTaskToAHalfTurnHeadingArrives) {
  for (const auto& [start_yaw, goal_yaw] : {std::pair{0.0, M_PI}, std::pair{M_PI, 540.0 * M_PI / 180.0}}) {
    SCOPED_TRACE(testing::Message() << "start yaw " << start_yaw << ", goal yaw " << goal_yaw);
    RigOptions o;
    o.start = {2.0, 3.0, start_yaw};
    Rig rig(o);
    rig.Add(NavigateTask("west", {5.0, 3.5, goal_yaw}));
    EXPECT_EQ(rig.task(0).base_goal.yaw_rad, M_PI) << "wrapped to (-pi, pi] when added";
    ASSERT_TRUE(rig.RunUntilDone(40.0)) << "mode " << ToString(rig.mgr->mode());
    EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
    EXPECT_TRUE(rig.Seen(Mode::kNavigating));
    EXPECT_LE(std::hypot(rig.est.pose.x_m - 5.0, rig.est.pose.y_m - 3.5), rig.params().goal_position_tolerance_m + 1e-6);
    EXPECT_LE(std::abs(common::WrapAngle(rig.est.pose.yaw_rad - M_PI)), rig.params().goal_yaw_tolerance_rad + 1e-6);
  }
}

// A NaN or infinite navigation goal is refused where it is handed over, with
// the task named; nothing is queued.
TEST(ManagerFailure, NonFiniteNavigationGoalIsRefusedWhenAdded) {
  Rig rig;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Pose2& bad : {Pose2{5.0, 3.0, nan}, Pose2{5.0, 3.0, inf}, Pose2{5.0, 3.0, -inf}, Pose2{nan, 3.0, 0.0}}) {
    try {
      rig.mgr->AddTask(NavigateTask("bad_goal", bad));
      ADD_FAILURE() << "accepted (" << bad.x_m << ", " << bad.y_m << ", " << bad.yaw_rad << ")";
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(Contains(e.what(), "bad_goal")) << e.what();
      EXPECT_TRUE(Contains(e.what(), "must be finite")) << e.what();
    }
  }
  EXPECT_TRUE(rig.mgr->tasks().empty());
}

TEST(ManagerNominal, ReachTaskApproachesHoldsAndIsDone) {
  Rig rig(AtRestPose());
  rig.Add(ReachTask("reach", WallPoint()));
  ASSERT_TRUE(rig.RunUntilDone(30.0)) << "mode " << ToString(rig.mgr->mode());
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
  const std::vector<Mode> expected{Mode::kIdle,    Mode::kPlanning, Mode::kApproaching,
                                   Mode::kHolding, Mode::kStopped,  Mode::kDone};
  EXPECT_EQ(rig.modes, expected) << "navigating lasts less than a tick: the tool starts at its pre-pose";
  EXPECT_TRUE(rig.Logged("approach reached"));
  EXPECT_GE(rig.task(0).reach_error_m, 0.0);
  EXPECT_LT(rig.task(0).reach_error_m, rig.params().motion.reached_position_m);
  ASSERT_TRUE(rig.task(0).T_building_tool_goal);
  rig.RunFor(0.1);
  rig.ExpectSafeStop("after all tasks");
}

TEST(ManagerNominal, MarkTaskWithoutHalMarksAndStows) {
  Rig rig(AtRestPose());
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/false));
  ASSERT_TRUE(rig.RunUntilDone(60.0)) << "mode " << ToString(rig.mgr->mode());
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
  const std::vector<Mode> expected{Mode::kIdle,    Mode::kPlanning, Mode::kApproaching,
                                   Mode::kStation, Mode::kStopped,  Mode::kDone};
  EXPECT_EQ(rig.modes, expected);
  ASSERT_EQ(rig.task(0).marks.size(), 1u);
  EXPECT_TRUE(rig.task(0).marks[0].ok);
  EXPECT_FALSE(rig.task(0).hal_result) << "hal: false";
  // Stowed: the arm ends in the MPC's default (navigation) posture.
  const hal::ArmVector stow = DefaultJoints();
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(std::remainder(rig.arm_q[j] - stow[j], 2 * M_PI), 0.0, 1e-6) << "joint " << j;
  rig.RunFor(0.1);
  rig.ExpectSafeStop("after all tasks");
}

// The real simulator, ground truth as the estimate (mission.cpp's
// `localization: truth`), LiDAR off: a reach task at the hall's point A from
// 2 m away goes planning -> navigating -> approaching -> holding -> done.
TEST(ManagerNominal, ReachTaskInSimulationGoesThroughEveryMotionMode) {
  const common::RobotModel& robot = test::Robot();
  sim::SimParams sp;
  sp.sensors.lidar_enabled = false;
  sim::StartPose start;
  start.x_m = 2.0;
  start.y_m = 2.0;
  start.yaw_rad = -M_PI / 2;
  const auto world = test::HallWorld();
  sim::SimRobot sim(robot, test::Drives(), world, sp, start, 21);
  ASSERT_EQ(sim.Configure(), hal::Status::kOk);
  ASSERT_EQ(sim.Activate(), hal::Status::kOk);
  hal::Multiplexer mux(sim);
  const EstimateSource truth = test::GroundTruthEstimate(sim);
  // As scenarios/mpc_reach_wall.yaml tunes the MPC.
  mpc::MpcParams mp;
  mp.terms.ee_tracking.weights << 1, 1, 1, 4, 4, 4;
  mp.terms.ee_terminal.weights << 1, 1, 1, 4, 4, 4;
  mp.terms.base_terminal.enabled = true;
  ManagerParams params;
  params.reach_hold_s = 0.5;
  Manager mgr(mux.NewClient("manager"), mux.NewClient("station"), robot, &test::HallSite().model, mp,
              control::WholeBodyControllerParams{}, params, truth);
  // The task as mission.cpp builds it: resolved by the task interface at point A.
  const auto& A = test::HallSite().reference_points.at("A");
  std::array<Eigen::Matrix3d, 3> R_flange_lds;
  for (int k = 0; k < 3; ++k) R_flange_lds[k] = robot.FixedTransform("flange", "lds_" + std::to_string(k)).R;
  const task_interface::TaskInterface ti(test::HallSite().model, R_flange_lds);
  task_interface::TaskSpec spec;
  spec.id = "reach_A";
  spec.type = task_interface::TaskType::kReach;
  spec.component = A.component;
  spec.position_m = A.point_m;
  spec.lateral_reference = A.lateral_reference;
  spec.hal = false;
  const task_interface::Resolution res = ti.Resolve(spec);
  ASSERT_TRUE(res.task) << res.reason;
  ManagedTask task = ReachTask("reach_A", res.task->geometry);
  mgr.AddTask(task);

  const int steps = static_cast<int>(std::lround(0.01 / sim.timestep_s()));
  std::vector<Mode> modes{mgr.mode()};
  std::vector<TaskStatus> statuses{mgr.tasks()[0].status};
  while (!mgr.Done() && sim.Now() < 40.0) {
    for (int s = 0; s < steps; ++s) sim.Step();
    mgr.Tick(sim.Now());
    if (mgr.mode() != modes.back()) modes.push_back(mgr.mode());
    const TaskStatus st = mgr.tasks()[0].status;
    if (st != statuses.back()) {
      EXPECT_TRUE(CanTransition(statuses.back(), st));
      statuses.push_back(st);
    }
  }
  ASSERT_TRUE(mgr.Done()) << "mode " << ToString(mgr.mode()) << " at " << sim.Now() << " s";
  const ManagedTask& t = mgr.tasks()[0];
  EXPECT_EQ(t.status, TaskStatus::kDone) << t.reason;
  const std::vector<Mode> expected{Mode::kIdle,    Mode::kPlanning, Mode::kNavigating, Mode::kApproaching,
                                   Mode::kHolding, Mode::kStopped,  Mode::kDone};
  EXPECT_EQ(modes, expected);
  EXPECT_EQ(statuses, (std::vector<TaskStatus>{TaskStatus::kPending, TaskStatus::kActive, TaskStatus::kDone}));
  // The tool at its target (ground truth), the robot at rest afterwards.
  ASSERT_TRUE(t.T_building_tool_goal);
  EXPECT_LT((sim.Truth().T_building_ee.translation() - t.T_building_tool_goal->p).norm(), 0.02);
  for (int i = 0; i < 100; ++i) {
    for (int s = 0; s < steps; ++s) sim.Step();
    mgr.Tick(sim.Now());
  }
  EXPECT_LT(sim.Truth().v_building_base_mps.head<2>().norm(), 0.01);
  EXPECT_TRUE(sim.contacts().empty());
}

// ===========================================================================
// Failure paths: a safe stop and a reason, and the manager goes on.

TEST(ManagerFailure, GoalWalledInFailsAfterTheNoPathTimeout) {
  RigOptions o;
  o.model = Room(AddClosedCell);
  Rig rig(o);
  rig.Add(NavigateTask("walled_in", {6.5, 4.5, 0.0}));
  rig.Add(NavigateTask("next", {3.0, 2.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.task(0).status != TaskStatus::kActive && rig.Now() > 0.05; }, 10.0));
  const ManagedTask& t = rig.ExpectFailed("no path");
  EXPECT_GE(t.t_end_s - t.t_start_s, rig.params().no_path_timeout_s) << "the manager waits for a path first";
  EXPECT_TRUE(rig.Logged("no path: no_path"));
  EXPECT_TRUE(rig.Logged("safe stop: no path"));
  EXPECT_FALSE(rig.Seen(Mode::kNavigating)) << "never moved";
  EXPECT_EQ(rig.mgr->mode(), Mode::kStopped);
  rig.ExpectSafeStop("after the failure");
  // The next task is reachable and gets done.
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(1).status, TaskStatus::kDone) << rig.task(1).reason;
}

TEST(ManagerFailure, GoalInsideAnObstacleFailsAfterTheNoPathTimeout) {
  RigOptions o;
  o.model = Room(AddBlock);
  Rig rig(o);
  rig.Add(NavigateTask("in_block", {1.5, 4.5, 0.0}));
  // While it waits for a path the robot stands still.
  rig.RunFor(1.0);
  EXPECT_EQ(rig.mgr->mode(), Mode::kPlanning);
  EXPECT_EQ(rig.task(0).status, TaskStatus::kActive);
  rig.ExpectSafeStop("waiting for a path");
  ASSERT_TRUE(rig.RunUntilDone(10.0));
  rig.ExpectFailed("no path to the approach pose: invalid_goal");
  rig.ExpectSafeStop("after the failure");
}

// The no-path timeout is per task: a task that follows a skipped, path-less one
// gets its own wait.
TEST(ManagerFailure, NoPathTimeoutStartsAfreshForEveryTask) {
  RigOptions o;
  o.model = Room(AddClosedCell);
  Rig rig(o);
  rig.Add(NavigateTask("walled_in_1", {6.5, 4.5, 0.0}));
  rig.Add(NavigateTask("walled_in_2", {6.6, 4.4, 0.0}));
  rig.RunFor(1.9);   // just short of the timeout
  ASSERT_EQ(rig.task(0).status, TaskStatus::kActive);
  rig.Skip();
  ASSERT_TRUE(rig.RunUntilDone(10.0));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
  const ManagedTask& t = rig.task(1);
  EXPECT_EQ(t.status, TaskStatus::kFailed);
  EXPECT_TRUE(Contains(t.reason, "no path")) << t.reason;
  EXPECT_GE(t.t_end_s - t.t_start_s, rig.params().no_path_timeout_s);
}

// A pause while waiting for a path does not use up the wait: after the resume
// the manager re-plans and waits the full timeout again.
TEST(ManagerOperator, PauseWhileWaitingForAPath) {
  RigOptions o;
  o.model = Room(AddClosedCell);
  Rig rig(o);
  rig.Add(NavigateTask("walled_in", {6.5, 4.5, 0.0}));
  rig.RunFor(1.0);
  ASSERT_EQ(rig.mgr->mode(), Mode::kPlanning);
  rig.Pause();
  rig.RunFor(3.0);   // longer than the no-path timeout
  EXPECT_EQ(rig.task(0).status, TaskStatus::kActive);
  rig.ExpectSafeStop("paused");
  rig.Resume();
  const double t_resume = rig.Now();
  ASSERT_TRUE(rig.RunUntilDone(10.0)) << rig.Events();
  EXPECT_EQ(rig.task(0).status, TaskStatus::kFailed);
  EXPECT_TRUE(Contains(rig.task(0).reason, "no path")) << rig.task(0).reason;
  EXPECT_GE(rig.task(0).t_end_s - t_resume, rig.params().no_path_timeout_s);
  rig.ExpectSafeStop("after the failure");
}

TEST(ManagerFailure, TargetOutOfReachFailsAtTheStart) {
  Rig rig;
  rig.Add(ReachTask("too_high", WallPoint(2.9)));
  rig.Add(NavigateTask("next", {3.0, 3.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.task(0).status != TaskStatus::kPending &&
                                        rig.task(0).status != TaskStatus::kActive; }, 1.0));
  rig.ExpectFailed("target out of reach");
  EXPECT_EQ(rig.mgr->mode(), Mode::kStopped);
  rig.ExpectSafeStop("after the failure");
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(1).status, TaskStatus::kDone) << rig.task(1).reason;
}

TEST(ManagerFailure, BlockedRestPoseFailsAtTheStart) {
  RigOptions o;
  // A box where the base would stand for the task.
  o.model = Room([](common::BuildingModel& m) { AddBox(m, "crate", ComponentKind::kOther, {3.6, 0.7, 0}, {4.4, 1.2, 0.6}); });
  Rig rig(o);
  rig.Add(ReachTask("blocked", WallPoint()));
  ASSERT_TRUE(rig.RunUntilDone(2.0));
  rig.ExpectFailed("blocked in the map");
  rig.ExpectSafeStop("after the failure");
}

TEST(ManagerFailure, MarkWithoutABuildingModelFails) {
  RigOptions o;
  o.with_model = false;
  Rig rig(o);
  rig.Add(MarkTask("mark", WallPoint(), true));
  ASSERT_TRUE(rig.RunUntilDone(2.0));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kFailed);
  EXPECT_TRUE(Contains(rig.task(0).reason, "needs the building model")) << rig.task(0).reason;
  rig.ExpectSafeStop("after the failure");
}

TEST(ManagerFailure, EstimatorNeverReadyFailsEachTaskAfterTheStartupWait) {
  Rig rig;
  rig.est.available = false;
  rig.Add(NavigateTask("a", {5.0, 3.0, 0.0}));
  rig.Add(ReachTask("b", WallPoint()));
  // Waiting: the robot holds, the task has not even started.
  rig.RunFor(0.5);
  EXPECT_EQ(rig.task(0).status, TaskStatus::kPending);
  rig.ExpectSafeStop("waiting for the estimator");
  ASSERT_TRUE(rig.RunUntilDone(10.0));
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(rig.task(i).status, TaskStatus::kFailed) << rig.task(i).id;
    EXPECT_EQ(rig.task(i).reason, "estimator lost: no estimate") << rig.task(i).id;
  }
  EXPECT_GE(rig.task(0).t_end_s, rig.params().estimator_startup_s);
  EXPECT_GE(rig.task(1).t_end_s - rig.task(0).t_end_s, rig.params().estimator_startup_s)
      << "the next task gets its own wait";
  EXPECT_FALSE(rig.Seen(Mode::kNavigating));
  rig.ExpectSafeStop("after the failures");
}

TEST(ManagerFailure, EstimatorLostMidTaskFailsAfterTheGracePeriod) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
  rig.Add(NavigateTask("b", {3.0, 2.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.05; }, 10.0));
  rig.est.sigma_m = 0.5;   // the estimate degrades: sigma 500 mm
  const double t_lost = rig.Now();
  rig.RunFor(0.3);         // within the grace period: standing still, the task still on
  EXPECT_EQ(rig.task(0).status, TaskStatus::kActive);
  rig.ExpectSafeStop("riding out a bad estimate");
  ASSERT_TRUE(rig.RunUntil([&] { return rig.task(0).status != TaskStatus::kActive; }, 2.0));
  const ManagedTask& t = rig.ExpectFailed("estimator lost: position sigma 500.0 mm");
  EXPECT_GE(t.t_end_s - t_lost, rig.params().estimator_grace_s);
  rig.ExpectSafeStop("after the failure");
  // The estimate comes back: the next task runs.
  rig.est.sigma_m = 0.002;
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(1).status, TaskStatus::kDone) << rig.task(1).reason;
}

TEST(ManagerFailure, ShortEstimatorDropoutIsRiddenOutStandingStill) {
  Rig rig;
  rig.Add(NavigateTask("a", {5.0, 3.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.05; }, 10.0));
  rig.est.available = false;
  rig.RunFor(0.3);   // shorter than the grace period
  EXPECT_EQ(rig.task(0).status, TaskStatus::kActive);
  EXPECT_EQ(rig.est.v_mps, 0.0);
  rig.ExpectSafeStop("during the dropout");
  rig.est.available = true;
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
}

TEST(ManagerFailure, HalWithoutALateralReferenceIsRefused) {
  RigOptions o = AtRestPose();
  o.model = LoneWall();
  Rig rig(o);
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/true));
  ASSERT_TRUE(rig.RunUntilDone(60.0)) << "mode " << ToString(rig.mgr->mode());
  const ManagedTask& t = rig.ExpectFailed("HAL refused: unconstrained");
  ASSERT_TRUE(t.hal_result);
  EXPECT_EQ(t.hal_result->status, fine_localization::HalStatus::kUnconstrained);
  EXPECT_TRUE(t.marks.empty()) << "no dot after a refused HAL";
  EXPECT_TRUE(rig.Seen(Mode::kStation));
  rig.ExpectSafeStop("after the failure");
}

TEST(ManagerFailure, SilentLaserHeadFailsTheStation) {
  RigOptions o = AtRestPose();
  o.silent_laser = true;
  Rig rig(o);
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/true));
  ASSERT_TRUE(rig.RunUntilDone(60.0));
  rig.ExpectFailed("laser head did not answer");
  rig.ExpectSafeStop("after the failure");
}

TEST(ManagerFailure, StationTimeout) {
  RigOptions o = AtRestPose();
  o.params.station_timeout_s = 1.0;
  Rig rig(o);
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/true));
  ASSERT_TRUE(rig.RunUntilDone(30.0));
  const ManagedTask& t = rig.task(0);
  EXPECT_EQ(t.status, TaskStatus::kFailed);
  EXPECT_EQ(t.reason, "station work timed out");
  rig.ExpectSafeStop("after the failure");
}

TEST(ManagerFailure, ApproachTimeout) {
  // The base stands at the approach pose, 0.6 m short of the rest pose: the
  // switch to end-effector tracking waits for the base, longer than the
  // approach may take.
  RigOptions o = AtRestPose(DefaultJoints());
  const Pose2 rest = o.start;
  o.start = {rest.x_m - o.params.final_straight_m * std::cos(rest.yaw_rad),
             rest.y_m - o.params.final_straight_m * std::sin(rest.yaw_rad), rest.yaw_rad};
  o.params.approach_timeout_s = 1.0;
  o.params.motion.switch_timeout_s = 5.0;
  Rig rig(o);
  rig.Add(ReachTask("reach", WallPoint()));
  ASSERT_TRUE(rig.RunUntilDone(30.0));
  rig.ExpectFailed("approach timed out");
  EXPECT_TRUE(rig.Seen(Mode::kApproaching));
  rig.ExpectSafeStop("after the failure");
}

// The tool within ee_tracking_switch_distance_m of its target while the base has far to
// drive (in a building: a re-plan round a wall, the straight line through it):
// the approach's time limit starts at the end of the base plan it follows, not
// at the switch (paper_simplified_model run26/C timed out 1.3 m short).
TEST(ManagerFailure, AnEarlyApproachIsTimedFromTheEndOfItsBasePlan) {
  RigOptions o;                            // 3 m from the task's rest pose, driving
  o.params.ee_tracking_switch_distance_m = 50.0;     // the tool counts as close from the start
  o.params.approach_max_plan_left_s = 1e3;
  o.params.approach_timeout_s = 3.0;
  Rig rig(o);
  rig.Add(ReachTask("reach", WallPoint()));
  ASSERT_TRUE(rig.RunUntilMode(Mode::kApproaching, 20.0)) << rig.Events();
  const double t_switch = rig.Now();
  const double plan_end_s = rig.mgr->navigator().trajectory().end_time_s() + rig.mgr->motion().plan_delay_s();
  ASSERT_GT(plan_end_s - t_switch, 2.0 * o.params.approach_timeout_s) << "the approach starts long before the base arrives";
  // The frozen arm keeps the tool short of its pre-pose, and the base creeps
  // on, improving it faster than the stall test: the approach times out, but
  // not before the base plan's end plus the limit (the navigator's trajectory
  // ends before the final straight to the rest pose: a lower bound).
  ASSERT_TRUE(rig.RunUntilDone(60.0)) << rig.Events();
  rig.ExpectFailed("approach timed out");
  EXPECT_GE(rig.task(0).t_end_s, plan_end_s + o.params.approach_timeout_s - 1e-9) << rig.Events();
  rig.ExpectSafeStop("after the failure");
}

// The tool-distance switch waits until no more than approach_max_plan_left_s
// of the base plan is left; the plan's end switches in any case.
TEST(ManagerNominal, TheToolDistanceSwitchWaitsForTheEndOfTheBasePlan) {
  RigOptions o;
  o.params.ee_tracking_switch_distance_m = 50.0;
  o.params.approach_max_plan_left_s = 5.0;   // above shape_arm_before_end_s (3 s)
  Rig rig(o);
  rig.Add(ReachTask("reach", WallPoint()));
  ASSERT_TRUE(rig.RunUntilMode(Mode::kNavigating, 10.0)) << rig.Events();
  const double t_navigating = rig.Now();
  ASSERT_TRUE(rig.RunUntilMode(Mode::kApproaching, 30.0)) << rig.Events();
  const double plan_left_s = rig.mgr->navigator().trajectory().end_time_s() + rig.mgr->motion().plan_delay_s() - rig.Now();
  EXPECT_GT(rig.Now() - t_navigating, 1.0) << "not at once, though the tool is within ee_tracking_switch_distance_m";
  EXPECT_LE(plan_left_s, o.params.approach_max_plan_left_s + kDt + 1e-9);
  EXPECT_GT(plan_left_s, o.params.approach_max_plan_left_s - 2 * kDt) << "switched by the tool's distance, not the plan's end";
  ASSERT_TRUE(rig.RunUntilDone(60.0)) << rig.Events();
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
}

// A mark approach that creeps (the frozen arm holds the tool about 1 cm from its
// pre-pose, the stall test set too slow to fire) times out close to the goal:
// handed over to the station's IK, which finishes the mark; farther than
// approach_timeout_handover_m it fails instead.
RigOptions CreepingMarkApproach(double handover_m) {
  RigOptions o = AtRestPose();
  (*o.arm_q)[0] += 0.015;   // ~1 cm of tool at the arm's reach
  o.params.approach_timeout_s = 1.0;
  o.params.motion.stall_window_s = 30.0;
  o.params.approach_timeout_handover_m = handover_m;
  return o;
}

TEST(ManagerFailure, CloseMarkApproachThatTimesOutIsHandedToTheStation) {
  Rig rig(CreepingMarkApproach(0.02));
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/false));
  ASSERT_TRUE(rig.RunUntilDone(60.0));
  EXPECT_TRUE(rig.Logged("approach timed out")) << "the hand-over is logged";
  EXPECT_GT(rig.task(0).reach_error_m, rig.params().motion.reached_position_m) << "not reached by the MPC";
  EXPECT_LE(rig.task(0).reach_error_m, 0.02);
  EXPECT_TRUE(rig.Seen(Mode::kStation));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
  ASSERT_EQ(rig.task(0).marks.size(), 1u);
  EXPECT_TRUE(rig.task(0).marks[0].ok);
}

TEST(ManagerFailure, FarMarkApproachThatTimesOutFails) {
  Rig rig(CreepingMarkApproach(0.004));
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/false));
  ASSERT_TRUE(rig.RunUntilDone(60.0));
  rig.ExpectFailed("approach timed out");
  EXPECT_FALSE(rig.Seen(Mode::kStation));
  rig.ExpectSafeStop("after the failure");
}

TEST(ManagerFailure, NavigationTimeout) {
  RigOptions o;
  o.kinematic_base = false;   // the base does not move
  o.params.navigate_timeout_s = 3.0;
  Rig rig(o);
  rig.Add(NavigateTask("stuck", {6.0, 3.0, 0.0}));
  ASSERT_TRUE(rig.RunUntilDone(30.0));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kFailed);
  EXPECT_EQ(rig.task(0).reason, "navigation timed out");
  rig.ExpectSafeStop("after the failure");
}

// The arm reports non-finite joint positions while driving: the whole-body
// motion fails, and the task with it (not later, as a navigation timeout).
TEST(ManagerFailure, MotionFailureWhileNavigatingFailsTheTask) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.05; }, 10.0));
  hal::ArmVector bad = rig.arm_q;
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  rig.robot().SetArmPosition(bad);
  ASSERT_TRUE(rig.RunUntilDone(5.0)) << "mode " << ToString(rig.mgr->mode());
  rig.ExpectFailed("whole-body motion failed: non-finite state");
  // No position to hold: at least the wheels stop.
  for (int i = 0; i < hal::kNumWheels; ++i) EXPECT_EQ(rig.robot().LastWheelCommand().velocity_radps[i], 0.0);
}

// A hold the robot refuses (the arm's position is not finite, so there is no
// position to hold) still stops the wheels: here the estimate drops out at the
// same time, and the manager rides the dropout out standing still.
TEST(ManagerFailure, RefusedHoldStillStopsTheWheels) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.1; }, 10.0));
  hal::ArmVector bad = rig.arm_q;
  bad[0] = std::numeric_limits<double>::quiet_NaN();
  rig.robot().SetArmPosition(bad);
  rig.est.available = false;
  rig.Tick();
  for (int i = 0; i < hal::kNumWheels; ++i) EXPECT_EQ(rig.robot().LastWheelCommand().velocity_radps[i], 0.0);
  rig.RunFor(0.2);
  EXPECT_EQ(rig.est.v_mps, 0.0) << "the base stands";
}

// ===========================================================================
// WholeBodyMotion's stall detection, through the manager and on its own.

TEST(ManagerStall, ReachThatStopsImprovingStallsAndIsHeld) {
  // At the rest pose with the arm frozen in the default posture: the tool never
  // gets closer.
  Rig rig(AtRestPose(DefaultJoints()));
  rig.Add(ReachTask("reach", WallPoint()));
  ASSERT_TRUE(rig.RunUntilDone(30.0));
  const ManagedTask& t = rig.task(0);
  EXPECT_TRUE(rig.Logged("approach stalled"));
  EXPECT_TRUE(rig.Seen(Mode::kHolding));
  EXPECT_EQ(t.status, TaskStatus::kDone) << "a stalled reach is held and reported with its error";
  EXPECT_GT(t.reach_error_m, rig.params().motion.reached_position_m);
}

TEST(ManagerStall, StalledMarkApproachGoesOnToTheStation) {
  Rig rig(AtRestPose(DefaultJoints()));
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/false));
  ASSERT_TRUE(rig.RunUntilDone(60.0));
  EXPECT_TRUE(rig.Logged("approach stalled"));
  EXPECT_TRUE(rig.Seen(Mode::kStation)) << "final positioning by IK in joint-position mode";
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
  ASSERT_EQ(rig.task(0).marks.size(), 1u);
}

struct MotionRig {
  mpc::MpcParams mp;
  WholeBodyMotionParams params;
  std::unique_ptr<WholeBodyMotion> motion;
  BaseState base;
  hal::ArmJointState arm;
  MotionRig() {
    params.switch_timeout_s = 0.5;
    params.alpha_transition_s = 0.5;
    params.settle_s = 0.2;
    params.stall_window_s = 1.0;
    motion = std::make_unique<WholeBodyMotion>(test::Robot(), mp, control::WholeBodyControllerParams{},
                                               params);
    base.T_building_base.R = common::RotZ(0.3);
    base.T_building_base.p = Eigen::Vector3d(2.0, 1.0, 0.0);
    arm.position_rad = ToArm(mp.default_joints_rad);
  }
  mpc::Pose ToolNow() const {
    mpc::JointVector q;
    for (int j = 0; j < 6; ++j) q[j] = arm.position_rad[j];
    common::Rigidd T_pb;
    const mpc::StateVector x = mpc::PlanarStateFromPose(base.T_building_base, q, &T_pb);
    return motion->mpc().model().EePose(x, T_pb);
  }
  // Steps the frozen robot until the status is one of `until`, at most max_s.
  MotionStatus Run(double t0, double max_s, std::vector<MotionStatus> until, hal::Commands* last = nullptr) {
    for (double t = t0; t < t0 + max_s; t += kDt) {
      const hal::Commands c = motion->Step(t, base, arm);
      if (last) *last = c;
      if (std::find(until.begin(), until.end(), motion->status()) != until.end()) break;
    }
    return motion->status();
  }
};

TEST(WholeBodyMotion, ReachOfTheCurrentToolPoseIsReached) {
  MotionRig r;
  r.motion->Reach(r.ToolNow(), {}, 0.0);
  EXPECT_EQ(r.motion->status(), MotionStatus::kReaching);
  EXPECT_EQ(r.Run(0.0, 5.0, {MotionStatus::kReached, MotionStatus::kStalled, MotionStatus::kFailed}),
            MotionStatus::kReached);
  EXPECT_LT(r.motion->ee_error_m(), r.params.reached_position_m);
}

TEST(WholeBodyMotion, ReachThatDoesNotImproveStalls) {
  MotionRig r;
  mpc::Pose goal = r.ToolNow();
  goal.p += Eigen::Vector3d(0.3, -0.2, 0.1);   // the frozen robot never gets there
  r.motion->Reach(goal, {}, 0.0);
  EXPECT_EQ(r.Run(0.0, 10.0, {MotionStatus::kReached, MotionStatus::kStalled, MotionStatus::kFailed}),
            MotionStatus::kStalled);
  EXPECT_GT(r.motion->ee_error_m(), 0.3);
  // A new reach starts over.
  r.motion->Reach(goal, {}, 10.0);
  EXPECT_EQ(r.motion->status(), MotionStatus::kReaching);
}

TEST(WholeBodyMotion, FirstStepAfterAGapStartsTheArmReferenceAtTheMeasurement) {
  // The station held the arm away from the posture (position mode) for 40 s
  // without stepping the motion; the next task's first torque command must not
  // integrate the MPC's joint rates over those 40 s (it did: q_ref jumped by the
  // 0.2 rad anti-windup bound, a 0.1 s velocity spike of joints 3 and 6).
  MotionRig r;
  const std::vector<mpc::BasePlanSample> stand{{0.0, 2.0, 1.0, 0.3}, {100.0, 2.0, 1.0, 0.3}};
  r.motion->TrackBase(stand);
  r.Run(0.0, 0.2, {});
  r.motion->Idle();
  r.arm.position_rad[2] += 0.4;
  r.arm.position_rad[5] -= 0.4;
  r.motion->TrackBase(stand);
  const hal::Commands c = r.motion->Step(40.0, r.base, r.arm);
  ASSERT_TRUE(c.arm);
  const control::ArmControllerParams ap;
  for (int j = 0; j < 6; ++j)   // one period of the slew-limited rate at most
    EXPECT_LE(std::abs(c.arm->position_rad[j] - r.arm.position_rad[j]), ap.max_accel_radps2 * kDt * kDt + 1e-12)
        << "joint " << j + 1;
}

// A skid-steer base that ends a turn in place late must not find the plan's
// drive already under way (it drives off at the wrong heading to catch up and
// cuts the corner). Here the base does not turn at all: the turn runs on time
// (the MPC lags turns by design), then the drive waits; a plan the base keeps
// up with is not delayed.
TEST(WholeBodyMotion, ThePlansDriveWaitsForABaseThatLagsInYaw) {
  MotionRig r;
  std::vector<mpc::BasePlanSample> plan;
  for (int k = 0; k <= 30; ++k) plan.push_back({0.1 * k, 2.0, 1.0, 0.3 + 1.5 * k / 30.0});   // turn 1.5 rad in 3 s
  for (int k = 1; k <= 30; ++k) plan.push_back({3.0 + 0.1 * k, 2.0 + std::cos(1.8) * k / 30.0, 1.0 + std::sin(1.8) * k / 30.0, 1.8});
  r.motion->TrackBase(plan);
  r.Run(0.0, 8.0, {});
  EXPECT_GT(r.motion->plan_delay_s(), 4.5) << "the clock stopped at the start of the drive";
  EXPECT_LT(r.motion->plan_delay_s(), 5.1);
  const Eigen::Vector3d plan_at = mpc::InterpolateBasePlan(plan, 8.0 - kDt - r.motion->plan_delay_s());
  EXPECT_NEAR(plan_at.x(), 2.0, 0.01) << "the drive has not got under way";
  EXPECT_NEAR(plan_at.z(), 1.8, 0.02) << "the turn ran on time";

  r.motion->TrackBase({{8.0, 2.0, 1.0, 0.3}, {9.0, 2.1, 1.0, 0.3}, {20.0, 3.0, 1.0, 0.3}});
  EXPECT_EQ(r.motion->plan_delay_s(), 0.0) << "a new plan starts on time";
  r.Run(8.0, 2.0, {});
  EXPECT_EQ(r.motion->plan_delay_s(), 0.0) << "a drive along the base's heading is not held";
}

// The corner cut after a long drive (paper_simplified_model with concrete at
// wall_west, t = 2508 s: a wheel on the partition). The navigator's plan drives
// 8 m at 0.5 m/s to rest, turns in place by 90 deg, drives on. With the paper's
// cost the base lags the drive by about speed x horizon and its horizon sees the
// turn before the base reaches the corner, so it turns early and rounds the
// corner on its inside. `base_terminal` (on in the mission scenarios) keeps it
// on the checked path. A kinematic base follows the wheel commands.
struct CornerRun {
  double max_off_path_m = 0.0;   // largest distance from the planned polyline
  double turn_short_m = 0.0;     // how far short of the corner the yaw passed 0.1 rad
  double end_error_m = 0.0;      // from the plan's end, 5 s after it
};

CornerRun DriveAroundACorner(const mpc::MpcParams& mp) {
  WholeBodyMotionParams params;
  WholeBodyMotion motion(test::Robot(), mp, control::WholeBodyControllerParams{}, params);
  const Eigen::Vector2d a(2.0, 1.0), corner(10.0, 1.0), b(10.0, 3.0);
  const planning::BaseTrajectory traj = planning::TimeParameterize(
      {{a.x(), a.y(), 0.0}, {corner.x(), corner.y(), M_PI / 2}, {b.x(), b.y(), M_PI / 2}}, planning::BaseLimits{},
      false, 0.0, 0.05);
  std::vector<mpc::BasePlanSample> plan;
  for (const auto& s : traj.samples()) plan.push_back({s.t_s, s.x_m, s.y_m, s.yaw_rad});
  motion.TrackBase(plan);
  FakeEstimator est;
  est.pose = {a.x(), a.y(), 0.0};
  const common::BaseGeometry geometry = common::BaseGeometryFromModel(test::Robot());
  hal::ArmJointState arm;
  arm.position_rad = ToArm(mp.default_joints_rad);
  auto off_path = [&](const Eigen::Vector2d& p) {
    auto seg = [&](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
      const double s = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
      return (p - (u + s * (v - u))).norm();
    };
    return std::min(seg(a, corner), seg(corner, b));
  };
  CornerRun out;
  bool turned = false;
  for (double t = 0.0; t < traj.end_time_s() + 5.0; t += kDt) {
    const estimation::BaseEstimate e = *est.At(t);   // as Manager::WriteMotion hands it on
    BaseState base;
    base.T_building_base = e.T_building_base;
    base.v_building_mps = e.v_building_mps;
    base.omega_building_radps = e.T_building_base.R * e.omega_base_radps;
    const hal::Commands c = motion.Step(t, base, arm);
    EXPECT_NE(motion.status(), MotionStatus::kFailed) << "at " << t << " s";
    if (c.wheels) est.Drive(*c.wheels, geometry, kDt);
    const Eigen::Vector2d p(est.pose.x_m, est.pose.y_m);
    out.max_off_path_m = std::max(out.max_off_path_m, off_path(p));
    if (!turned && est.pose.yaw_rad > 0.1) {
      turned = true;
      out.turn_short_m = corner.x() - p.x();
    }
  }
  EXPECT_TRUE(turned);
  out.end_error_m = (Eigen::Vector2d(est.pose.x_m, est.pose.y_m) - b).norm();
  return out;
}

TEST(WholeBodyMotion, BaseTerminalKeepsALongDriveOnItsPathAtTheCorner) {
  mpc::MpcParams paper;
  mpc::MpcParams terminal = paper;   // as the mission scenarios set it: the base's states only
  terminal.terms.base_terminal.enabled = true;
  terminal.terms.base_terminal.weights << 1, 1, 1, 0, 0, 0, 0, 0, 0;
  const CornerRun p = DriveAroundACorner(paper), t = DriveAroundACorner(terminal);
  std::printf("8 m at 0.5 m/s, then a 90 deg turn in place: paper cost off the path by %.3f m, turns %.3f m short, "
              "ends %.3f m off; with base_terminal %.3f m, %.3f m short, ends %.3f m off\n",
              p.max_off_path_m, p.turn_short_m, p.end_error_m, t.max_off_path_m, t.turn_short_m, t.end_error_m);
  // Measured: paper 0.138 m off the path, turning 0.384 m short; base_terminal
  // 0.023 m and 0.109 m (the manager plans with a 0.1 m footprint margin).
  EXPECT_LT(t.max_off_path_m, 0.04);
  EXPECT_LT(t.turn_short_m, 0.15);
  EXPECT_LT(t.end_error_m, 0.01);
  EXPECT_GT(p.max_off_path_m, 3.0 * t.max_off_path_m) << "the paper's cost cuts the corner";
  EXPECT_GT(p.turn_short_m, 2.0 * t.turn_short_m);
}

TEST(WholeBodyMotion, AStepGapNotAboveTheMpcPeriodIsRefused) {
  WholeBodyMotionParams p;
  p.max_step_gap_s = p.mpc_period_s;   // every step would restart the controller
  try {
    p.Validate();
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "max_step_gap_s")) << e.what();
  }
}

TEST(WholeBodyMotion, NonFiniteStateFailsAndCommandsTheWheelsToRest) {
  MotionRig r;
  r.motion->TrackBase({{0.0, 2.0, 1.0, 0.3}, {5.0, 3.0, 1.5, 0.3}});
  hal::Commands c;
  r.Run(0.0, 0.5, {MotionStatus::kFailed}, &c);
  EXPECT_EQ(r.motion->status(), MotionStatus::kTracking);
  r.arm.position_rad[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(r.Run(0.5, 0.1, {MotionStatus::kFailed}, &c), MotionStatus::kFailed);
  EXPECT_TRUE(Contains(r.motion->failure(), "non-finite")) << r.motion->failure();
  ASSERT_TRUE(c.wheels);
  for (double w : c.wheels->velocity_radps) EXPECT_EQ(w, 0.0);
  EXPECT_FALSE(c.arm);
  // Failed stays failed (and at rest) until a new command.
  r.arm.position_rad[1] = 2.8;
  c = r.motion->Step(0.7, r.base, r.arm);
  EXPECT_EQ(r.motion->status(), MotionStatus::kFailed);
  for (double w : c.wheels->velocity_radps) EXPECT_EQ(w, 0.0);
  r.motion->Idle();
  EXPECT_EQ(r.motion->status(), MotionStatus::kIdle);
}

// ===========================================================================
// Operator commands.

TEST(ManagerOperator, PauseStopsTheRobotAndResumeContinues) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.5, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.1; }, 10.0));
  rig.Pause();
  EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
  rig.ExpectSafeStop("at the pause");
  const Pose2 at = rig.est.pose;
  rig.RunFor(3.0);   // paused for longer than any timeout that could run meanwhile
  EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
  EXPECT_EQ(rig.task(0).status, TaskStatus::kActive);
  EXPECT_NEAR(rig.est.pose.x_m, at.x_m, 1e-3);
  EXPECT_NEAR(rig.est.pose.y_m, at.y_m, 1e-3);
  rig.ExpectSafeStop("while paused");
  rig.Pause();   // a second pause changes nothing
  EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
  rig.Resume();
  EXPECT_EQ(rig.mgr->mode(), Mode::kPlanning) << "re-plans from where it stopped";
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
  EXPECT_TRUE(rig.Logged("paused by the operator"));
  EXPECT_TRUE(rig.Logged("resumed by the operator"));
}

// Pause and resume in every mode a mark or reach task passes through: the robot
// stops, and the task still completes.
TEST(ManagerOperator, PauseAndResumeInEveryMode) {
  struct Case {
    Mode mode;
    bool reach;
  };
  for (const Case c : {Case{Mode::kIdle, false}, Case{Mode::kPlanning, false}, Case{Mode::kApproaching, false},
                       Case{Mode::kStation, false}, Case{Mode::kHolding, true}, Case{Mode::kStopped, false}}) {
    SCOPED_TRACE(ToString(c.mode));
    Rig rig(AtRestPose());
    rig.Add(c.reach ? ReachTask("t", WallPoint()) : MarkTask("t", WallPoint(), false));
    rig.Add(NavigateTask("after", rig.est.pose));   // a second task, so that kStopped comes between tasks
    if (c.mode != Mode::kIdle) {
      ASSERT_TRUE(rig.RunUntilMode(c.mode, 60.0));
    }
    if (c.mode == Mode::kStation) rig.RunFor(1.0);   // into the station work
    rig.Pause();
    EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
    rig.RunFor(0.5);
    rig.ExpectSafeStop("paused");
    EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
    rig.Resume();
    EXPECT_NE(rig.mgr->mode(), Mode::kPaused);
    ASSERT_TRUE(rig.RunUntilDone(60.0)) << "mode " << ToString(rig.mgr->mode());
    EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
    EXPECT_EQ(rig.task(1).status, TaskStatus::kDone) << rig.task(1).reason;
    if (!c.reach) {
      EXPECT_EQ(rig.task(0).marks.size(), 1u);
    }
  }
}

TEST(ManagerOperator, ResumeDuringAShortEstimatorDropoutRidesItOut) {
  Rig rig;
  rig.Add(NavigateTask("a", {5.0, 3.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.05; }, 10.0));
  rig.Pause();
  rig.RunFor(0.5);
  rig.est.available = false;
  rig.Resume();
  EXPECT_EQ(rig.task(0).status, TaskStatus::kActive) << rig.task(0).reason;
  rig.RunFor(0.2);   // shorter than the grace period
  EXPECT_EQ(rig.task(0).status, TaskStatus::kActive) << rig.task(0).reason;
  rig.ExpectSafeStop("no estimate yet");
  rig.est.available = true;
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
}

TEST(ManagerOperator, SkipEndsTheTaskAndTheNextStarts) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
  rig.Add(NavigateTask("b", {3.0, 2.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.1; }, 10.0));
  rig.Skip();
  EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
  EXPECT_EQ(rig.task(0).reason, "skipped by the operator");
  EXPECT_EQ(rig.mgr->mode(), Mode::kStopped);
  rig.ExpectSafeStop("after the skip");
  rig.Skip();   // nothing active between tasks: no effect
  EXPECT_EQ(rig.task(1).status, TaskStatus::kPending);
  ASSERT_TRUE(rig.RunUntil([&] { return rig.task(1).status == TaskStatus::kActive; }, 2.0));
  ASSERT_TRUE(rig.RunUntilDone(40.0)) << rig.Events();
  EXPECT_EQ(rig.task(1).status, TaskStatus::kDone) << rig.task(1).reason;
  EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
}

TEST(ManagerOperator, SkipDuringStationWorkStopsTheArm) {
  Rig rig(AtRestPose());
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/true));
  ASSERT_TRUE(rig.RunUntilMode(Mode::kStation, 30.0));
  rig.RunFor(1.0);
  rig.Skip();
  EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
  rig.ExpectSafeStop("after the skip");
  ASSERT_TRUE(rig.RunUntilDone(5.0));
  rig.ExpectSafeStop("done");
}

// Skipping while paused skips the task, and the robot stays paused: the next
// task waits for the operator's resume.
TEST(ManagerOperator, SkipWhilePausedStaysPaused) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
  rig.Add(NavigateTask("b", {3.0, 2.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.1; }, 10.0));
  rig.Pause();
  rig.Skip();
  EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
  EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
  rig.RunFor(2.0);
  EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
  EXPECT_EQ(rig.task(1).status, TaskStatus::kPending);
  rig.ExpectSafeStop("paused");
  rig.Resume();
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(1).status, TaskStatus::kDone) << rig.task(1).reason;
}

TEST(ManagerOperator, AbortStopsAndSkipsEveryRemainingTask) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
  rig.Add(NavigateTask("b", {3.0, 2.0, 0.0}));
  rig.Add(ReachTask("c", WallPoint()));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.1; }, 10.0));
  rig.Abort();
  EXPECT_TRUE(rig.mgr->Done());
  rig.ExpectSafeStop("at the abort");
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(rig.task(i).status, TaskStatus::kSkipped) << rig.task(i).id;
    EXPECT_EQ(rig.task(i).reason, "aborted by the operator") << rig.task(i).id;
  }
  EXPECT_LT(rig.task(1).t_start_s, 0.0) << "never started";
  // Done for good: the robot holds, commands change nothing.
  rig.Resume();
  rig.Pause();
  rig.Skip();
  rig.RunFor(2.0);
  EXPECT_EQ(rig.mgr->mode(), Mode::kDone);
  rig.ExpectSafeStop("after the abort");
  EXPECT_EQ(rig.history[1], (std::vector<TaskStatus>{TaskStatus::kPending, TaskStatus::kSkipped}));
}

TEST(ManagerOperator, AbortWhilePausedOrInTheStation) {
  {
    Rig rig;
    rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
    ASSERT_TRUE(rig.RunUntilMode(Mode::kNavigating, 10.0));
    rig.Pause();
    rig.Abort();
    EXPECT_TRUE(rig.mgr->Done());
    EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
    rig.RunFor(0.5);
    rig.ExpectSafeStop("aborted while paused");
  }
  {
    Rig rig(AtRestPose());
    rig.Add(MarkTask("mark", WallPoint(), /*hal=*/true));
    ASSERT_TRUE(rig.RunUntilMode(Mode::kStation, 30.0));
    rig.RunFor(1.0);
    rig.Abort();
    EXPECT_TRUE(rig.mgr->Done());
    EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
    rig.RunFor(0.5);
    rig.ExpectSafeStop("aborted in the station");
  }
}

TEST(ManagerOperator, CommandsBeforeTheFirstTask) {
  Rig rig;
  rig.Add(NavigateTask("a", {3.0, 3.0, 0.0}));
  rig.Skip();   // nothing active yet
  EXPECT_EQ(rig.task(0).status, TaskStatus::kPending);
  rig.Pause();
  EXPECT_EQ(rig.mgr->mode(), Mode::kPaused);
  rig.RunFor(1.0);
  EXPECT_EQ(rig.task(0).status, TaskStatus::kPending) << "nothing starts while paused";
  rig.Resume();
  ASSERT_TRUE(rig.RunUntilDone(40.0));
  EXPECT_EQ(rig.task(0).status, TaskStatus::kDone) << rig.task(0).reason;
}

// ===========================================================================
// Task status transitions: every change in every case above is checked against
// CanTransition (Rig::Record); here one run takes tasks down every path.

// ---------------------------------------------------------------------------
// Stops that end the mission (docs/faults.md): the emergency stop, a stop
// signal, an arm joint that does not follow.

TEST(ManagerEmergencyStop, StopsAtOnceEndsTheMissionAndStaysLatched) {
  Rig rig;
  rig.Add(NavigateTask("a", {6.0, 3.0, 0.0}));
  rig.Add(NavigateTask("b", {3.0, 2.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.mgr->mode() == Mode::kNavigating && rig.est.v_mps > 0.1; }, 10.0));
  const double t_stop = rig.Now();
  rig.EmergencyStop();
  // In the same call: the wheels commanded to rest, the arm held where it is.
  rig.ExpectSafeStop("at the emergency stop");
  ASSERT_TRUE(rig.mgr->mission_stop().has_value());
  EXPECT_EQ(rig.mgr->mission_stop()->status, "estop");
  EXPECT_EQ(rig.mgr->mission_stop()->reason, "emergency stop by the operator");
  EXPECT_DOUBLE_EQ(rig.mgr->mission_stop()->t_s, t_stop);
  EXPECT_TRUE(rig.mgr->Done());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(rig.task(i).status, TaskStatus::kSkipped) << rig.task(i).id;
    EXPECT_EQ(rig.task(i).reason, "emergency stop by the operator") << rig.task(i).id;
  }
  ASSERT_FALSE(rig.mgr->stops().empty());
  EXPECT_DOUBLE_EQ(rig.mgr->stops().front().t_s, t_stop);
  // Latched: resume, a second stop and a new task change nothing.
  rig.Resume();
  rig.mgr->Interrupt(rig.Now());
  rig.Add(NavigateTask("c", {5.0, 2.0, 0.0}));
  rig.RunFor(2.0);
  EXPECT_EQ(rig.mgr->mode(), Mode::kDone);
  EXPECT_EQ(rig.mgr->mission_stop()->status, "estop") << "the first stop stands";
  EXPECT_EQ(rig.task(2).status, TaskStatus::kPending) << "a task added after the stop waits";
  rig.ExpectSafeStop("after the emergency stop");
}

TEST(ManagerEmergencyStop, InterruptInTheStationHoldsTheArm) {
  Rig rig(AtRestPose());
  rig.Add(MarkTask("mark", WallPoint(), /*hal=*/true));
  ASSERT_TRUE(rig.RunUntilMode(Mode::kStation, 30.0));
  rig.RunFor(1.0);
  rig.mgr->Interrupt(rig.Now());
  rig.Record();
  ASSERT_TRUE(rig.mgr->mission_stop().has_value());
  EXPECT_EQ(rig.mgr->mission_stop()->status, "interrupted");
  EXPECT_EQ(rig.task(0).status, TaskStatus::kSkipped);
  EXPECT_TRUE(rig.task(0).marks.empty() || !rig.task(0).marks.back().ok) << "no dot after the stop";
  rig.RunFor(0.5);
  rig.ExpectSafeStop("interrupted in the station");
}

TEST(ManagerArmFault, AnArmThatDoesNotFollowEndsTheMission) {
  // The mock's arm does not move in torque mode: at the rest pose with the arm
  // away from the rest state, the approach commands it and it stays. At the
  // watch's defaults that is an arm fault, not a stall.
  RigOptions o = AtRestPose(DefaultJoints());
  o.params.tracking_watch = control::JointTrackingWatchParams{};
  Rig rig(o);
  rig.Add(ReachTask("reach", WallPoint()));
  rig.Add(NavigateTask("next", {3.0, 2.0, 0.0}));
  ASSERT_TRUE(rig.RunUntilDone(30.0)) << rig.Events();
  ASSERT_TRUE(rig.mgr->mission_stop().has_value()) << rig.Events();
  EXPECT_EQ(rig.mgr->mission_stop()->status, "arm_fault");
  const ManagedTask& t = rig.ExpectFailed("arm fault: joint j");
  EXPECT_TRUE(Contains(t.reason, "not following: tracking error")) << t.reason;
  EXPECT_FALSE(rig.Logged("approach stalled")) << "noticed before the stall window ends";
  EXPECT_EQ(rig.task(1).status, TaskStatus::kSkipped) << "the rest of the mission is skipped";
  EXPECT_GE(rig.mgr->tracking_error_max_rad(), o.params.tracking_watch.max_error_rad);
  rig.ExpectSafeStop("after the arm fault");
}

TEST(JointTrackingWatch, APositionErrorMustLastMaxTimeBeforeItIsAFault) {
  control::JointTrackingWatchParams p;
  control::JointTrackingWatch w(p);
  hal::ArmVector q{}, q_ref{};
  q_ref[2] = p.max_error_rad * 1.5;   // j3 lags
  std::optional<control::TrackingFault> f;
  double t = 0.0;
  for (; t < 1.0 && !f; t += kDt) f = w.Update(t, q_ref, q);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->joint, 2);
  EXPECT_EQ(f->kind, control::TrackingFault::Kind::kPosition);
  EXPECT_NEAR(f->t_s - f->since_s, p.max_time_s, kDt + 1e-9);
  EXPECT_TRUE(Contains(f->Describe(), "joint j3 not following: tracking error 0.045 rad")) << f->Describe();
  // An error that drops back below the limit in between starts afresh.
  control::JointTrackingWatch w2(p);
  std::optional<control::TrackingFault> f2;
  for (int k = 0; k < 200 && !f2; ++k) {
    hal::ArmVector lag = q_ref;
    if (k % 20 == 19) lag = q;   // back on track every 0.2 s (< max_time_s)
    f2 = w2.Update(k * kDt, lag, q);
  }
  EXPECT_FALSE(f2.has_value()) << f2->Describe();
  EXPECT_NEAR(w2.max_error_seen_rad(), 1.5 * p.max_error_rad, 1e-12);
}

TEST(JointTrackingWatch, ATorqueTheActuatorDoesNotDeliverIsAFault) {
  control::JointTrackingWatchParams p;
  control::JointTrackingWatch w(p);
  hal::ArmVector q{}, cmd{}, measured{};
  cmd[0] = 3.0 * p.max_torque_error_Nm;   // j1 commanded, nothing measured
  cmd[1] = 5.0;
  measured[1] = 5.0;                      // j2 delivers
  std::optional<control::TrackingFault> f;
  for (double t = 0.0; t < 1.0 && !f; t += kDt) f = w.Update(t, q, q, cmd, measured);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->joint, 0);
  EXPECT_EQ(f->kind, control::TrackingFault::Kind::kTorque);
  EXPECT_TRUE(Contains(f->Describe(), "joint j1 not delivering its torque: 3.00 N m short")) << f->Describe();
  // Without a torque command (position mode) the torque is not judged.
  control::JointTrackingWatch w2(p);
  std::optional<control::TrackingFault> f2;
  for (double t = 0.0; t < 1.0 && !f2; t += kDt) f2 = w2.Update(t, q, q, std::nullopt, measured);
  EXPECT_FALSE(f2.has_value());
}

TEST(JointTrackingWatch, AGapStartsTheHistoryAfresh) {
  control::JointTrackingWatchParams p;
  control::JointTrackingWatch w(p);
  hal::ArmVector q{}, q_ref{};
  q_ref[5] = 2.0 * p.max_error_rad;
  EXPECT_FALSE(w.Update(0.0, q_ref, q));
  EXPECT_FALSE(w.Update(0.1, q_ref, q));
  // 10 s later (the station worked in position mode meanwhile): not 10 s of error.
  EXPECT_FALSE(w.Update(10.0, q_ref, q));
  EXPECT_FALSE(w.Update(10.0 + 0.5 * p.max_time_s, q_ref, q));
  EXPECT_TRUE(w.Update(10.0 + p.max_time_s, q_ref, q));
}

TEST(JointTrackingWatch, ParamsAreValidated) {
  control::JointTrackingWatchParams p;
  p.max_error_rad = 0.0;
  EXPECT_THROW(control::JointTrackingWatch{p}, std::invalid_argument);
  p = {};
  p.max_time_s = -1.0;
  EXPECT_THROW(control::JointTrackingWatch{p}, std::invalid_argument);
  p = {};
  p.max_torque_error_Nm = std::nan("");
  EXPECT_THROW(control::JointTrackingWatch{p}, std::invalid_argument);
}

TEST(ManagerTaskStatus, EveryPathFollowsCanTransition) {
  Rig rig;
  ManagedTask preset = NavigateTask("done", {3.0, 3.0, 0.0});
  preset.status = TaskStatus::kFailed;   // AddTask resets the status
  rig.Add(preset);
  EXPECT_EQ(rig.task(0).status, TaskStatus::kPending);
  rig.Add(ReachTask("failed", WallPoint(2.9)));
  rig.Add(NavigateTask("skipped", {6.0, 3.0, 0.0}));
  rig.Add(NavigateTask("aborted_active", {2.0, 4.0, 0.0}));
  rig.Add(NavigateTask("aborted_pending", {4.0, 4.0, 0.0}));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.task(2).status == TaskStatus::kActive; }, 40.0));
  rig.RunFor(0.5);
  rig.Skip();
  ASSERT_TRUE(rig.RunUntil([&] { return rig.task(3).status == TaskStatus::kActive; }, 5.0));
  rig.RunFor(0.5);
  rig.Abort();
  using S = TaskStatus;
  EXPECT_EQ(rig.history[0], (std::vector<S>{S::kPending, S::kActive, S::kDone}));
  EXPECT_EQ(rig.history[1], (std::vector<S>{S::kPending, S::kActive, S::kFailed}));
  EXPECT_EQ(rig.history[2], (std::vector<S>{S::kPending, S::kActive, S::kSkipped}));
  EXPECT_EQ(rig.history[3], (std::vector<S>{S::kPending, S::kActive, S::kSkipped}));
  EXPECT_EQ(rig.history[4], (std::vector<S>{S::kPending, S::kSkipped}));
  for (int i = 1; i < 5; ++i) EXPECT_FALSE(rig.task(i).reason.empty()) << rig.task(i).id;
  EXPECT_TRUE(rig.task(0).reason.empty());
  // Ended tasks stay ended.
  rig.RunFor(1.0);
  for (std::size_t i = 0; i < rig.history.size(); ++i) EXPECT_LE(rig.history[i].size(), 3u);
}

}  // namespace
}  // namespace waco::manager
