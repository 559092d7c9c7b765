#pragma once
// WholeBodyMpc: the paper's whole-body MPC (Sec. III-D.2) as a real-time
// iteration scheme, the way OCS2 runs SLQ on Waco: every cycle
//
//   1. resolve the references of the roll-out (base plan at the stage times,
//      default joints, the reachable end-effector reference, alpha(t));
//   2. warm start: shift the previous input trajectory to the new start time
//      (interpolated at the new stage mid-times, the last input held), roll it
//      out from the measured state, with the previous feedback gains;
//   3. run iterations_per_cycle iLQR iterations.
//
// Status values, not exceptions, inside the loop (SolveInfo::status).

#include <memory>

#include "waco/common/robot_model.hpp"
#include "waco/mpc/ilqr.hpp"
#include "waco/mpc/params.hpp"
#include "waco/mpc/problem.hpp"
#include "waco/mpc/reference.hpp"

namespace waco::mpc {

class WholeBodyMpc {
 public:
  WholeBodyMpc(const common::RobotModel& robot, const MpcParams& params);
  WholeBodyMpc(const WholeBodyMpc&) = delete;
  WholeBodyMpc& operator=(const WholeBodyMpc&) = delete;

  // One MPC cycle at time t_s from the measured state x0.
  SolveInfo Solve(double t_s, const StateVector& x0, const Reference& reference);
  // The same, but iterating up to max_iterations (or convergence): the offline
  // reference solution of the cycle's problem.
  SolveInfo SolveToConvergence(double t_s, const StateVector& x0, const Reference& reference, int max_iterations);
  // Forgets the warm start (the next Solve starts from zero inputs).
  void Reset();

  bool has_solution() const { return has_solution_; }
  const Trajectory& solution() const { return traj_; }
  // The references of the last solve (N + 1 nodes).
  const std::vector<StageReference>& stage_references() const { return refs_; }
  // Planned input at time t (zero-order hold on the stage grid, last input held).
  InputVector InputAt(double t_s) const;
  // Planned input with the feedback of the last backward pass on the deviation of
  // x from the plan, projected onto the input box.
  InputVector InputAt(double t_s, const StateVector& x) const;
  // Cost of the current solution for the last references.
  double Cost() const;

  const MpcParams& params() const { return params_; }
  const WholeBodyModel& model() const { return model_; }
  const OptimalControlProblem& problem() const { return *problem_; }
  IlqrSolver& solver() { return solver_; }
  int stages() const { return stages_; }

 private:
  void Prepare(double t_s, const StateVector& x0, const Reference& reference);

  MpcParams params_;
  WholeBodyModel model_;
  std::unique_ptr<OptimalControlProblem> problem_;
  IlqrSolver solver_;
  int stages_ = 0;
  double dt_ = 0.05;
  Trajectory traj_;
  std::vector<StageReference> refs_;
  bool has_solution_ = false;
};

// Converts between the MPC state and its parts.
StateVector MakeState(double x_m, double y_m, double yaw_rad, const JointVector& q_rad);

}  // namespace waco::mpc
