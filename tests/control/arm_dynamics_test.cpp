// Inverse dynamics of the arm (RNEA from the URDF inertias and the reflected rotor
// inertias) against MuJoCo's mj_inverse on the simulator's own model, at random
// states: with the base frozen, and with the base tilted, moving and accelerating.
// MuJoCo's passive forces (joint damping) and constraint forces (friction loss,
// limits, contacts) are disabled for the comparison: the stack does not model them.

#include "waco/control/arm_dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <memory>

#include "support/fixtures.hpp"
#include "waco/common/random.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/sim/physics.hpp"

namespace waco::control {
namespace {

struct MjModelCopy {
  MjModelCopy() {
    sim::Physics physics(sim::BuildMjcf(test::Robot(), test::Drives(), *test::HallWorld(), {}).xml);
    m = mj_copyModel(nullptr, physics.model());
    m->opt.disableflags |= mjDSBL_PASSIVE | mjDSBL_CONSTRAINT;
    d = mj_makeData(m);
  }
  ~MjModelCopy() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  int Dof(const std::string& joint) const { return m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, joint.c_str())]; }
  int Qpos(const std::string& joint) const { return m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, joint.c_str())]; }
  mjModel* m = nullptr;
  mjData* d = nullptr;
};

struct ArmState {
  ArmVec q, dq, ddq;
};

ArmState RandomArmState(const ArmDynamics& dyn, common::Rng& rng) {
  ArmState s;
  for (int j = 0; j < kArmDof; ++j) {
    s.q[j] = std::isfinite(dyn.lower()[j]) ? rng.Uniform(dyn.lower()[j], dyn.upper()[j]) : rng.Uniform(-M_PI, 2 * M_PI);
    s.dq[j] = rng.Uniform(-1.0, 1.0);
    s.ddq[j] = rng.Uniform(-3.0, 3.0);
  }
  return s;
}

// Sets the arm state and zero marker/wheel motion; the base as given.
void SetArm(MjModelCopy& mj, const ArmState& s) {
  for (int j = 0; j < kArmDof; ++j) {
    const std::string name = "j" + std::to_string(j + 1);
    mj.d->qpos[mj.Qpos(name)] = s.q[j];
    mj.d->qvel[mj.Dof(name)] = s.dq[j];
    mj.d->qacc[mj.Dof(name)] = s.ddq[j];
  }
}

ArmVec MujocoArmTorques(const MjModelCopy& mj) {
  ArmVec tau;
  for (int j = 0; j < kArmDof; ++j) tau[j] = mj.d->qfrc_inverse[mj.Dof("j" + std::to_string(j + 1))];
  return tau;
}

TEST(ArmDynamics, LumpsTheArmMassesOfTheUrdf) {
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  // Links 1..6 of the Jaco2 (0.748 0.99 0.676 0.426 0.426 0.99) plus the marker (0.02).
  EXPECT_NEAR(dyn.total_mass_kg(), 0.748 + 0.99 + 0.676 + 0.426 + 0.426 + 0.99 + 0.02, 1e-9);
  for (const auto& b : dyn.bodies()) {
    EXPECT_GT(b.mass_kg, 0.0);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.inertia_com);
    EXPECT_GE(es.eigenvalues().minCoeff(), 0.0);
  }
  const ArmVec armature = dyn.armature();
  EXPECT_DOUBLE_EQ(armature[0], 0.08);
  EXPECT_DOUBLE_EQ(armature[5], 0.02);
}

TEST(ArmDynamics, MatchesMujocoInverseDynamicsWithTheBaseAtRest) {
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  MjModelCopy mj;
  common::Rng rng(101);
  const int free = mj.Qpos("base_free");
  double worst = 0.0;
  for (int trial = 0; trial < 60; ++trial) {
    mj_resetData(mj.m, mj.d);
    const double yaw = rng.Uniform(-M_PI, M_PI);
    mj.d->qpos[free + 0] = rng.Uniform(2, 20);
    mj.d->qpos[free + 1] = rng.Uniform(2, 14);
    mj.d->qpos[free + 3] = std::cos(0.5 * yaw);
    mj.d->qpos[free + 6] = std::sin(0.5 * yaw);
    const ArmState s = RandomArmState(dyn, rng);
    SetArm(mj, s);
    mj_inverse(mj.m, mj.d);
    const ArmVec expected = MujocoArmTorques(mj);
    const ArmVec tau = dyn.InverseDynamics(s.q, s.dq, s.ddq);
    worst = std::max(worst, (tau - expected).cwiseAbs().maxCoeff());
    EXPECT_LT((tau - expected).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial << "\nrnea   " << tau.transpose()
                                                           << "\nmujoco " << expected.transpose();
  }
  std::printf("RNEA vs mj_inverse, base at rest: max |dtau| = %.3g N m over 60 states\n", worst);
}

TEST(ArmDynamics, GravityAndMassMatrixMatchMujoco) {
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  MjModelCopy mj;
  common::Rng rng(202);
  for (int trial = 0; trial < 20; ++trial) {
    mj_resetData(mj.m, mj.d);
    ArmState s = RandomArmState(dyn, rng);
    s.dq.setZero();
    s.ddq.setZero();
    SetArm(mj, s);
    mj_forward(mj.m, mj.d);
    ArmVec bias;
    for (int j = 0; j < kArmDof; ++j) bias[j] = mj.d->qfrc_bias[mj.Dof("j" + std::to_string(j + 1))];
    EXPECT_LT((dyn.Gravity(s.q) - bias).cwiseAbs().maxCoeff(), 1e-6);
    // Joint-space inertia of the arm block (MuJoCo's includes the armature).
    std::vector<mjtNum> M(static_cast<std::size_t>(mj.m->nv) * mj.m->nv);
    mj_fullM(mj.m, M.data(), mj.d->qM);
    const ArmMat Ma = dyn.MassMatrix(s.q);
    for (int a = 0; a < kArmDof; ++a)
      for (int b = 0; b < kArmDof; ++b) {
        const double ref = M[static_cast<std::size_t>(mj.Dof("j" + std::to_string(a + 1))) * mj.m->nv +
                             mj.Dof("j" + std::to_string(b + 1))];
        EXPECT_NEAR(Ma(a, b), ref, 1e-8) << a << "," << b;
      }
  }
}

// The base tilted (up to 0.3 rad), turning and accelerating: the arm torques
// include the base's motion through BaseMotion.
TEST(ArmDynamics, MatchesMujocoWithATiltedAcceleratingBase) {
  const auto& robot = test::Robot();
  const ArmDynamics dyn(robot, test::Drives().arm.reflected_inertia_kgm2);
  const common::Rigidd T_ba = robot.FixedTransform("base_link", "arm_base");
  MjModelCopy mj;
  common::Rng rng(303);
  const int free_q = mj.Qpos("base_free"), free_v = mj.Dof("base_free");
  double worst = 0.0;
  for (int trial = 0; trial < 60; ++trial) {
    mj_resetData(mj.m, mj.d);
    const Eigen::Matrix3d R =
        common::RotationFromRpy(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(-M_PI, M_PI));
    const Eigen::Quaterniond qb(R);
    mj.d->qpos[free_q + 0] = 10.0;
    mj.d->qpos[free_q + 1] = 8.0;
    mj.d->qpos[free_q + 2] = 0.05;
    mj.d->qpos[free_q + 3] = qb.w();
    mj.d->qpos[free_q + 4] = qb.x();
    mj.d->qpos[free_q + 5] = qb.y();
    mj.d->qpos[free_q + 6] = qb.z();
    Eigen::Vector3d v_w, w_b, a_w, dw_b;
    for (int i = 0; i < 3; ++i) {
      v_w[i] = rng.Uniform(-1, 1);
      w_b[i] = rng.Uniform(-1, 1);
      a_w[i] = rng.Uniform(-2, 2);
      dw_b[i] = rng.Uniform(-3, 3);
      mj.d->qvel[free_v + i] = v_w[i];       // linear, building frame
      mj.d->qvel[free_v + 3 + i] = w_b[i];   // angular, base frame
      mj.d->qacc[free_v + i] = a_w[i];
      mj.d->qacc[free_v + 3 + i] = dw_b[i];
    }
    const ArmState s = RandomArmState(dyn, rng);
    SetArm(mj, s);
    mj_inverse(mj.m, mj.d);
    const ArmVec expected = MujocoArmTorques(mj);
    BaseMotion base;
    const Eigen::Matrix3d Rt_ba = T_ba.R.transpose();
    base.omega_radps = Rt_ba * w_b;
    base.domega_radps2 = Rt_ba * dw_b;
    base.accel_mps2 = Rt_ba * (R.transpose() * a_w + dw_b.cross(T_ba.p) + w_b.cross(w_b.cross(T_ba.p)));
    base.gravity_mps2 = Rt_ba * R.transpose() * Eigen::Vector3d(0, 0, -9.81);
    const ArmVec tau = dyn.InverseDynamics(s.q, s.dq, s.ddq, base);
    worst = std::max(worst, (tau - expected).cwiseAbs().maxCoeff());
    EXPECT_LT((tau - expected).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial << "\nrnea   " << tau.transpose()
                                                           << "\nmujoco " << expected.transpose();
  }
  std::printf("RNEA vs mj_inverse, tilted accelerating base: max |dtau| = %.3g N m over 60 states\n", worst);
}

TEST(ArmDynamics, TiltedGravityHelperRotatesGravityIntoTheArmBase) {
  const Eigen::Matrix3d R = common::RotationFromRpy(0.1, -0.2, 0.7);
  const BaseMotion b = BaseMotion::Tilted(R);
  EXPECT_LT((R * b.gravity_mps2 - Eigen::Vector3d(0, 0, -9.81)).norm(), 1e-12);
  EXPECT_LT(b.omega_radps.norm() + b.accel_mps2.norm(), 1e-15);
}

}  // namespace
}  // namespace waco::control
