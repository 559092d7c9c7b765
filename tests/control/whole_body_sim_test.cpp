// The MPC and the motion controller together on the simulated robot: the MPC
// plans from the (ground-truth) state at 100 Hz, the controller turns its inputs
// into wheel velocities (feed-forward + slip integral) and arm torques (inverse
// dynamics + feedback), MuJoCo moves the robot. The end effector gets to a goal
// that needs both the base and the arm.

#include <gtest/gtest.h>

#include <cstdio>

#include "support/fixtures.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/mpc/mpc.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco {
namespace {

TEST(WholeBody, MpcAndControllerBringTheEndEffectorToAGoalInSimulation) {
  const auto& robot = test::Robot();
  sim::SimParams sp;
  sp.sensors.lidar_enabled = false;
  sim::StartPose start;
  start.x_m = 12.0;
  start.y_m = 8.5;
  auto sim = std::make_unique<sim::SimRobot>(robot, test::Drives(), test::HallWorld(), sp, start, 3);
  ASSERT_EQ(sim->Configure(), hal::Status::kOk);
  ASSERT_EQ(sim->Activate(), hal::Status::kOk);

  // The posture term pulls toward the start posture: this goal is a small offset
  // of the start pose, not a marking pose (which would want the marking posture).
  mpc::MpcParams mpc_params = mpc::LoadMpcParamsFile(mpc::DefaultMpcConfigPath());
  mpc_params.posture_joints_rad = mpc_params.default_joints_rad;
  mpc::WholeBodyMpc mpc(robot, mpc_params);
  control::WholeBodyController controller(robot,
                                          control::LoadControlParamsFile(control::DefaultControlConfigPath()));
  const common::Rigidd T_base_armbase = robot.FixedTransform("base_link", "arm_base");

  auto state = [&](common::Rigidd* T_planar_base) {
    const sim::GroundTruth g = sim->Truth();
    mpc::JointVector q;
    for (int j = 0; j < 6; ++j) q[j] = g.arm_q_rad[j];
    return mpc::PlanarStateFromPose(common::FromIsometry(g.T_building_base), q, T_planar_base);
  };
  common::Rigidd T_pb;
  const mpc::StateVector x0 = state(&T_pb);
  // 0.5 m ahead and 0.2 m to the left of the tool, 5 cm lower, turned by 0.3 rad about z.
  mpc::Pose goal = mpc.model().EePose(x0, T_pb);
  goal.p += Eigen::Vector3d(0.5, 0.2, -0.05);
  goal.q = (Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())) * goal.q).normalized();
  mpc::Reference ref;
  ref.ee_goal = goal;
  ref.alpha = mpc::AlphaSchedule::Constant(1.0);

  const int steps_per_cycle = static_cast<int>(std::lround(0.01 / sim->timestep_s()));
  hal::Readings rd;
  hal::ArmJointState arm_state;
  arm_state.position_rad = sim->Truth().arm_q_rad;
  double max_torque_ratio = 0.0;
  for (int cycle = 0; cycle < 800; ++cycle) {
    const double t = sim->Now();
    const mpc::StateVector x = state(&ref.T_planar_base);
    mpc.Solve(t, x, ref);
    const mpc::InputVector u = mpc.InputAt(t, x);
    const sim::GroundTruth g = sim->Truth();
    control::WholeBodyReference cref;
    cref.base = {u[mpc::kIv], u[mpc::kIomega]};
    for (int j = 0; j < 6; ++j) cref.dq_radps[j] = u[mpc::kIdq + j];
    control::WholeBodyMeasurement m;
    m.base = control::MeasuredBaseVelocity(g.T_building_base.linear(), g.v_building_base_mps, g.omega_building_base_radps);
    m.arm = arm_state;
    m.arm_base = control::BaseMotion::Tilted(g.T_building_base.linear() * T_base_armbase.R);
    const hal::Commands cmd = controller.Step(cref, m, 0.01);
    ASSERT_EQ(cmd.arm->mode, hal::ArmMode::kTorque);
    for (int j = 0; j < 6; ++j)
      max_torque_ratio = std::max(max_torque_ratio, std::abs(cmd.arm->torque_Nm[j]) / controller.dynamics().effort_limit()[j]);
    ASSERT_EQ(sim->Write(cmd), hal::Status::kOk);
    for (int s = 0; s < steps_per_cycle; ++s) sim->Step();
    sim->Read(rd);
    if (rd.arm) arm_state = *rd.arm;
  }
  // The same MPC on its own kinematic plant: what perfect tracking would give.
  mpc::WholeBodyMpc ideal(robot, mpc_params);
  mpc::StateVector xk = x0;
  mpc::Reference ref_k = ref;
  ref_k.T_planar_base = T_pb;
  for (int cycle = 0; cycle < 800; ++cycle) {
    ideal.Solve(cycle * 0.01, xk, ref_k);
    xk = ideal.model().Step(xk, ideal.InputAt(cycle * 0.01, xk), 0.01);
  }
  const double ideal_err = (ideal.model().EePose(xk, T_pb).p - goal.p).norm();

  const sim::GroundTruth g = sim->Truth();
  const Eigen::Vector3d p_ee = g.T_building_ee.translation();
  const double pos_err = (p_ee - goal.p).norm();
  const double rot_err = Eigen::Quaterniond(g.T_building_ee.linear()).angularDistance(goal.q);
  const double base_moved = (g.T_building_base.translation() - Eigen::Vector3d(12.0, 8.5, 0.0)).head<2>().norm();
  std::printf("MPC + controller in MuJoCo, goal 0.54 m / 0.3 rad away: after 8 s end effector %.1f mm / %.4f rad from "
              "the goal (the MPC on its own kinematic plant: %.1f mm), base moved %.3f m, max |tau|/limit %.2f\n",
              1e3 * pos_err, rot_err, 1e3 * ideal_err, base_moved, max_torque_ratio);
  EXPECT_LT(pos_err, 0.04);
  EXPECT_LT(pos_err, ideal_err + 0.005) << "the controller should track what the MPC plans";
  EXPECT_LT(rot_err, 0.05);
  EXPECT_GT(base_moved, 0.05) << "the goal needs the base";
  EXPECT_LE(max_torque_ratio, 1.0);
  EXPECT_EQ(sim->mujoco_warnings(), 0);
  EXPECT_TRUE(sim->contacts().empty());
}

}  // namespace
}  // namespace waco
