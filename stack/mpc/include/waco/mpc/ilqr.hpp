#pragma once
// iLQR (the discrete-time sibling of OCS2's SLQ) for the whole-body MPC problem:
//
//   linearize   A_k, B_k of the discrete dynamics (analytic); quadratic cost models
//               with Gauss-Newton Hessians (end-effector Jacobians by ceres::Jet)
//   backward    Riccati recursion with Levenberg-Marquardt regularization of Q_uu;
//               input dimensions that the step would push through their bound are
//               clamped and the others re-solved (a one-pass Box-DDP)
//   forward     roll-out of the nonlinear dynamics with u = u_bar + a k + K dx,
//               projected onto the input box (limits hold exactly), backtracking
//               line search on the true cost with an Armijo test
//
// An accepted step always lowers the cost; when no step does, the trajectory is
// left unchanged and the regularization grows.

#include <string>
#include <vector>

#include "waco/mpc/problem.hpp"

namespace waco::mpc {

struct Trajectory {
  double t0_s = 0.0;
  double dt_s = 0.05;
  std::vector<StateVector> x;    // N + 1 nodes
  std::vector<InputVector> u;    // N stages (zero-order hold)
  std::vector<FeedbackGain> K;   // N feedback gains of the last backward pass
  int stages() const { return static_cast<int>(u.size()); }
  void Resize(int stages);
};

// kNoDescent: no step lowered the cost (trajectory unchanged); kInvalidInput: a
// non-finite state or reference (nothing solved, the previous solution kept).
enum class SolverStatus { kConverged, kMaxIterations, kNoDescent, kNumericalFailure, kInvalidInput };
const char* ToString(SolverStatus status);

struct SolveInfo {
  SolverStatus status = SolverStatus::kMaxIterations;
  int iterations = 0;                  // backward passes done
  int accepted = 0;                    // steps accepted
  double cost_initial = 0.0;           // of the trajectory handed in
  double cost = 0.0;                   // of the returned trajectory
  std::vector<double> cost_history;    // cost_initial, then after each iteration
  double last_step = 0.0;              // line-search step length of the last iteration
  double expected_decrease = 0.0;      // of the last full step, by the quadratic model
  double regularization = 0.0;
};

class IlqrSolver {
 public:
  IlqrSolver(const OptimalControlProblem& problem, const SolverParams& params);

  // Rolls out traj.u from x0 (projecting each input onto its box, which may change
  // traj.u) and returns the cost. refs has N + 1 entries.
  double Rollout(const StateVector& x0, const std::vector<StageReference>& refs, Trajectory& traj) const;
  // The cost of a trajectory as it is (no roll-out).
  double Cost(const std::vector<StageReference>& refs, const Trajectory& traj) const;
  // Up to max_iterations iterations from traj, which must start at x0 and be
  // consistent with the dynamics (a roll-out); traj is updated in place.
  SolveInfo Iterate(const StateVector& x0, const std::vector<StageReference>& refs, Trajectory& traj,
                    int max_iterations);

  double regularization() const { return rho_; }
  void ResetRegularization() { rho_ = params_.regularization_init; }
  const OptimalControlProblem& problem() const { return problem_; }

 private:
  void Linearize(const std::vector<StageReference>& refs, const Trajectory& traj);
  bool BackwardPass(const Trajectory& traj, double rho, double& dV1, double& dV2);
  double ForwardPass(const StateVector& x0, const std::vector<StageReference>& refs, const Trajectory& nominal,
                     double step, Trajectory& out) const;

  const OptimalControlProblem& problem_;
  SolverParams params_;
  double rho_;
  std::vector<StateMatrix> A_;
  std::vector<InputMatrix> B_;
  std::vector<CostQuadratic> quad_;
  CostQuadratic quad_terminal_;
  std::vector<InputVector> kff_;
  std::vector<FeedbackGain> K_;
  Trajectory candidate_;
};

}  // namespace waco::mpc
