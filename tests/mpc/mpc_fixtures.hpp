#pragma once
// Shared set-ups of the MPC tests: the shipped configuration, a start state, an
// end-effector goal relative to the start, and a kinematic closed loop (the MPC's
// own plant at 100 Hz) for multi-cycle tests.

#include <functional>

#include "support/fixtures.hpp"
#include "waco/mpc/mpc.hpp"

namespace waco::mpc::testing {

inline MpcParams ShippedParams() { return LoadMpcParamsFile(DefaultMpcConfigPath()); }

// The shipped configuration with the paper's single default posture: x_d equal
// to x_j's arm part (Kinova home), the set-up the solver tests are written for.
inline MpcParams SinglePostureParams() {
  MpcParams p = ShippedParams();
  p.posture_joints_rad = p.default_joints_rad;
  return p;
}

inline StateVector StartState() { return MakeState(1.0, 2.0, 0.3, ShippedParams().default_joints_rad); }

// The end-effector pose of x moved by dp (building frame) and rotated by the
// rotation vector dr (building frame).
inline Pose OffsetPose(const WholeBodyModel& model, const StateVector& x, const Eigen::Vector3d& dp,
                       const Eigen::Vector3d& dr) {
  Pose p = model.EePose(x, common::Rigidd());
  p.p += dp;
  p.q = (Eigen::Quaterniond(Eigen::AngleAxisd(dr.norm(), dr.normalized())) * p.q).normalized();
  return p;
}

inline Reference EeReference(const Pose& goal) {
  Reference r;
  r.ee_goal = goal;
  r.alpha = AlphaSchedule::Constant(1.0);
  return r;
}

// Runs the MPC in closed loop on its own kinematic plant: every cycle_s the MPC
// solves at the current state, the plant integrates the planned input for one
// cycle (with the feedback gains). `on_cycle` sees each cycle's result.
struct LoopResult {
  StateVector x_final;
  int cycles = 0;
};
inline LoopResult RunClosedLoop(WholeBodyMpc& mpc, StateVector x, double seconds,
                                const std::function<Reference(double)>& reference,
                                const std::function<void(double, const StateVector&, const SolveInfo&)>& on_cycle = {},
                                double cycle_s = 0.01) {
  LoopResult out;
  const int n = static_cast<int>(std::lround(seconds / cycle_s));
  for (int i = 0; i < n; ++i) {
    const double t = i * cycle_s;
    const SolveInfo info = mpc.Solve(t, x, reference(t));
    if (on_cycle) on_cycle(t, x, info);
    const InputVector u = mpc.InputAt(t, x);
    x = mpc.model().Step(x, u, cycle_s);
    ++out.cycles;
  }
  out.x_final = x;
  return out;
}

}  // namespace waco::mpc::testing
