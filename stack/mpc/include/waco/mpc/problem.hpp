#pragma once
// The optimal control problem: the model, the named cost terms (stage and
// terminal) and the input box that enforces the limits by projection.
//
//   J = sum_{k=0}^{N-1} dt * sum_stage_terms(x_k, u_k) + sum_terminal_terms(x_N)
//
// (the paper's integral by the rectangle rule on the stage grid). BuildProblem
// assembles it from MpcParams: weights live in YAML, terms can be switched off
// there, and further terms can be added by name in code.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "waco/mpc/cost_terms.hpp"
#include "waco/mpc/model.hpp"
#include "waco/mpc/params.hpp"

namespace waco::mpc {

// The limits as boxes: |u| <= u_max; q_lower <= q <= q_upper (infinite for
// continuous joints).
struct Limits {
  InputVector u_max = InputVector::Constant(std::numeric_limits<double>::infinity());
  JointVector q_lower = JointVector::Constant(-std::numeric_limits<double>::infinity());
  JointVector q_upper = JointVector::Constant(std::numeric_limits<double>::infinity());
};

class OptimalControlProblem {
 public:
  OptimalControlProblem(const WholeBodyModel& model, const Limits& limits);

  void AddStageTerm(std::unique_ptr<CostTerm> term);
  void AddTerminalTerm(std::unique_ptr<CostTerm> term);

  // dt times the sum of the stage terms; when quad is non-null it is overwritten
  // with the quadratic model (value, gradient, Gauss-Newton Hessian).
  double StageCost(const StageReference& ref, const StateVector& x, const InputVector& u, double dt,
                   CostQuadratic* quad) const;
  double TerminalCost(const StageReference& ref, const StateVector& x, CostQuadratic* quad) const;
  // Value of one named term at a node (stage terms include dt); 0 when absent.
  double TermValue(const std::string& name, const StageReference& ref, const StateVector& x, const InputVector& u,
                   double dt, bool terminal) const;

  // The box on u at state x for a step dt: velocity limits, narrowed so that
  // q + dt * dq stays within the position limits (pushing inward when x is outside).
  void InputBounds(const StateVector& x, double dt, InputVector& lo, InputVector& hi) const;
  InputVector Project(const StateVector& x, const InputVector& u, double dt) const;

  const WholeBodyModel& model() const { return model_; }
  const Limits& limits() const { return limits_; }
  const CostTerm* FindTerm(const std::string& name) const;   // nullptr when absent
  std::vector<std::string> StageTermNames() const;
  std::vector<std::string> TerminalTermNames() const;

 private:
  const WholeBodyModel& model_;
  Limits limits_;
  std::vector<std::unique_ptr<CostTerm>> stage_, terminal_;
};

// The limits implied by the URDF and params.limits.
Limits MakeLimits(const WholeBodyModel& model, const LimitsParams& params);

// Adds the enabled terms of params.terms ("base_tracking", "ee_tracking",
// "default_posture", "input" as stage terms, "ee_terminal" and, when enabled,
// "base_terminal" as terminal terms) and
// the barriers ("joint_position_limits" on stages and at the end, "input_limits").
std::unique_ptr<OptimalControlProblem> BuildProblem(const WholeBodyModel& model, const MpcParams& params);

}  // namespace waco::mpc
