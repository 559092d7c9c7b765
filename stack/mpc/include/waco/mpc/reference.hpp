#pragma once
// References of the whole-body MPC (paper Sec. III-D.2): the base motion plan x_j
// (with default arm joints), the desired end-effector pose x_ee, and alpha, which
// negotiates between them: alpha = 0 tracks the base plan (C_j), alpha = 1 the
// end-effector pose (C_ee + Phi_ee). alpha changes smoothly in time (a cubic
// smoothstep over a transition time), so the MPC sees the blend along its horizon.
//
// Reachable references: a far end-effector goal is not handed to the MPC as is.
// For each roll-out (each solve) the reference is the goal moved from the current
// end-effector pose toward the goal by the fraction that can be covered within the
// horizon at the nominal speeds: at most nominal_speed * T in position and
// nominal_rate * T in orientation (one fraction for both, so that the reference
// moves on the straight SE(3) path: linear in position, slerp in orientation).

#include <optional>
#include <vector>

#include "waco/common/geometry.hpp"
#include "waco/mpc/params.hpp"
#include "waco/mpc/types.hpp"

namespace waco::mpc {

// A sample of the base motion plan (building frame).
struct BasePlanSample {
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// alpha(t) = from + (to - from) * s((t - t_start) / transition), s(z) = 3z^2 - 2z^3 on [0, 1].
struct AlphaSchedule {
  double from = 0.0;           // alpha before t_start_s (0..1)
  double to = 0.0;             // alpha after the transition (0..1)
  double t_start_s = 0.0;      // start of the transition (robot clock, s)
  double transition_s = 1.0;   // duration of the smoothstep (s)
  double At(double t_s) const;
  // Starts a transition from the current value at t_s to `target` (continuous in value).
  void SwitchTo(double t_s, double target, double transition_s);
  static AlphaSchedule Constant(double alpha);
};

struct Reference {
  std::vector<BasePlanSample> base_plan;   // sorted by time; empty: hold the current base pose
  std::optional<Pose> ee_goal;             // desired end-effector pose; none: alpha is taken as 0
  AlphaSchedule alpha;
  common::Rigidd T_planar_base;            // base height and attitude (see model.hpp)
  // The arm part of x_j while following the base plan; none: the default joints.
  // Setting it to the working posture near the end of a plan shapes the arm while
  // the base still drives, so that the switch to end-effector tracking starts
  // from the right joint-space branch.
  std::optional<JointVector> plan_joints;
  // The plan is read at (t - base_plan_delay_s): its clock is held back while
  // the robot lags it (WholeBodyMotion), so that the reference waits instead of
  // running ahead and the MPC does not cut corners to catch up.
  double base_plan_delay_s = 0.0;
};

// What one node of a roll-out tracks.
struct StageReference {
  double t_s = 0.0;
  double alpha = 0.0;
  StateVector x_j = StateVector::Zero();   // base plan at t and the default joints
  StateVector x_d = StateVector::Zero();   // default posture (base part unused: weight 0)
  Pose ee;                                 // this roll-out's reachable end-effector reference
  common::Rigidd T_planar_base;
};

// The base plan at t: linear between samples (yaw along the shorter arc), held
// beyond the ends. Returns (x, y, yaw).
Eigen::Vector3d InterpolateBasePlan(const std::vector<BasePlanSample>& plan, double t_s);

// Moves `from` toward `goal` by the largest common fraction that keeps the
// translation within max_distance_m and the rotation within max_angle_rad.
Pose InterpolateTowards(const Pose& from, const Pose& goal, double max_distance_m, double max_angle_rad);

// References of the N + 1 nodes of a roll-out starting at t0 with stage length dt,
// from the current state x0 and its end-effector pose. default_joints: the arm
// part of x_j (the posture while following the base plan); posture_joints: x_d
// (the posture the end-effector tracking is regularized toward).
void ResolveReference(const Reference& reference, const Pose& ee_now, const StateVector& x0, double t0_s, int stages,
                      double dt_s, const JointVector& default_joints, const JointVector& posture_joints,
                      const ReferenceParams& params, double horizon_s,
                      std::vector<StageReference>& out);

}  // namespace waco::mpc
