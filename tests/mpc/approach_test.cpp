// The MPC's rest state for an end-effector goal, and the approach it enables: a
// base plan that ends at the rest state, then a smooth switch to end-effector
// tracking, brings the tool to the goal without a sideways fight of the base.
#include <gtest/gtest.h>

#include <cmath>

#include "mpc_fixtures.hpp"
#include "waco/mpc/approach.hpp"

namespace waco::mpc {
namespace {

using testing::ShippedParams;

const WholeBodyModel& Model() {
  static const WholeBodyModel m(test::Robot());
  return m;
}

TEST(ApproachState, AGoalReachedInTheDefaultPostureGivesThatStateBack) {
  const MpcParams params = ShippedParams();
  const StateVector x_true = MakeState(4.0, 3.0, 0.7, params.posture_joints_rad);
  const Pose goal = Model().EePose(x_true, common::Rigidd());
  StateVector guess = x_true;
  guess.head<3>() += Eigen::Vector3d(0.3, -0.2, 0.2);
  const ApproachResult r = ApproachState(Model(), params, goal, guess);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT(r.ee_position_error_m, 1e-6);
  EXPECT_LT(r.ee_angle_error_rad, 1e-6);
  EXPECT_LT((r.x - x_true).norm(), 1e-4);
}

TEST(ApproachState, ALowerGoalCostsTheArmLittleAndTheToolAlmostNothing) {
  const MpcParams params = ShippedParams();
  const StateVector x0 = MakeState(4.0, 3.0, 0.7, params.posture_joints_rad);
  const Pose goal = testing::OffsetPose(Model(), x0, Eigen::Vector3d(0.0, 0.0, -0.08), Eigen::Vector3d(0.0, 0.1, 0.0));
  const ApproachResult r = ApproachState(Model(), params, goal, x0);
  ASSERT_TRUE(r.ok) << r.message;
  // The default-posture term pulls against the end-effector terms (11:0.1 per unit):
  // what is left is millimetres.
  EXPECT_LT(r.ee_position_error_m, 0.005);
  EXPECT_LT(r.ee_angle_error_rad, 0.5 * M_PI / 180);
  EXPECT_GT(r.ee_position_error_m, 1e-5) << "the posture term is in the cost";
  for (int j = 0; j < kNq; ++j) {
    if (Model().continuous(j)) continue;
    EXPECT_GE(r.x[kIq + j], Model().joint_lower()[j]);
    EXPECT_LE(r.x[kIq + j], Model().joint_upper()[j]);
  }
}

struct ApproachRun {
  double rest_pos_m = 0, rest_angle_rad = 0;    // the rest state's own compromise
  double pos_m = 0, angle_rad = 0;              // closed loop, at the end
  double base_from_rest_m = 0;
  bool both_moving = false;
};

// From 2 m behind the rest base pose, facing the same way, in the stowed posture
// (a plan a differential drive can follow exactly; turn-drive-turn plans come
// from stack/planning): the base plan to the rest state over 8 s, the arm shaped
// into the working posture over the last metre, the switch to end-effector
// tracking (2 s) at t_switch.
ApproachRun RunApproach(const MpcParams& params, double t_switch, double seconds) {
  WholeBodyMpc mpc(test::Robot(), params);
  const StateVector x_rest_nominal = MakeState(6.0, 4.0, 0.0, params.posture_joints_rad);
  const Pose goal =
      testing::OffsetPose(Model(), x_rest_nominal, Eigen::Vector3d(0.0, 0.0, 0.05), Eigen::Vector3d(0.0, 0.0, 0.0));
  const ApproachResult rest = ApproachState(Model(), params, goal, x_rest_nominal);
  EXPECT_TRUE(rest.ok);
  const double yaw = rest.x[kItheta];
  const StateVector x0 =
      MakeState(rest.x[kIx] - 2.0 * std::cos(yaw), rest.x[kIy] - 2.0 * std::sin(yaw), yaw, params.default_joints_rad);
  Reference ref;
  ref.ee_goal = goal;
  ref.base_plan = {{0.0, x0[kIx], x0[kIy], x0[kItheta]}, {8.0, rest.x[kIx], rest.x[kIy], rest.x[kItheta]}};
  ref.alpha.SwitchTo(t_switch, 1.0, 2.0);
  ApproachRun out;
  auto reference = [&](double t) {
    Reference r = ref;
    if (t >= 4.0) r.plan_joints = params.posture_joints_rad;
    return r;
  };
  const auto loop = testing::RunClosedLoop(mpc, x0, seconds, reference, [&](double t, const StateVector&, const SolveInfo&) {
    const InputVector u = mpc.InputAt(t);
    if (std::abs(u[kIv]) > 0.02 && u.tail<kNq>().norm() > 0.02) out.both_moving = true;
  });
  const Pose at = Model().EePose(loop.x_final, common::Rigidd());
  out.rest_pos_m = rest.ee_position_error_m;
  out.rest_angle_rad = rest.ee_angle_error_rad;
  out.pos_m = (at.p - goal.p).norm();
  out.angle_rad = at.q.angularDistance(goal.q);
  out.base_from_rest_m = (loop.x_final.head<2>() - rest.x.head<2>()).norm();
  return out;
}

// The paper's weights: the tool ends within millimetres and under a degree of the
// goal (the posture term's compromise: the rest state itself is 4 mm off), close
// to the rest state's own compromise; the base and the arm move together (the
// switch starts while the base still drives). The final millimetres come from
// HAL and the joint-position mode, not from the MPC.
TEST(ApproachState, ABasePlanToTheRestStateThenASwitchBringsTheToolToTheGoal) {
  const ApproachRun r = RunApproach(ShippedParams(), 6.0, 25.0);
  EXPECT_LT(r.pos_m, 0.01);
  EXPECT_LT(r.angle_rad, 1.0 * M_PI / 180);
  EXPECT_LT(r.pos_m, r.rest_pos_m + 0.003);
  EXPECT_TRUE(r.both_moving);
}

}  // namespace
}  // namespace waco::mpc
