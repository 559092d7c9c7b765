#pragma once
// The optimality reference for the real-time MPC: a full nonlinear solve of the
// same discretized problem (same model, cost terms, references, horizon and
// limits) by IPOPT (coinor-libipopt-dev), when the build found it.
//
// Single shooting over the N inputs: the input box as variable bounds; the
// position limits of the limited joints as linear constraints on the inputs
// (q_k = q_0 + dt sum_{i<k} dq_i); the exact gradient of J by the adjoint
// recursion through the same stage and terminal cost models the iLQR uses;
// IPOPT's limited-memory (L-BFGS) Hessian.

#include <string>

#include "waco/mpc/ilqr.hpp"

namespace waco::mpc {

struct IpoptOptions {
  double tol = 1e-9;            // IPOPT's `tol` (scaled NLP error)
  int max_iterations = 3000;    // IPOPT's `max_iter`
  int print_level = 0;          // IPOPT's `print_level` (0: silent .. 12)
};

struct IpoptResult {
  bool available = false;     // false: this build has no IPOPT
  bool success = false;       // IPOPT reported Solve_Succeeded or Solved_To_Acceptable_Level
  std::string status;
  int iterations = 0;
  double cost = 0.0;          // J of `trajectory`, by the same cost functions as the iLQR
  double solve_time_ms = 0.0;
  Trajectory trajectory;
};

bool IpoptAvailable();

// Solves min J over the inputs from x0, starting at initial_guess's inputs.
IpoptResult SolveWithIpopt(const OptimalControlProblem& problem, const StateVector& x0,
                           const std::vector<StageReference>& refs, const Trajectory& initial_guess,
                           const IpoptOptions& options = {});

}  // namespace waco::mpc
