// StationExecutor's moves near the wall: a joint-space move whose line in joint
// space swings the tool through the wall is replaced (a retreat to the standoff
// along the wall's normal, then the joint move), and the tool stays in front of
// the wall once it has retracted. The configuration is one the twin recorded in
// paper_experiment (run7 at B): the stow after the dot touched wall B again.
//
// On hal::MockRobot: in joint-position mode the arm is where it was commanded.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/fixtures.hpp"
#include "waco/hal_iface/mock_robot.hpp"
#include "waco/manager/station_executor.hpp"
#include "waco/mpc/params.hpp"

namespace waco::manager {
namespace {

constexpr double kDt = 0.01;

struct StationRun {
  std::vector<StationExecutor::Event> events;
  StationState state = StationState::kIdle;
  std::string failure;
  double min_tip_clearance_m = 1e9;   // of the marker tip in front of wall B, after the retract
  int marks_ok = 0;
  std::vector<double> q_end;
};

bool Contains(const std::vector<StationExecutor::Event>& ev, const std::string& part) {
  for (const auto& e : ev)
    if (e.what.find(part) != std::string::npos) return true;
  return false;
}

// Base and arm as the twin recorded them in paper_experiment at run7/B, the
// tool at the pre-pose of its dot after the retract (ground truth).
common::Rigidd BaseAtB() {
  common::Rigidd T;
  T.R = Eigen::AngleAxisd(2.0 * std::atan2(0.285534927, 0.958368303), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.p = {12.1856909, 15.2602545, 0.0};
  return T;
}
const std::vector<double> kPrePoseQ{-3.48397161, 4.34746858, 4.74146488, -7.88402248, -41.5774322, 8.26521459};

std::vector<double> NavigationPosture() {
  const auto& q = mpc::MpcParams{}.default_joints_rad;
  return {q.data(), q.data() + q.size()};
}

common::Rigidd T_building_armbase() {
  const common::RobotModel& robot = test::Robot();
  return BaseAtB() * robot.FixedTransform(robot.links()[robot.root_link()].name, "arm_base");
}

double TipClearance(const std::vector<double>& q) {
  return 16.0 - (T_building_armbase() * test::Robot().Chain("arm_base", "ee").Pose(q.data())).p.y();
}

// The mock's arm follows its last position command: started, holding where it is.
void StartWithArmAt(hal::MockRobot& mock, const hal::ArmVector& q0) {
  mock.Configure();
  mock.Activate();
  mock.SetArmPosition(q0);
  hal::Commands hold;
  hal::ArmCommand arm;
  arm.mode = hal::ArmMode::kJointPosition;
  arm.position_rad = q0;
  hold.arm = arm;
  mock.Write(hold);
}

StationRun MarkAtBAndStow(const StationParams& params) {
  hal::MockRobot mock;
  hal::ArmVector q0;
  for (int j = 0; j < 6; ++j) q0[j] = kPrePoseQ[j];
  StartWithArmAt(mock, q0);
  StationExecutor station(mock, test::Robot(), test::HallSite().model, params, std::nullopt);
  station.SetBasePose(BaseAtB());
  MarkJob job;
  job.id = "B/00";
  job.geometry.point_m = {12.55, 16.0, 1.05};
  job.geometry.wall_normal = {0.0, -1.0, 0.0};
  job.geometry.lateral_direction = {1.0, 0.0, 0.0};   // wall_east, B's lateral reference
  station.QueueMark(job);
  station.QueueStow();
  StationRun out;
  std::vector<double> q(6);
  bool retracted = false;
  for (int i = 0; i < 20000 && station.state() != StationState::kDone && station.state() != StationState::kFailed; ++i) {
    const double t = i * kDt;
    station.Tick(t);
    mock.Advance(kDt);
    const auto& cmd = mock.LastArmCommand();
    for (int j = 0; j < 6; ++j) q[j] = cmd.position_rad[j];
    // After the press and the retract to the pre-pose, the tip must stay in front.
    const auto& marks = station.marks();
    const double c = TipClearance(q);
    if (!marks.empty() && marks.back().t_press_end_s > 0.0 && c >= params.mark_pre_pose_standoff_m - 1e-3) retracted = true;
    if (retracted) out.min_tip_clearance_m = std::min(out.min_tip_clearance_m, c);
  }
  out.events = station.events();
  out.state = station.state();
  out.failure = station.failure();
  for (const auto& m : station.marks()) out.marks_ok += m.ok;
  out.q_end = q;
  return out;
}

// A Cartesian move whose tick asks more joint motion than max_ik_step_rad (near
// a wrist singularity; here the limit is set tiny) slows down instead of
// failing; without halvings the same move fails naming the jump.
TEST(StationExecutor, ACartesianMoveSlowsDownRatherThanJumps) {
  StationParams p;
  p.stow_rad = NavigationPosture();
  p.max_ik_step_rad = 0.002;
  p.max_step_halvings = 0;
  const StationRun strict = MarkAtBAndStow(p);
  ASSERT_EQ(strict.state, StationState::kFailed);
  EXPECT_NE(strict.failure.find("jumped"), std::string::npos) << strict.failure;
  p.max_step_halvings = 6;
  const StationRun slowed = MarkAtBAndStow(p);
  ASSERT_EQ(slowed.state, StationState::kDone) << slowed.failure;
  EXPECT_EQ(slowed.marks_ok, 1);
}

// The recorded case: the straight joint line from the pre-pose to the stowed
// posture swings the tip through wall B (the kinematics alone say so), as the
// twin saw: a second touch and a stray dot. The station retreats along the
// wall's normal first, then stows; after the press the tip stays in front.
TEST(StationExecutor, AStowThroughTheWallRetreatsFirst) {
  std::vector<double> stow = NavigationPosture();
  for (int j : {0, 3, 4, 5}) stow[j] = kPrePoseQ[j] + std::remainder(stow[j] - kPrePoseQ[j], 2.0 * M_PI);
  double naive = 1e9;
  std::vector<double> q(6);
  for (int i = 0; i <= 200; ++i) {
    for (int j = 0; j < 6; ++j) q[j] = kPrePoseQ[j] + i / 200.0 * (stow[j] - kPrePoseQ[j]);
    naive = std::min(naive, TipClearance(q));
  }
  ASSERT_LT(naive, 0.0) << "the recorded stow line passes behind the wall's face";

  StationParams p;
  p.stow_rad = NavigationPosture();
  const StationRun r = MarkAtBAndStow(p);
  ASSERT_EQ(r.state, StationState::kDone) << r.failure;
  EXPECT_EQ(r.marks_ok, 1);
  EXPECT_TRUE(Contains(r.events, "stow: the joint path passes the wall, retreat"));
  EXPECT_GT(r.min_tip_clearance_m, p.wall_clearance_m - 1e-3) << "the tip touched wall B after the press";
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(r.q_end[j], stow[j], 1e-9) << "stowed, joint " << j;
}

// Recorded at run18/A (paper_experiment, after HAL, ground truth): the nearest
// IK solution of the pre-pose of dot (1.75, 0, 0.95) leaves a straight approach
// the tracking IK cannot follow (it ran into a joint limit; with random restarts
// it jumped 3 rad). Another solution of the same pre-pose can; the dot is placed.
TEST(StationExecutor, APrePoseWhoseApproachCannotBeTrackedIsSolvedAgain) {
  hal::MockRobot mock;
  const hal::ArmVector q0{-27.7620782, 3.31979478, 0.854338669, -9.32732373, -68.1369852, 30.9324565};
  StartWithArmAt(mock, q0);
  StationParams p;
  p.stow_rad = NavigationPosture();
  StationExecutor station(mock, test::Robot(), test::HallSite().model, p, std::nullopt);
  common::Rigidd T;
  T.R = Eigen::AngleAxisd(2.0 * std::atan2(-0.593404541, 0.804904374), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.p = {1.62847145, 0.904686453, 0.0};
  station.SetBasePose(T);
  MarkJob job;
  job.id = "A/06";
  job.geometry.point_m = {1.75, 0.0, 0.95};
  job.geometry.wall_normal = {0.0, 1.0, 0.0};
  job.geometry.lateral_direction = {-1.0, 0.0, 0.0};   // wall_west, A's lateral reference
  station.QueueMark(job);
  for (int i = 0; i < 20000 && station.state() != StationState::kDone && station.state() != StationState::kFailed; ++i) {
    station.Tick(i * kDt);
    mock.Advance(kDt);
  }
  ASSERT_EQ(station.state(), StationState::kDone) << station.failure();
  ASSERT_EQ(station.marks().size(), 1u);
  EXPECT_TRUE(station.marks()[0].ok);
  bool replaced = false;
  for (const auto& e : station.events()) replaced = replaced || e.what.find("another IK solution") != std::string::npos;
  EXPECT_TRUE(replaced) << "the nearest solution is the one that fails";
}

// Recorded in e2e_short (seed 5, with the plan-clock hold): after the third dot
// at A the stow's joint line passes the wall, and the straight retreat along the
// wall's normal runs out of the arm's workspace for the tool's orientation 12 cm
// out (no IK solution further on the line). From there the joint path to the
// stowed posture is clear: the station goes on with it instead of failing a task
// whose dots are all placed.
TEST(StationExecutor, ARetreatThatLeavesTheWorkspaceStowsFromWhereItGot) {
  hal::MockRobot mock;
  const hal::ArmVector q0{3.470211911, 4.456640360, 4.668128759, 3.565557333, -2.209008590, 6.991495023};
  StartWithArmAt(mock, q0);
  StationParams p;
  p.stow_rad = NavigationPosture();
  StationExecutor station(mock, test::Robot(), test::HallSite().model, p, std::nullopt);
  common::Rigidd T;
  T.R = Eigen::Quaterniond(0.699212969, 0.000059822, 0.000162527, -0.714913417).normalized().toRotationMatrix();
  T.p = {1.707106848, 0.922370420, -0.001782782};
  station.SetBasePose(T);
  // The dot whose pre-pose the arm is at: the tip `mark_pre_pose_standoff_m` in front of wall A.
  const common::RobotModel& robot = test::Robot();
  const std::vector<double> q(q0.begin(), q0.end());
  const Eigen::Vector3d tip =
      (T * robot.FixedTransform(robot.links()[robot.root_link()].name, "arm_base") * robot.Chain("arm_base", "ee").Pose(q.data())).p;
  MarkJob job;
  job.id = "A/02";
  job.geometry.point_m = {tip.x(), 0.0, tip.z()};
  job.geometry.wall_normal = {0.0, 1.0, 0.0};
  job.geometry.lateral_direction = {-1.0, 0.0, 0.0};
  ASSERT_NEAR(tip.y(), p.mark_pre_pose_standoff_m, 2e-3) << "the recorded arm is at the dot's pre-pose";
  station.QueueMark(job);
  station.QueueStow();
  for (int i = 0; i < 20000 && station.state() != StationState::kDone && station.state() != StationState::kFailed; ++i) {
    station.Tick(i * kDt);
    mock.Advance(kDt);
  }
  ASSERT_EQ(station.state(), StationState::kDone) << station.failure();
  EXPECT_TRUE(station.marks().at(0).ok);
  EXPECT_TRUE(Contains(station.events(), "stow: the joint path passes the wall, retreat"));
  EXPECT_TRUE(Contains(station.events(), "the joint path is clear of the wall from here"));
  const auto& cmd = mock.LastArmCommand();
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(std::remainder(cmd.position_rad[j] - p.stow_rad[j], 2.0 * M_PI), 0.0, 1e-9) << "joint " << j;
}

TEST(StationParams, WallParametersAreValidated) {
  StationParams p;
  p.wall_clearance_m = p.mark_pre_pose_standoff_m + 0.01;
  EXPECT_THROW(p.Validate(), std::invalid_argument) << "the pre-pose itself would fail the check";
  p = StationParams{};
  p.wall_standoff_m = 0.01;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = StationParams{};
  p.max_ik_step_rad = 0.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

// The press follows the task wall where HAL put it: the offset of the surface
// facing the wall's normal (of two, the one with more beams), and none without a
// converged solution with a prior or without a surface facing the wall.
TEST(StationExecutor, ThePressFollowsTheWallHalSaw) {
  fine_localization::HalResult hal;
  hal.status = fine_localization::HalStatus::kConverged;
  hal.used_prior = true;
  const Eigen::Vector3d n_B(0.0, -1.0, 0.0);
  hal.surfaces = {{"wall_east", Eigen::Vector3d(-1.0, 0.0, 0.0), -0.0028, 0.01, 6},
                  {"wall_B", Eigen::Vector3d(0.0, -1.0, 0.0), -0.0074, 0.01, 6},
                  {"pipe", Eigen::Vector3d(0.0, -0.999, 0.045).normalized(), 0.02, 0.01, 2},
                  {"floor_main", Eigen::Vector3d(0.0, 0.0, 1.0), -0.0015, 0.01, 6}};
  ASSERT_TRUE(PressSurfaceOffset(hal, n_B, 0.1));
  EXPECT_DOUBLE_EQ(*PressSurfaceOffset(hal, n_B, 0.1), -0.0074);
  EXPECT_DOUBLE_EQ(*PressSurfaceOffset(hal, Eigen::Vector3d(-2.0, 0.0, 0.0), 0.1), -0.0028) << "normal not unit";
  EXPECT_FALSE(PressSurfaceOffset(hal, Eigen::Vector3d(1.0, 0.0, 0.0), 0.1)) << "nothing faces +x";
  fine_localization::HalResult no_prior = hal;
  no_prior.used_prior = false;
  EXPECT_FALSE(PressSurfaceOffset(no_prior, n_B, 0.1));
  fine_localization::HalResult refused = hal;
  refused.status = fine_localization::HalStatus::kTooFewBeams;
  EXPECT_FALSE(PressSurfaceOffset(refused, n_B, 0.1));
}

}  // namespace
}  // namespace waco::manager
