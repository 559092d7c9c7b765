// The URDF is the single source of truth; the MuJoCo model is generated from it.
// These tests check (1) that the URDF's arm is Kinova's published DH geometry,
// (2) that MuJoCo's bodies sit exactly where the URDF kinematics puts the links,
// at random joint configurations, and (3) the base/arm numbers the docs state.

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/common/random.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/sim/physics.hpp"

namespace waco {
namespace {

// Kinova's classic DH for the j2n6s300 (kinova-ros), joint angles in Kinova's convention.
Eigen::Matrix4d KinovaDh(const std::array<double, 6>& q) {
  const double D1 = 0.2755, D2 = 0.41, D3 = 0.2073, D4 = 0.0741, D5 = 0.0741, D6 = 0.16, e2 = 0.0098;
  const double aa = M_PI / 6.0, k = std::sin(aa) / std::sin(2 * aa);
  const double alpha[6] = {M_PI / 2, M_PI, M_PI / 2, 2 * aa, 2 * aa, M_PI};
  const double a[6] = {0, D2, 0, 0, 0, 0};
  const double d[6] = {D1, 0, -e2, -(D3 + k * D4), -k * (D4 + D5), -(k * D5 + D6)};
  const double sign[6] = {-1, 1, 1, 1, 1, 1};
  const double offset[6] = {0, -M_PI / 2, M_PI / 2, 0, -M_PI, M_PI / 2};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const double th = sign[i] * q[i] + offset[i];
    Eigen::Matrix4d A;
    A << std::cos(th), -std::sin(th) * std::cos(alpha[i]), std::sin(th) * std::sin(alpha[i]), a[i] * std::cos(th),
        std::sin(th), std::cos(th) * std::cos(alpha[i]), -std::cos(th) * std::sin(alpha[i]), a[i] * std::sin(th), 0,
        std::sin(alpha[i]), std::cos(alpha[i]), d[i], 0, 0, 0, 1;
    T = T * A;
  }
  return T;
}

TEST(RobotModel, ArmMatchesKinovaDh) {
  const auto& robot = test::Robot();
  const common::KinematicChain chain = robot.Chain("arm_base", "flange");
  ASSERT_EQ(chain.NumJoints(), 6);
  common::Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<double, 6> q;
    for (double& v : q) v = rng.Uniform(0.0, 2 * M_PI);
    const common::Rigidd T = chain.Pose(q.data());
    const Eigen::Matrix4d D = KinovaDh(q);
    EXPECT_LT((T.p - D.block<3, 1>(0, 3)).norm(), 1e-9);  // URDF numbers carry 12 digits
    EXPECT_LT((T.R - D.block<3, 3>(0, 0)).norm(), 1e-9);
  }
}

TEST(RobotModel, LimitsAndMassesAreJaco2) {
  const auto& robot = test::Robot();
  const double deg = M_PI / 180.0;
  const auto& j2 = robot.joints()[robot.JointIndex("j2")];
  const auto& j3 = robot.joints()[robot.JointIndex("j3")];
  EXPECT_NEAR(j2.lower, 47 * deg, 1e-9);
  EXPECT_NEAR(j2.upper, 313 * deg, 1e-9);
  EXPECT_NEAR(j3.lower, 19 * deg, 1e-9);
  EXPECT_NEAR(j3.upper, 341 * deg, 1e-9);
  const double vel[6] = {36, 36, 36, 48, 48, 48};
  const double effort[6] = {40, 80, 40, 20, 20, 20};
  double arm_mass = robot.links()[robot.LinkIndex("arm_base")].mass_kg;
  for (int i = 0; i < 6; ++i) {
    const auto& j = robot.joints()[robot.JointIndex("j" + std::to_string(i + 1))];
    EXPECT_NEAR(j.velocity_limit, vel[i] * deg, 1e-9);
    EXPECT_NEAR(j.effort_limit, effort[i], 1e-9);
    if (i == 0 || i >= 3) {
      EXPECT_EQ(j.type, common::JointType::kContinuous);
    }
    arm_mass += robot.links()[j.child_link].mass_kg;
  }
  EXPECT_NEAR(arm_mass, 4.8, 0.15);
  const auto base = common::BaseGeometryFromModel(robot);
  EXPECT_NEAR(base.wheel_radius_m, 0.165, 1e-12);
  EXPECT_NEAR(base.track_m, 0.58, 1e-12);
  EXPECT_NEAR(base.wheel_base_m, 0.48, 1e-12);
}

TEST(RobotModel, NamedFramesExist) {
  const auto& robot = test::Robot();
  for (const char* f : {"base_link", "imu", "lidar", "arm_base", "flange", "ee", "marker", "marker_tip", "lds_0",
                        "lds_1", "lds_2"})
    EXPECT_GE(robot.FindLink(f), 0) << f;
  // The three laser beams (z of lds_i) are mutually orthogonal.
  const Eigen::Matrix3d R0 = robot.FixedTransform("flange", "lds_0").R;
  const Eigen::Matrix3d R1 = robot.FixedTransform("flange", "lds_1").R;
  const Eigen::Matrix3d R2 = robot.FixedTransform("flange", "lds_2").R;
  EXPECT_NEAR(R0.col(2).dot(R1.col(2)), 0.0, 1e-10);
  EXPECT_NEAR(R0.col(2).dot(R2.col(2)), 0.0, 1e-10);
  EXPECT_NEAR(R1.col(2).dot(R2.col(2)), 0.0, 1e-10);
  // lds_0 looks along the tool axis.
  EXPECT_NEAR(R0.col(2).dot(robot.FixedTransform("flange", "ee").R.col(2)), 1.0, 1e-10);
}

// Every MuJoCo body is where the URDF kinematics puts its link (0.1 mm, 1e-6 rad)
// at random joint configurations and random base poses.
TEST(RobotModel, MjcfAgreesWithUrdfAtRandomConfigurations) {
  const auto& robot = test::Robot();
  const auto world = test::HallWorld();
  sim::Physics physics(sim::BuildMjcf(robot, test::Drives(), *world, {}).xml);
  const mjModel* m = physics.model();
  mjData* d = physics.data();
  common::Rng rng(17);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<double> q(robot.joints().size(), 0.0);
    for (std::size_t j = 0; j < q.size(); ++j) {
      const auto& J = robot.joints()[j];
      if (!J.Movable()) continue;
      q[j] = J.Limited() ? rng.Uniform(J.lower, J.upper) : rng.Uniform(-M_PI, M_PI);
      d->qpos[m->jnt_qposadr[physics.JointId(J.name)]] = q[j];
    }
    const double x = rng.Uniform(2, 20), y = rng.Uniform(2, 14), z = rng.Uniform(0, 0.1), yaw = rng.Uniform(-M_PI, M_PI);
    const int free = m->jnt_qposadr[physics.JointId("base_free")];
    d->qpos[free + 0] = x;
    d->qpos[free + 1] = y;
    d->qpos[free + 2] = z;
    d->qpos[free + 3] = std::cos(yaw / 2);
    d->qpos[free + 4] = 0;
    d->qpos[free + 5] = 0;
    d->qpos[free + 6] = std::sin(yaw / 2);
    mj_kinematics(m, d);
    common::Rigidd T_world_base;
    T_world_base.R = common::RotZ(yaw);
    T_world_base.p << x, y, z;
    const auto poses = robot.LinkPoses(q);
    for (std::size_t li = 0; li < robot.links().size(); ++li) {
      const common::Rigidd T = T_world_base * poses[li];
      const Eigen::Isometry3d Tm = physics.BodyPose(physics.BodyId(robot.links()[li].name));
      EXPECT_LT((T.p - Tm.translation()).norm(), 1e-4) << robot.links()[li].name;
      EXPECT_LT(common::RotationAngleBetween(T.R, Tm.linear()), 1e-6) << robot.links()[li].name;
    }
  }
}

TEST(RobotModel, MjcfMassesMatchUrdf) {
  const auto& robot = test::Robot();
  sim::Physics physics(sim::BuildMjcf(robot, test::Drives(), *test::HallWorld(), {}).xml);
  for (const auto& link : robot.links()) {
    const int b = physics.BodyId(link.name);
    EXPECT_NEAR(physics.model()->body_mass[b], link.mass_kg, 1e-9) << link.name;
  }
}

// drives.yaml's tyre friction reaches MuJoCo's wheel-floor contacts: sliding in
// both tangent directions, no torsion, rolling resistance (a length) about both
// rolling axes, condim 6 so that rolling friction acts at all.
TEST(RobotModel, TyreFrictionFromDrivesReachesTheWheelContacts) {
  sim::DriveParams drives = test::Drives();
  drives.wheels.tyre_friction = 0.77;
  drives.wheels.tyre_rolling_friction_m = 0.0123;
  sim::Physics physics(sim::BuildMjcf(test::Robot(), drives, *test::HallWorld(), {}).xml);
  const mjModel* m = physics.model();
  int wheel_pairs = 0;
  for (int i = 0; i < m->npair; ++i) {
    if (m->pair_dim[i] != 6) continue;
    ++wheel_pairs;
    EXPECT_DOUBLE_EQ(m->pair_friction[5 * i + 0], 0.77);
    EXPECT_DOUBLE_EQ(m->pair_friction[5 * i + 1], 0.77);
    EXPECT_DOUBLE_EQ(m->pair_friction[5 * i + 2], 0.0);
    EXPECT_DOUBLE_EQ(m->pair_friction[5 * i + 3], 0.0123);
    EXPECT_DOUBLE_EQ(m->pair_friction[5 * i + 4], 0.0123);
  }
  EXPECT_GE(wheel_pairs, 4);   // four wheels, each against at least one floor piece
}

// The stack's rotor inertias (control.yaml) are the simulator's (drives.yaml):
// the twin models the arm's dynamics without error unless a scenario says otherwise.
TEST(RobotModel, StackRotorInertiasAreTheSimulatorsDrives) {
  const auto control = control::LoadControlParamsFile(control::DefaultControlConfigPath());
  for (int j = 0; j < 6; ++j)
    EXPECT_DOUBLE_EQ(control.arm_reflected_inertia_kgm2[j], test::Drives().arm.reflected_inertia_kgm2[j]) << "j" << j + 1;
}

}  // namespace
}  // namespace waco
