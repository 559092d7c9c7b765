#include "waco/mpc/mpc.hpp"

#include <algorithm>
#include <cmath>

namespace waco::mpc {

StateVector MakeState(double x_m, double y_m, double yaw_rad, const JointVector& q_rad) {
  StateVector x;
  x << x_m, y_m, yaw_rad, q_rad;
  return x;
}

WholeBodyMpc::WholeBodyMpc(const common::RobotModel& robot, const MpcParams& params)
    : params_(params),
      model_(robot, ParseIntegrator(params.integrator)),
      problem_(BuildProblem(model_, params_)),
      solver_(*problem_, params_.solver),
      stages_(params_.NumStages()),
      dt_(params_.horizon_s / params_.NumStages()) {
  traj_.dt_s = dt_;
  traj_.Resize(stages_);
}

void WholeBodyMpc::Reset() {
  has_solution_ = false;
  traj_.Resize(stages_);
  for (auto& u : traj_.u) u.setZero();
  for (auto& K : traj_.K) K.setZero();
  solver_.ResetRegularization();
}

void WholeBodyMpc::Prepare(double t_s, const StateVector& x0, const Reference& reference) {
  const Pose ee_now = model_.EePose(x0, reference.T_planar_base);
  ResolveReference(reference, ee_now, x0, t_s, stages_, dt_, params_.default_joints_rad, params_.posture_joints_rad, params_.reference,
                   params_.horizon_s, refs_);
  Trajectory shifted;
  shifted.t0_s = t_s;
  shifted.dt_s = dt_;
  shifted.Resize(stages_);
  if (has_solution_) {
    // Inputs at the new stage mid-times, linear between the old stage mid-times.
    for (int k = 0; k < stages_; ++k) {
      const double s = (t_s + (k + 0.5) * dt_ - traj_.t0_s) / dt_ - 0.5;   // old stage index (fractional)
      if (s <= 0.0) {
        shifted.u[k] = traj_.u.front();
        shifted.K[k] = traj_.K.front();
      } else if (s >= stages_ - 1) {
        shifted.u[k] = traj_.u.back();
        shifted.K[k] = traj_.K.back();
      } else {
        const int i = static_cast<int>(std::floor(s));
        const double w = s - i;
        shifted.u[k] = (1.0 - w) * traj_.u[i] + w * traj_.u[i + 1];
        shifted.K[k] = w < 0.5 ? traj_.K[i] : traj_.K[i + 1];
      }
    }
  }
  solver_.Rollout(x0, refs_, shifted);
  traj_ = std::move(shifted);
}

namespace {
bool Finite(const Pose& p) { return p.p.allFinite() && p.q.coeffs().allFinite(); }
bool ValidInputs(double t_s, const StateVector& x0, const Reference& r) {
  if (!std::isfinite(t_s) || !x0.allFinite()) return false;
  if (r.ee_goal && !Finite(*r.ee_goal)) return false;
  for (const auto& s : r.base_plan)
    if (!std::isfinite(s.t_s) || !std::isfinite(s.x_m) || !std::isfinite(s.y_m) || !std::isfinite(s.yaw_rad)) return false;
  return r.T_planar_base.R.allFinite() && r.T_planar_base.p.allFinite();
}
SolveInfo Invalid() {
  SolveInfo info;
  info.status = SolverStatus::kInvalidInput;
  return info;
}
}  // namespace

SolveInfo WholeBodyMpc::Solve(double t_s, const StateVector& x0, const Reference& reference) {
  if (!ValidInputs(t_s, x0, reference)) return Invalid();
  Prepare(t_s, x0, reference);
  SolveInfo info = solver_.Iterate(x0, refs_, traj_, params_.iterations_per_cycle);
  has_solution_ = true;
  return info;
}

SolveInfo WholeBodyMpc::SolveToConvergence(double t_s, const StateVector& x0, const Reference& reference,
                                           int max_iterations) {
  if (!ValidInputs(t_s, x0, reference)) return Invalid();
  Prepare(t_s, x0, reference);
  SolveInfo info = solver_.Iterate(x0, refs_, traj_, max_iterations);
  has_solution_ = true;
  return info;
}

InputVector WholeBodyMpc::InputAt(double t_s) const {
  if (!has_solution_) return InputVector::Zero();
  const int k = std::clamp(static_cast<int>(std::floor((t_s - traj_.t0_s) / dt_)), 0, stages_ - 1);
  return traj_.u[k];
}

InputVector WholeBodyMpc::InputAt(double t_s, const StateVector& x) const {
  if (!has_solution_) return InputVector::Zero();
  const double s = (t_s - traj_.t0_s) / dt_;
  const int k = std::clamp(static_cast<int>(std::floor(s)), 0, stages_ - 1);
  // Planned state at t: linear between the nodes of stage k.
  const double w = std::clamp(s - k, 0.0, 1.0);
  const StateVector x_plan = (1.0 - w) * traj_.x[k] + w * traj_.x[k + 1];
  const InputVector u = traj_.u[k] + traj_.K[k] * (x - x_plan);
  return problem_->Project(x, u, dt_);
}

double WholeBodyMpc::Cost() const { return has_solution_ ? solver_.Cost(refs_, traj_) : 0.0; }

}  // namespace waco::mpc
