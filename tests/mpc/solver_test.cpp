// The iLQR and the real-time MPC: the cost falls monotonically on fixed problems;
// the limits hold in every returned solution even when the references lie beyond
// them; in closed loop on the MPC's own plant a far end-effector goal is reached
// through the per-roll-out reachable references, a base plan is tracked, the
// alpha transition is smooth; one warm-started iteration per cycle stays close to
// the converged optimum, which IPOPT confirms (when the build has it).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "mpc_fixtures.hpp"
#include "waco/common/random.hpp"
#include "waco/common/stats.hpp"
#include "waco/mpc/ipopt_reference.hpp"

namespace waco::mpc {
namespace {

using testing::EeReference;
using testing::OffsetPose;
using testing::RunClosedLoop;
using testing::SinglePostureParams;
using testing::StartState;

using common::Max;
using common::Median;

void ExpectMonotonic(const SolveInfo& info) {
  ASSERT_GE(info.cost_history.size(), 2u);
  for (std::size_t i = 1; i < info.cost_history.size(); ++i)
    EXPECT_LE(info.cost_history[i], info.cost_history[i - 1]) << "iteration " << i;
}

TEST(MpcSolver, CostDecreasesMonotonicallyOnAFixedProblem) {
  WholeBodyMpc mpc(test::Robot(), SinglePostureParams());
  const StateVector x0 = StartState();
  const Pose goal = OffsetPose(mpc.model(), x0, {0.12, -0.1, 0.08}, {0.1, 0.25, -0.1});
  const SolveInfo info = mpc.SolveToConvergence(0.0, x0, EeReference(goal), 200);
  ExpectMonotonic(info);
  std::printf("fixed end-effector problem: cost %.6g -> %.6g in %d iterations (%s)\n", info.cost_initial, info.cost,
              info.iterations, ToString(info.status));
  EXPECT_EQ(info.status, SolverStatus::kConverged);
  EXPECT_LT(info.cost, 0.6 * info.cost_initial);
  EXPECT_GE(info.accepted, 3);
  // The optimum moves the end effector toward the goal (about half way within
  // the 1 s horizon: with R = 1 and Q_ee = 1 that is the paper's trade-off).
  const Pose start = mpc.model().EePose(x0, {});
  const Pose end = mpc.model().EePose(mpc.solution().x.back(), {});
  EXPECT_LT((end.p - goal.p).norm(), 0.7 * (start.p - goal.p).norm());
  EXPECT_LT(end.q.angularDistance(goal.q), 0.7 * start.q.angularDistance(goal.q));
}

TEST(MpcSolver, RejectsNonFiniteInputsWithAStatus) {
  WholeBodyMpc mpc(test::Robot(), SinglePostureParams());
  const StateVector x0 = StartState();
  const Pose goal = OffsetPose(mpc.model(), x0, {0.1, 0.0, 0.0}, {0, 0, 0});
  ASSERT_NE(mpc.Solve(0.0, x0, EeReference(goal)).status, SolverStatus::kInvalidInput);
  const InputVector u = mpc.InputAt(0.0);
  StateVector bad = x0;
  bad[kIq + 2] = std::nan("");
  EXPECT_EQ(mpc.Solve(0.01, bad, EeReference(goal)).status, SolverStatus::kInvalidInput);
  Pose bad_goal = goal;
  bad_goal.p.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(mpc.Solve(0.01, x0, EeReference(bad_goal)).status, SolverStatus::kInvalidInput);
  EXPECT_EQ(mpc.InputAt(0.0), u) << "the previous solution is kept";
}

// Random start states, goals, base plans and alpha blends (fixed seed).
TEST(MpcSolver, CostDecreasesMonotonicallyOnRandomProblems) {
  common::Rng rng(21);
  WholeBodyMpc mpc(test::Robot(), SinglePostureParams());
  for (int trial = 0; trial < 8; ++trial) {
    mpc.Reset();
    StateVector x0 = StartState();
    for (int j = 0; j < kNq; ++j) x0[kIq + j] += rng.Uniform(-0.3, 0.3);
    x0[kItheta] = rng.Uniform(-3, 3);
    Reference ref;
    ref.ee_goal = OffsetPose(mpc.model(), x0, {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-0.3, 0.3)},
                             {rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5)});
    ref.base_plan = {{0.0, x0[kIx], x0[kIy], x0[kItheta]},
                     {2.0, x0[kIx] + rng.Uniform(-1, 1), x0[kIy] + rng.Uniform(-1, 1), x0[kItheta] + rng.Uniform(-1, 1)}};
    ref.alpha = AlphaSchedule::Constant(rng.Uniform(0, 1));
    const SolveInfo info = mpc.SolveToConvergence(0.0, x0, ref, 60);
    ExpectMonotonic(info);
    EXPECT_LT(info.cost, info.cost_initial) << "trial " << trial;
    EXPECT_NE(info.status, SolverStatus::kNumericalFailure);
  }
}

// References beyond the limits: a base plan far ahead (speed limit), default
// joints below j2's and above j3's position limits, an end-effector goal behind
// the robot (fast joint motion). Every solution of a closed-loop run respects
// every limit exactly, and the limits are active.
TEST(MpcSolver, LimitsHoldInEverySolution) {
  MpcParams p = SinglePostureParams();
  p.default_joints_rad[1] = 0.5;   // j2 lower limit 47 deg = 0.82 rad
  p.default_joints_rad[2] = 6.2;   // j3 upper limit 341 deg = 5.95 rad
  p.default_joints_rad[0] += 2.5;  // j1 far away: its velocity limit
  WholeBodyMpc mpc(test::Robot(), p);
  const Limits& L = mpc.problem().limits();
  StateVector x = StartState();
  x[kIq + 1] = 1.1;   // 0.28 rad above j2's lower limit
  x[kIq + 2] = 5.6;   // 0.35 rad below j3's upper limit
  const Pose behind = OffsetPose(mpc.model(), x, {-0.6, 0.4, -0.2}, {0.0, 0.0, 2.5});
  double min_j2 = 1e9, max_j3 = -1e9, max_ratio_v = 0.0, max_ratio_dq = 0.0;
  int violations = 0;
  auto reference = [&](double t) {
    Reference r;
    r.base_plan = {{0.0, 1.0, 2.0, 0.3}, {10.0, 11.0, 2.0, 0.3}};   // 1 m/s, twice the limit
    r.ee_goal = behind;
    r.alpha = AlphaSchedule::Constant(0.0);
    r.alpha.SwitchTo(5.0, 1.0, 1.0);
    return r;
  };
  auto check = [&](double, const StateVector&, const SolveInfo& info) {
    EXPECT_NE(info.status, SolverStatus::kNumericalFailure);
    const Trajectory& s = mpc.solution();
    for (const auto& xs : s.x) {
      for (int j = 0; j < kNq; ++j) {
        if (xs[kIq + j] < L.q_lower[j] - 1e-12 || xs[kIq + j] > L.q_upper[j] + 1e-12) ++violations;
      }
      min_j2 = std::min(min_j2, xs[kIq + 1]);
      max_j3 = std::max(max_j3, xs[kIq + 2]);
    }
    for (const auto& u : s.u) {
      for (int i = 0; i < kNu; ++i)
        if (std::abs(u[i]) > L.u_max[i] + 1e-12) ++violations;
      max_ratio_v = std::max(max_ratio_v, std::abs(u[kIv]) / L.u_max[kIv]);
      for (int j = 0; j < kNq; ++j) max_ratio_dq = std::max(max_ratio_dq, std::abs(u[kIdq + j]) / L.u_max[kIdq + j]);
    }
  };
  const auto loop = RunClosedLoop(mpc, x, 9.0, reference, check);
  std::printf("limits: j2 min %.4f (limit %.4f), j3 max %.4f (limit %.4f), |v|/v_max %.3f, |dq|/dq_max %.3f, "
              "violations %d\n",
              min_j2, L.q_lower[1], max_j3, L.q_upper[2], max_ratio_v, max_ratio_dq, violations);
  EXPECT_EQ(violations, 0);
  EXPECT_GE(min_j2, L.q_lower[1]);
  EXPECT_LE(max_j3, L.q_upper[2]);
  EXPECT_LT(min_j2, L.q_lower[1] + 0.05) << "the j2 limit was not approached: the test does not test it";
  EXPECT_GT(max_j3, L.q_upper[2] - 0.05) << "the j3 limit was not approached";
  EXPECT_GT(max_ratio_v, 0.95) << "the speed limit was not approached";
  EXPECT_GT(max_ratio_dq, 0.95) << "no joint velocity limit was approached";
  EXPECT_GE(loop.x_final[kIq + 1], L.q_lower[1]);
}

// A goal 1.3 m away: the end-effector reference of each roll-out stays within
// nominal speed x horizon of the end effector, and the loop converges near the
// goal. With the paper's weights the default-posture term (Q_d) keeps an offset
// of about 2 cm at this goal (the MPC brings the tool near; the paper's final
// positioning is by IK); without that term the loop converges onto the goal.
struct FarGoalRun {
  double t_near = -1.0;        // first time within 5 cm
  double pos_err = 0.0, rot_err = 0.0;
  double max_ref_ahead = 0.0;  // of the roll-out reference from the end effector
};

FarGoalRun RunFarGoal(const MpcParams& p, double seconds) {
  WholeBodyMpc mpc(test::Robot(), p);
  const StateVector x0 = StartState();
  const Pose goal = OffsetPose(mpc.model(), x0, {1.2, 0.5, 0.1}, {0.0, 0.3, 0.4});
  const Reference ref = EeReference(goal);
  FarGoalRun out;
  auto watch = [&](double t, const StateVector& x, const SolveInfo&) {
    const Pose now = mpc.model().EePose(x, {});
    out.max_ref_ahead = std::max(out.max_ref_ahead, (mpc.stage_references().front().ee.p - now.p).norm());
    if (out.t_near < 0 && (now.p - goal.p).norm() < 0.05) out.t_near = t;
  };
  const auto loop = RunClosedLoop(mpc, x0, seconds, [&](double) { return ref; }, watch);
  const Pose end = mpc.model().EePose(loop.x_final, {});
  out.pos_err = (end.p - goal.p).norm();
  out.rot_err = end.q.angularDistance(goal.q);
  return out;
}

TEST(MpcClosedLoop, ReachesAFarEndEffectorGoalThroughReachableReferences) {
  const MpcParams paper = SinglePostureParams();
  const FarGoalRun a = RunFarGoal(paper, 14.0);
  MpcParams no_posture = paper;
  no_posture.terms.default_posture.enabled = false;
  const FarGoalRun b = RunFarGoal(no_posture, 25.0);
  std::printf("far goal (1.3 m, 0.5 rad): paper weights within 5 cm after %.2f s, after 14 s %.1f mm / %.4f rad; "
              "without default_posture after 25 s %.1f mm / %.4f rad; roll-out reference at most %.3f m ahead\n",
              a.t_near, 1e3 * a.pos_err, a.rot_err, 1e3 * b.pos_err, b.rot_err, a.max_ref_ahead);
  EXPECT_LE(a.max_ref_ahead, paper.reference.nominal_speed_mps * paper.horizon_s + 1e-9);
  EXPECT_GT(a.t_near, 4.0) << "1.2 m at a nominal 0.2 m/s cannot take less";
  EXPECT_LT(a.t_near, 10.0) << "the barrier on the arm's joint speeds slows the last decimetres";
  EXPECT_LT(a.pos_err, 0.035);
  EXPECT_LT(a.rot_err, 0.03);
  EXPECT_LT(b.pos_err, 0.005);
  EXPECT_LT(b.rot_err, 0.005);
}

// Base plan: 0.3 m/s straight for 4 s, a stop, then a quarter turn in place.
// With the paper's cost (no terminal term for C_j, R = 1) the finite horizon lets
// the base lag the moving plan by about speed x 1 s; the optional base_terminal
// term (YAML) removes most of the lag. The arm holds the default joints.
struct PlanRun {
  double max_lag_m = 0.0;          // 1-3.5 s
  double err_at_6s_m = 0.0;
  double err_final_m = 0.0, yaw_err_final = 0.0;
  double joints_final = 0.0;       // max |q - q_default|
};

PlanRun RunPlan(const MpcParams& p) {
  WholeBodyMpc mpc(test::Robot(), p);
  StateVector x0 = StartState();
  for (int j = 0; j < kNq; ++j) x0[kIq + j] += 0.2;   // away from the default posture
  const double xe = 1.0 + 1.2 * std::cos(0.3), ye = 2.0 + 1.2 * std::sin(0.3);
  const std::vector<BasePlanSample> plan = {
      {0.0, 1.0, 2.0, 0.3}, {4.0, xe, ye, 0.3}, {6.0, xe, ye, 0.3}, {8.0, xe, ye, 0.3 + M_PI / 2}};
  Reference ref;
  ref.base_plan = plan;
  PlanRun out;
  auto watch = [&](double t, const StateVector& x, const SolveInfo&) {
    const double e = (x.head<2>() - InterpolateBasePlan(plan, t).head<2>()).norm();
    if (t > 1.0 && t < 3.5) out.max_lag_m = std::max(out.max_lag_m, e);   // before the MPC sees the stop
    if (std::abs(t - 6.0) < 1e-9) out.err_at_6s_m = e;
  };
  const auto loop = RunClosedLoop(mpc, x0, 11.0, [&](double) { return ref; }, watch);
  out.err_final_m = (loop.x_final.head<2>() - Eigen::Vector2d(xe, ye)).norm();
  out.yaw_err_final = std::abs(loop.x_final[kItheta] - (0.3 + M_PI / 2));
  out.joints_final = (loop.x_final.tail<kNq>() - p.default_joints_rad).cwiseAbs().maxCoeff();
  return out;
}

TEST(MpcClosedLoop, TracksABasePlanWithTheDefaultPosture) {
  const MpcParams paper = SinglePostureParams();
  MpcParams terminal = paper;
  terminal.terms.base_terminal.enabled = true;
  const PlanRun a = RunPlan(paper), b = RunPlan(terminal);
  std::printf("base plan at 0.3 m/s: paper cost lag %.3f m, %.3f m at 6 s, final %.1f mm / %.3f rad, joints %.4f rad; "
              "with base_terminal lag %.3f m, %.3f m at 6 s, final %.1f mm / %.3f rad, joints %.4f rad\n",
              a.max_lag_m, a.err_at_6s_m, 1e3 * a.err_final_m, a.yaw_err_final, a.joints_final, b.max_lag_m,
              b.err_at_6s_m, 1e3 * b.err_final_m, b.yaw_err_final, b.joints_final);
  EXPECT_LT(a.max_lag_m, 0.35);
  EXPECT_LT(a.err_at_6s_m, 0.1);
  EXPECT_LT(a.yaw_err_final, 0.1);
  EXPECT_LT(a.joints_final, 0.03);   // the j3 barrier (24 deg from its limit at home) shifts it slightly
  EXPECT_LT(b.max_lag_m, 0.05);
  EXPECT_LT(b.err_final_m, 0.005);
  EXPECT_LT(b.yaw_err_final, 0.05);
  EXPECT_LT(b.joints_final, 0.01);
}

// alpha from 0 to 1 over 1 s, the goal known in advance: the inputs change by
// little from one 10 ms cycle to the next; an abrupt switch jerks them.
double MaxInputChangeAcrossSwitch(double transition_s) {
  WholeBodyMpc mpc(test::Robot(), SinglePostureParams());
  const StateVector x0 = StartState();
  Reference ref;
  ref.base_plan = {{0.0, x0[kIx], x0[kIy], x0[kItheta]}};
  ref.ee_goal = OffsetPose(mpc.model(), x0, {0.3, 0.2, 0.0}, {0.0, 0.0, 0.3});
  ref.alpha = AlphaSchedule::Constant(0.0);
  ref.alpha.SwitchTo(1.0, 1.0, transition_s);
  double max_jump = 0.0;
  InputVector prev = InputVector::Zero();
  auto watch = [&](double t, const StateVector&, const SolveInfo&) {
    const InputVector u = mpc.InputAt(t);
    if (t > 0.5) max_jump = std::max(max_jump, (u - prev).cwiseAbs().maxCoeff());
    prev = u;
  };
  const auto loop = RunClosedLoop(mpc, x0, 4.0, [&](double) { return ref; }, watch);
  const Pose end = mpc.model().EePose(loop.x_final, {});
  EXPECT_LT((end.p - ref.ee_goal->p).norm(), 0.1);
  return max_jump;
}

TEST(MpcClosedLoop, AlphaTransitionIsSmooth) {
  const double smooth = MaxInputChangeAcrossSwitch(1.0), abrupt = MaxInputChangeAcrossSwitch(0.0);
  std::printf("largest input change per 10 ms cycle across the switch: 1 s transition %.4f, abrupt %.4f\n", smooth,
              abrupt);
  EXPECT_LT(smooth, 0.02);
  EXPECT_LT(smooth, 0.5 * abrupt);
}

// One warm-started iteration per cycle against the converged optimum of the same
// cycle problem (iLQR to convergence, and IPOPT when available).
TEST(MpcRealTime, OneIterationPerCycleStaysNearTheOptimum) {
  const MpcParams p = SinglePostureParams();
  WholeBodyMpc mpc(test::Robot(), p);
  const StateVector x0 = StartState();
  const Pose goal = OffsetPose(mpc.model(), x0, {0.8, -0.4, 0.1}, {0.2, -0.2, 0.5});
  IlqrSolver converged(mpc.problem(), p.solver);
  std::vector<double> ratio_ilqr, ratio_ipopt, ipopt_vs_ilqr, ipopt_iterations;
  int cycle = 0;
  auto watch = [&](double t, const StateVector& x, const SolveInfo& info) {
    if (cycle++ % 40 != 20) return;
    Trajectory best = mpc.solution();
    converged.ResetRegularization();
    const SolveInfo ci = converged.Iterate(x, mpc.stage_references(), best, 300);
    EXPECT_LE(ci.cost, info.cost + 1e-12);
    ratio_ilqr.push_back(info.cost / ci.cost);
    if (IpoptAvailable()) {
      // From zero inputs, independently of the iLQR's solution.
      Trajectory zero = mpc.solution();
      for (auto& u : zero.u) u.setZero();
      const IpoptResult ip = SolveWithIpopt(mpc.problem(), x, mpc.stage_references(), zero);
      EXPECT_TRUE(ip.success) << ip.status;
      ipopt_iterations.push_back(ip.iterations);
      if (ip.success) {
        ratio_ipopt.push_back(info.cost / ip.cost);
        ipopt_vs_ilqr.push_back(ci.cost / ip.cost);
      }
    }
  };
  RunClosedLoop(mpc, x0, 6.0, [&](double) { return EeReference(goal); }, watch);
  ASSERT_FALSE(ratio_ilqr.empty());
  std::printf("real-time cost / converged iLQR - 1: median %.3e max %.3e over %zu cycles\n", Median(ratio_ilqr) - 1,
              Max(ratio_ilqr) - 1, ratio_ilqr.size());
  EXPECT_LT(Median(ratio_ilqr), 1.05);
  for (double r : ratio_ilqr) EXPECT_GE(r, 1.0 - 1e-12);
  if (!IpoptAvailable()) {
    std::printf("IPOPT not available in this build: no IPOPT comparison\n");
    return;
  }
  ASSERT_FALSE(ratio_ipopt.empty());
  std::printf("real-time cost / IPOPT - 1: median %.3e max %.3e; converged iLQR / IPOPT - 1: median %.3e min %.3e "
              "max %.3e; IPOPT from zero inputs, median %.0f iterations\n",
              Median(ratio_ipopt) - 1, Max(ratio_ipopt) - 1,
              Median(ipopt_vs_ilqr) - 1, *std::min_element(ipopt_vs_ilqr.begin(), ipopt_vs_ilqr.end()) - 1,
              Max(ipopt_vs_ilqr) - 1, Median(ipopt_iterations));
  for (double r : ipopt_vs_ilqr) EXPECT_NEAR(r, 1.0, 1e-4) << "both solve the same problem to its optimum";
  for (double r : ratio_ipopt) EXPECT_GE(r, 1.0 - 1e-4);
}

}  // namespace
}  // namespace waco::mpc
