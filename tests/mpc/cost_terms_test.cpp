// The MPC's model and named cost terms: each residual is zero at its reference,
// and its Jacobians (analytic, or ceres::Jet through the forward kinematics) equal
// central finite differences; the full stage cost's gradient equals finite
// differences of its value, and its Gauss-Newton Hessian is exact where the
// residuals are linear or zero; the barriers are smooth and non-negative; the
// dynamics Jacobians equal finite differences; the configuration loads.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "mpc_fixtures.hpp"
#include "waco/common/random.hpp"

namespace waco::mpc {
namespace {

using testing::ShippedParams;
using testing::StartState;

StateVector RandomState(common::Rng& rng, const WholeBodyModel& model) {
  StateVector x;
  x[kIx] = rng.Uniform(-5, 5);
  x[kIy] = rng.Uniform(-5, 5);
  x[kItheta] = rng.Uniform(-3, 3);
  for (int j = 0; j < kNq; ++j)
    x[kIq + j] = std::isfinite(model.joint_lower()[j])
                     ? rng.Uniform(model.joint_lower()[j] + 0.2, model.joint_upper()[j] - 0.2)
                     : rng.Uniform(0, 2 * M_PI);
  return x;
}

InputVector RandomInput(common::Rng& rng) {
  InputVector u;
  for (int i = 0; i < kNu; ++i) u[i] = rng.Uniform(-0.4, 0.4);
  return u;
}

// A node whose references sit near x (so that wrapped differences stay away from
// their jump) with alpha = 0.5, so that every term is active.
StageReference NearbyReference(common::Rng& rng, const WholeBodyModel& model, const StateVector& x) {
  StageReference ref;
  ref.alpha = 0.5;
  for (int i = 0; i < kNx; ++i) {
    ref.x_j[i] = x[i] + rng.Uniform(-0.5, 0.5);
    ref.x_d[i] = x[i] + rng.Uniform(-0.5, 0.5);
  }
  StateVector xe = x;
  for (int i = 0; i < kNx; ++i) xe[i] += rng.Uniform(-0.3, 0.3);
  // A base standing 3 cm high, tilted by up to 0.1 rad (the estimator's z, roll, pitch).
  ref.T_planar_base.R = common::RotationFromRpy(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), 0.0);
  ref.T_planar_base.p = Eigen::Vector3d(0.0, 0.0, 0.03);
  ref.ee = model.EePose(xe, ref.T_planar_base);
  return ref;
}

struct Fixture {
  MpcParams params = ShippedParams();
  WholeBodyModel model{test::Robot()};
  std::unique_ptr<OptimalControlProblem> problem = BuildProblem(model, params);
};

TEST(MpcConfig, ShippedYamlHasThePapersWeights) {
  const MpcParams p = ShippedParams();
  EXPECT_DOUBLE_EQ(p.horizon_s, 1.0);
  EXPECT_EQ(p.NumStages(), 20);
  const MpcParams d;   // in-class defaults are the paper's too
  EXPECT_EQ(p.terms.default_posture.weights, d.terms.default_posture.weights);
  EXPECT_DOUBLE_EQ(p.terms.default_posture.weight, 0.01);
  EXPECT_DOUBLE_EQ(p.terms.ee_terminal.weight, 10.0);
  EXPECT_EQ(p.terms.base_tracking.weights, WeightVector<kNx>::Ones());
  EXPECT_EQ(p.terms.input.weights, WeightVector<kNu>::Ones());
  EXPECT_LT((p.default_joints_rad - d.default_joints_rad).norm(), 1e-12);   // YAML in degrees
  const WeightVector<kNx> qd = (WeightVector<kNx>() << 0, 0, 0, 3, 10, 10, 0, 5, 0).finished();
  EXPECT_EQ(d.terms.default_posture.weights, qd);
}

TEST(MpcConfig, ProblemIsAssembledFromTheNamedTerms) {
  Fixture f;
  const std::vector<std::string> stage = f.problem->StageTermNames();
  const std::vector<std::string> expected = {"base_tracking", "ee_tracking", "default_posture", "input",
                                             "joint_position_limits", "input_limits"};
  EXPECT_EQ(stage, expected);
  EXPECT_EQ(f.problem->TerminalTermNames(), (std::vector<std::string>{"ee_terminal", "joint_position_limits"}));
  // Weights from YAML: a term can be re-weighted or switched off without recompiling.
  const YAML::Node node = YAML::Load(
      "terms: {default_posture: {enabled: false}, ee_tracking: {weight: 3.0, weights: [1, 1, 1, 0, 0, 0]}}");
  const MpcParams p = LoadMpcParams(node, {"inline.yaml", ""});
  const auto problem = BuildProblem(f.model, p);
  EXPECT_EQ(problem->FindTerm("default_posture"), nullptr);
  const auto* ee = dynamic_cast<const ResidualCostTerm*>(problem->FindTerm("ee_tracking"));
  ASSERT_NE(ee, nullptr);
  EXPECT_DOUBLE_EQ(ee->weights()[0], 3.0);
  EXPECT_DOUBLE_EQ(ee->weights()[3], 0.0);
}

TEST(MpcConfig, RejectsUnknownKeysAndBadValues) {
  auto expect_error = [](const std::string& yaml, const std::string& fragment) {
    try {
      LoadMpcParams(YAML::Load(yaml), {"inline.yaml", ""});
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const common::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("terms: {ee_trackin: {weight: 1}}", "terms.ee_trackin");
  expect_error("terms: {input: {weights: [1, 1, 1]}}", "terms.input.weights");
  expect_error("terms: {input: {weight: 0}}", "terms.input");
  expect_error("dt_s: 0.3", "dt_s");
  expect_error("integrator: rk4", "integrator");
  expect_error("limits: {base_speed_max_mps: -1}", "limits");
}

TEST(MpcModel, StepJacobiansMatchFiniteDifferences) {
  common::Rng rng(11);
  for (Integrator integ : {Integrator::kMidpoint, Integrator::kEuler}) {
    const WholeBodyModel model(test::Robot(), integ);
    for (int trial = 0; trial < 20; ++trial) {
      const StateVector x = RandomState(rng, model);
      const InputVector u = RandomInput(rng);
      const double dt = 0.05;
      StateMatrix A;
      InputMatrix B;
      model.StepJacobians(x, u, dt, A, B);
      const double h = 1e-6;
      for (int i = 0; i < kNx; ++i) {
        StateVector e = StateVector::Zero();
        e[i] = h;
        const StateVector col = (model.Step(x + e, u, dt) - model.Step(x - e, u, dt)) / (2 * h);
        EXPECT_LT((col - A.col(i)).cwiseAbs().maxCoeff(), 1e-9);
      }
      for (int i = 0; i < kNu; ++i) {
        InputVector e = InputVector::Zero();
        e[i] = h;
        const StateVector col = (model.Step(x, u + e, dt) - model.Step(x, u - e, dt)) / (2 * h);
        EXPECT_LT((col - B.col(i)).cwiseAbs().maxCoeff(), 1e-9);
      }
    }
  }
}

TEST(MpcModel, EndEffectorMapIsTheUrdfChainOnThePlanarBase) {
  const auto& robot = test::Robot();
  const WholeBodyModel model(robot);
  common::Rng rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const StateVector x = RandomState(rng, model);
    std::vector<double> q(robot.joints().size(), 0.0);
    for (int j = 0; j < kNq; ++j) q[robot.JointIndex("j" + std::to_string(j + 1))] = x[kIq + j];
    // The estimator's base height and attitude enter as T_planar_base.
    common::Rigidd T_planar_base;
    T_planar_base.R = common::RotationFromRpy(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), 0.0);
    T_planar_base.p = Eigen::Vector3d(0.0, 0.0, rng.Uniform(-0.05, 0.05));
    const common::Rigidd T_b_ee = common::PlanarPose(x[kIx], x[kIy], x[kItheta]) * T_planar_base *
                                  robot.LinkPoses(q)[robot.LinkIndex("ee")];
    const Pose p = model.EePose(x, T_planar_base);
    EXPECT_LT((p.p - T_b_ee.p).norm(), 1e-12);
    EXPECT_LT(common::RotationAngleBetween(p.q.toRotationMatrix(), T_b_ee.R), 1e-9);
    // The estimator's 3-D base pose splits back into the planar state and the offset.
    common::Rigidd offset;
    const StateVector xs = PlanarStateFromPose(common::PlanarPose(x[kIx], x[kIy], x[kItheta]) * T_planar_base,
                                               x.tail<kNq>(), &offset);
    EXPECT_LT((xs.head<2>() - x.head<2>()).norm(), 1e-12);
    EXPECT_NEAR(common::WrapAngle(xs[kItheta] - x[kItheta]), 0.0, 0.02);   // yaw of a tilted x axis
    const Pose ps = model.EePose(xs, offset);
    EXPECT_LT((ps.p - p.p).norm(), 1e-12);
    EXPECT_LT(ps.q.angularDistance(p.q), 1e-9);
  }
}

TEST(MpcCostTerms, EePoseResidualIsZeroAtTheReferenceAndSinHalfAngleOff) {
  Fixture f;
  const StateVector x = StartState();
  const Pose ref = f.model.EePose(x, common::Rigidd());
  double r[6];
  EePoseResidual<double>(f.model, x.data(), ref, common::Rigidd(), r);
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-12);
  // The reference rotated by 120 deg about an axis a: |r_rot| = sin(60 deg), along a.
  const Eigen::Vector3d a = Eigen::Vector3d(1, -2, 0.5).normalized();
  for (double angle : {0.3, 2.0 * M_PI / 3.0, 3.0}) {
    Pose off = ref;
    off.q = (ref.q * Eigen::Quaterniond(Eigen::AngleAxisd(-angle, a))).normalized();
    off.p += Eigen::Vector3d(0.1, -0.2, 0.05);
    EePoseResidual<double>(f.model, x.data(), off, common::Rigidd(), r);
    EXPECT_NEAR(r[0], -0.1, 1e-12);
    EXPECT_NEAR(r[1], 0.2, 1e-12);
    EXPECT_NEAR(r[2], -0.05, 1e-12);
    const Eigen::Vector3d rot(r[3], r[4], r[5]);
    EXPECT_NEAR(rot.norm(), std::sin(angle / 2), 1e-9);
    EXPECT_NEAR(rot.normalized().dot(a), 1.0, 1e-9);   // q_err = q_ref^-1 q rotates about +a
  }
}

TEST(MpcCostTerms, ResidualJacobiansMatchFiniteDifferences) {
  Fixture f;
  common::Rng rng(13);
  for (const std::string name : {"base_tracking", "ee_tracking", "default_posture", "input", "ee_terminal"}) {
    const auto* term = dynamic_cast<const ResidualCostTerm*>(f.problem->FindTerm(name));
    ASSERT_NE(term, nullptr) << name;
    for (int trial = 0; trial < 20; ++trial) {
      const StateVector x = RandomState(rng, f.model);
      const InputVector u = RandomInput(rng);
      const StageReference ref = NearbyReference(rng, f.model, x);
      ResidualVector r(term->dim());
      ResidualJacobianX Jx(term->dim(), kNx);
      ResidualJacobianU Ju(term->dim(), kNu);
      term->Residual(ref, x, u, r, &Jx, &Ju);
      const double h = 1e-6;
      for (int i = 0; i < kNx; ++i) {
        StateVector e = StateVector::Zero();
        e[i] = h;
        ResidualVector rp(term->dim()), rm(term->dim());
        term->Residual(ref, x + e, u, rp, nullptr, nullptr);
        term->Residual(ref, x - e, u, rm, nullptr, nullptr);
        const ResidualVector num = (rp - rm) / (2 * h);
        EXPECT_LT((num - Jx.col(i)).cwiseAbs().maxCoeff(), 1e-7) << name << " d/dx" << i;
      }
      for (int i = 0; i < kNu; ++i) {
        InputVector e = InputVector::Zero();
        e[i] = h;
        ResidualVector rp(term->dim()), rm(term->dim());
        term->Residual(ref, x, u + e, rp, nullptr, nullptr);
        term->Residual(ref, x, u - e, rm, nullptr, nullptr);
        const ResidualVector num = (rp - rm) / (2 * h);
        EXPECT_LT((num - Ju.col(i)).cwiseAbs().maxCoeff(), 1e-7) << name << " d/du" << i;
      }
    }
  }
}

TEST(MpcCostTerms, TrackingResidualsVanishAtTheirReferences) {
  Fixture f;
  common::Rng rng(14);
  const StateVector x = RandomState(rng, f.model);
  StageReference ref;
  ref.alpha = 0.5;
  ref.x_j = x;
  ref.x_d = x;
  ref.x_j[kItheta] += 2 * M_PI;   // a full turn is no error (wrapped)
  ref.x_j[kIq + 0] -= 2 * M_PI;   // j1 is continuous
  ref.ee = f.model.EePose(x, common::Rigidd());
  for (const std::string name : {"base_tracking", "ee_tracking", "default_posture"}) {
    const auto* term = dynamic_cast<const ResidualCostTerm*>(f.problem->FindTerm(name));
    ResidualVector r(term->dim());
    term->Residual(ref, x, InputVector::Zero(), r, nullptr, nullptr);
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-9) << name;
  }
  // alpha selects the terms: base tracking off at alpha = 1, end-effector terms off at 0.
  const InputVector u = InputVector::Zero();
  StageReference far = ref;
  far.x_j.head<3>() += Eigen::Vector3d(1, 1, 0);
  far.ee.p += Eigen::Vector3d(1, 0, 0);
  far.alpha = 1.0;
  EXPECT_EQ(f.problem->TermValue("base_tracking", far, x, u, 0.05, false), 0.0);
  EXPECT_GT(f.problem->TermValue("ee_tracking", far, x, u, 0.05, false), 0.0);
  far.alpha = 0.0;
  EXPECT_GT(f.problem->TermValue("base_tracking", far, x, u, 0.05, false), 0.0);
  EXPECT_EQ(f.problem->TermValue("ee_tracking", far, x, u, 0.05, false), 0.0);
  EXPECT_EQ(f.problem->TermValue("ee_terminal", far, x, u, 0.05, true), 0.0);
}

// Gradient of the whole stage and terminal cost (every term, barriers included)
// against central differences of its value.
TEST(MpcCostTerms, StageCostGradientMatchesFiniteDifferences) {
  Fixture f;
  common::Rng rng(15);
  const double dt = 0.05;
  for (int trial = 0; trial < 20; ++trial) {
    const StateVector x = RandomState(rng, f.model);
    const InputVector u = RandomInput(rng);
    const StageReference ref = NearbyReference(rng, f.model, x);
    CostQuadratic q;
    const double c = f.problem->StageCost(ref, x, u, dt, &q);
    EXPECT_NEAR(c, f.problem->StageCost(ref, x, u, dt, nullptr), 1e-14);
    EXPECT_GE(c, 0.0);
    const double h = 1e-6;
    for (int i = 0; i < kNx; ++i) {
      StateVector e = StateVector::Zero();
      e[i] = h;
      const double num =
          (f.problem->StageCost(ref, x + e, u, dt, nullptr) - f.problem->StageCost(ref, x - e, u, dt, nullptr)) / (2 * h);
      EXPECT_NEAR(num, q.lx[i], 1e-7 * std::max(1.0, std::abs(num))) << "x" << i;
    }
    for (int i = 0; i < kNu; ++i) {
      InputVector e = InputVector::Zero();
      e[i] = h;
      const double num =
          (f.problem->StageCost(ref, x, u + e, dt, nullptr) - f.problem->StageCost(ref, x, u - e, dt, nullptr)) / (2 * h);
      EXPECT_NEAR(num, q.lu[i], 1e-7 * std::max(1.0, std::abs(num))) << "u" << i;
    }
    CostQuadratic qt;
    f.problem->TerminalCost(ref, x, &qt);
    for (int i = 0; i < kNx; ++i) {
      StateVector e = StateVector::Zero();
      e[i] = h;
      const double num =
          (f.problem->TerminalCost(ref, x + e, nullptr) - f.problem->TerminalCost(ref, x - e, nullptr)) / (2 * h);
      EXPECT_NEAR(num, qt.lx[i], 1e-7 * std::max(1.0, std::abs(num))) << "terminal x" << i;
    }
  }
}

// Where every residual is zero (or linear in x, u) the Gauss-Newton Hessian is the
// exact Hessian: compare with finite differences of the gradient.
TEST(MpcCostTerms, GaussNewtonHessianIsExactAtTheReference) {
  Fixture f;
  common::Rng rng(16);
  const double dt = 0.05;
  for (int trial = 0; trial < 10; ++trial) {
    const StateVector x = RandomState(rng, f.model);
    const InputVector u = RandomInput(rng);
    StageReference ref = NearbyReference(rng, f.model, x);
    ref.ee = f.model.EePose(x, ref.T_planar_base);   // the only nonlinear residual is zero here
    CostQuadratic q;
    f.problem->StageCost(ref, x, u, dt, &q);
    const double h = 1e-6;
    for (int i = 0; i < kNx; ++i) {
      StateVector e = StateVector::Zero();
      e[i] = h;
      CostQuadratic qp, qm;
      f.problem->StageCost(ref, x + e, u, dt, &qp);
      f.problem->StageCost(ref, x - e, u, dt, &qm);
      const StateVector col = (qp.lx - qm.lx) / (2 * h);
      EXPECT_LT((col - q.lxx.col(i)).cwiseAbs().maxCoeff(), 1e-6) << "lxx col " << i;
      const InputVector colu = (qp.lu - qm.lu) / (2 * h);
      EXPECT_LT((colu - q.lux.col(i)).cwiseAbs().maxCoeff(), 1e-6) << "lux col " << i;
    }
    for (int i = 0; i < kNu; ++i) {
      InputVector e = InputVector::Zero();
      e[i] = h;
      CostQuadratic qp, qm;
      f.problem->StageCost(ref, x, u + e, dt, &qp);
      f.problem->StageCost(ref, x, u - e, dt, &qm);
      const InputVector col = (qp.lu - qm.lu) / (2 * h);
      EXPECT_LT((col - q.luu.col(i)).cwiseAbs().maxCoeff(), 1e-6) << "luu col " << i;
    }
    // Positive semi-definite everywhere (a Gauss-Newton model), and Q_uu >= R dt.
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<StateMatrix>(q.lxx).eigenvalues().minCoeff(), -1e-12);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<InputHessian>(q.luu).eigenvalues().minCoeff(), 2 * dt - 1e-12);
  }
}

TEST(MpcCostTerms, RelaxedBarrierIsSmoothAndTheBoxPairIsNonNegative) {
  const RelaxedBarrier b{0.01, 1e-3};
  // C2 at the switch point.
  const double d = b.delta;
  EXPECT_NEAR(b.Value(d - 1e-12), b.Value(d + 1e-12), 1e-9);
  EXPECT_NEAR(b.First(d - 1e-12), b.First(d + 1e-12), 1e-6);
  EXPECT_NEAR(b.Second(d - 1e-12), b.Second(d + 1e-12), 1e-3);
  // C1 where the barrier switches off (activation): it vanishes there with its slope.
  EXPECT_NEAR(b.Value(b.activation - 1e-9), 0.0, 1e-12);
  EXPECT_NEAR(b.First(b.activation - 1e-9), 0.0, 1e-6);
  EXPECT_EQ(b.Value(b.activation + 1e-9), 0.0);
  for (double h : {-0.5, 1e-4, 2e-3, 0.2, 0.29, 1.7}) {
    EXPECT_NEAR(b.First(h), (b.Value(h + 1e-7) - b.Value(h - 1e-7)) / 2e-7, 1e-5 * std::max(1.0, std::abs(b.First(h))));
    EXPECT_NEAR(b.Second(h), (b.First(h + 1e-7) - b.First(h - 1e-7)) / 2e-7, 1e-4 * std::max(1.0, b.Second(h)));
  }
  const BoxBarrierTerm box("box", b, {{false, kIv, -0.5, 0.5}});
  const StageReference ref;
  const StateVector x = StateVector::Zero();
  EXPECT_NEAR(box.Evaluate(ref, x, InputVector::Zero(), 1.0, nullptr), 0.0, 1e-15);
  double prev = 0.0;
  for (double v = 0.0; v <= 0.8; v += 0.05) {
    InputVector u = InputVector::Zero();
    u[kIv] = v;
    const double c = box.Evaluate(ref, x, u, 1.0, nullptr);
    EXPECT_GE(c, prev - 1e-15) << "grows toward and beyond the bound";
    prev = c;
  }
  EXPECT_GT(prev, 0.05);
}

TEST(MpcReference, FarTargetsAreInterpolatedToReachableOnes) {
  Pose from, goal;
  from.p = Eigen::Vector3d(1, 2, 1);
  goal.p = Eigen::Vector3d(3, 2, 1);
  goal.q = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  const Pose r = InterpolateTowards(from, goal, 0.2, 0.5);
  EXPECT_NEAR((r.p - from.p).norm(), 0.2, 1e-12);             // position-limited: fraction 0.1
  EXPECT_NEAR(from.q.angularDistance(r.q), 0.1, 1e-9);        // the same fraction of the rotation
  const Pose near = InterpolateTowards(from, goal, 5.0, 5.0);
  EXPECT_EQ(near.p, goal.p);
  // Rotation-limited.
  Pose turn = goal;
  turn.p = from.p + Eigen::Vector3d(0.01, 0, 0);
  const Pose rt = InterpolateTowards(from, turn, 0.2, 0.25);
  EXPECT_NEAR(from.q.angularDistance(rt.q), 0.25, 1e-9);
  // ResolveReference: every node of a roll-out gets the same reachable target; no
  // goal means base tracking (alpha 0).
  const WholeBodyModel model(test::Robot());
  const MpcParams p = ShippedParams();
  const StateVector x0 = StartState();
  Reference ref;
  ref.alpha = AlphaSchedule::Constant(1.0);
  std::vector<StageReference> nodes;
  ResolveReference(ref, model.EePose(x0, {}), x0, 0.0, 20, 0.05, p.default_joints_rad, p.posture_joints_rad, p.reference, 1.0, nodes);
  ASSERT_EQ(nodes.size(), 21u);
  for (const auto& n : nodes) EXPECT_EQ(n.alpha, 0.0);
  ref.ee_goal = goal;
  const Pose now = model.EePose(x0, {});
  ResolveReference(ref, now, x0, 0.0, 20, 0.05, p.default_joints_rad, p.posture_joints_rad, p.reference, 1.0, nodes);
  for (const auto& n : nodes) {
    EXPECT_EQ(n.alpha, 1.0);
    EXPECT_LE((n.ee.p - now.p).norm(), p.reference.nominal_speed_mps * 1.0 + 1e-12);
    EXPECT_LE(now.q.angularDistance(n.ee.q), p.reference.nominal_rate_radps * 1.0 + 1e-9);
    EXPECT_EQ(n.x_j.tail<kNq>(), p.default_joints_rad);
  }
}

TEST(MpcReference, AlphaChangesSmoothly) {
  AlphaSchedule a = AlphaSchedule::Constant(0.0);
  a.SwitchTo(2.0, 1.0, 1.5);
  EXPECT_EQ(a.At(1.0), 0.0);
  EXPECT_EQ(a.At(2.0), 0.0);
  EXPECT_NEAR(a.At(2.75), 0.5, 1e-12);
  EXPECT_EQ(a.At(3.5), 1.0);
  double prev = 0.0, max_step = 0.0;
  for (double t = 1.0; t < 4.0; t += 0.01) {
    max_step = std::max(max_step, std::abs(a.At(t) - prev));
    prev = a.At(t);
  }
  EXPECT_LT(max_step, 1.5 * 0.01 / 1.5 + 1e-9);   // peak slope of the cubic: 1.5 / transition
  // Switching back in the middle of a transition starts from where it is.
  AlphaSchedule b = a;
  b.SwitchTo(2.5, 0.0, 1.0);
  EXPECT_NEAR(b.At(2.5), a.At(2.5), 1e-15);
  EXPECT_EQ(b.At(3.5), 0.0);
  // Base plan: linear between samples, yaw along the short arc, held at the ends.
  const std::vector<BasePlanSample> plan = {{0.0, 0.0, 0.0, 3.0}, {2.0, 2.0, 1.0, -3.0}};
  const Eigen::Vector3d mid = InterpolateBasePlan(plan, 1.0);
  EXPECT_NEAR(mid.x(), 1.0, 1e-12);
  EXPECT_NEAR(mid.y(), 0.5, 1e-12);
  EXPECT_NEAR(common::WrapAngle(mid.z() - M_PI), 0.0, 1e-12);
  EXPECT_EQ(InterpolateBasePlan(plan, 5.0), Eigen::Vector3d(2.0, 1.0, -3.0));
}

}  // namespace
}  // namespace waco::mpc
