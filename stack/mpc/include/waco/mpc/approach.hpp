#pragma once
// Where the whole-body MPC comes to rest for an end-effector goal: the state x*
// (base pose in the plane and arm joints) that minimizes the MPC's own cost at
// standstill (u = 0, alpha = 1),
//
//   (T W_ee + W_ee,T) |xi(x) [-] x_ee|^2 + T |x - x_d|^2_Q_d,   T = horizon,
//
// subject to the joint position limits. Used as the end of the base plan that
// leads to a task: if the base plan ends where the MPC wants to rest, the switch
// from base tracking to end-effector tracking (alpha 0 -> 1) does not ask the
// non-holonomic base for a sideways correction, and the remaining end-effector
// error is only what the default-posture term trades against it.

#include <optional>
#include <string>

#include "waco/mpc/model.hpp"
#include "waco/mpc/params.hpp"

namespace waco::mpc {

struct ApproachResult {
  StateVector x = StateVector::Zero();   // the rest state
  double ee_position_error_m = 0.0;      // of xi(x) from the goal, at the rest state
  double ee_angle_error_rad = 0.0;
  bool ok = false;
  std::string message;
};

// x_guess seeds the search (its base part: roughly where the robot will stand;
// its joints: usually the default posture). T_planar_base as in model.hpp.
ApproachResult ApproachState(const WholeBodyModel& model, const MpcParams& params, const Pose& ee_goal,
                             const StateVector& x_guess, const common::Rigidd& T_planar_base = common::Rigidd());

}  // namespace waco::mpc
