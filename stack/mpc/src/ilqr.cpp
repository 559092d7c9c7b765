#include "waco/mpc/ilqr.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace waco::mpc {

void Trajectory::Resize(int stages) {
  x.resize(static_cast<std::size_t>(stages) + 1, StateVector::Zero());
  u.resize(static_cast<std::size_t>(stages), InputVector::Zero());
  K.resize(static_cast<std::size_t>(stages), FeedbackGain::Zero());
}

const char* ToString(SolverStatus s) {
  switch (s) {
    case SolverStatus::kConverged: return "converged";
    case SolverStatus::kMaxIterations: return "max_iterations";
    case SolverStatus::kNoDescent: return "no_descent";
    case SolverStatus::kNumericalFailure: return "numerical_failure";
    case SolverStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

IlqrSolver::IlqrSolver(const OptimalControlProblem& problem, const SolverParams& params)
    : problem_(problem), params_(params), rho_(params.regularization_init) {
  params_.Validate();
}

double IlqrSolver::Rollout(const StateVector& x0, const std::vector<StageReference>& refs, Trajectory& traj) const {
  const int N = traj.stages();
  if (static_cast<int>(refs.size()) != N + 1) throw std::invalid_argument("Rollout: refs must have N + 1 entries");
  const double dt = traj.dt_s;
  const WholeBodyModel& model = problem_.model();
  traj.x.resize(static_cast<std::size_t>(N) + 1);
  traj.x[0] = x0;
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    traj.u[k] = problem_.Project(traj.x[k], traj.u[k], dt);
    cost += problem_.StageCost(refs[k], traj.x[k], traj.u[k], dt, nullptr);
    traj.x[k + 1] = model.Step(traj.x[k], traj.u[k], dt);
  }
  return cost + problem_.TerminalCost(refs[N], traj.x[N], nullptr);
}

double IlqrSolver::Cost(const std::vector<StageReference>& refs, const Trajectory& traj) const {
  const int N = traj.stages();
  double cost = 0.0;
  for (int k = 0; k < N; ++k) cost += problem_.StageCost(refs[k], traj.x[k], traj.u[k], traj.dt_s, nullptr);
  return cost + problem_.TerminalCost(refs[N], traj.x[N], nullptr);
}

void IlqrSolver::Linearize(const std::vector<StageReference>& refs, const Trajectory& traj) {
  const int N = traj.stages();
  A_.resize(N);
  B_.resize(N);
  quad_.resize(N);
  for (int k = 0; k < N; ++k) {
    problem_.model().StepJacobians(traj.x[k], traj.u[k], traj.dt_s, A_[k], B_[k]);
    problem_.StageCost(refs[k], traj.x[k], traj.u[k], traj.dt_s, &quad_[k]);
  }
  problem_.TerminalCost(refs[N], traj.x[N], &quad_terminal_);
}

bool IlqrSolver::BackwardPass(const Trajectory& traj, double rho, double& dV1, double& dV2) {
  const int N = traj.stages();
  kff_.resize(N);
  K_.resize(N);
  StateVector Vx = quad_terminal_.lx;
  StateMatrix Vxx = quad_terminal_.lxx;
  dV1 = dV2 = 0.0;
  using DynMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kNu, kNu>;
  using DynVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kNu, 1>;
  for (int k = N - 1; k >= 0; --k) {
    const StateMatrix& A = A_[k];
    const InputMatrix& B = B_[k];
    const CostQuadratic& l = quad_[k];
    const Eigen::Matrix<double, kNu, kNx> BtVxx = B.transpose() * Vxx;
    const StateVector Qx = l.lx + A.transpose() * Vx;
    const InputVector Qu = l.lu + B.transpose() * Vx;
    const StateMatrix Qxx = l.lxx + A.transpose() * Vxx * A;
    const InputHessian Quu = l.luu + BtVxx * B;
    const FeedbackGain Qux = l.lux + BtVxx * A;
    InputHessian Quu_reg = Quu;
    Quu_reg.diagonal().array() += rho;
    Eigen::LLT<InputHessian> llt(Quu_reg);
    if (llt.info() != Eigen::Success) return false;
    InputVector kk = -llt.solve(Qu);
    FeedbackGain KK = -llt.solve(Qux);
    // Clamp the dimensions that the full step would push through their bound
    // (at the nominal state) and re-solve the free ones with the clamped fixed.
    InputVector lo, hi;
    problem_.InputBounds(traj.x[k], traj.dt_s, lo, hi);
    const InputVector target = traj.u[k] + kk;
    bool clamped[kNu];
    int nfree = 0;
    for (int i = 0; i < kNu; ++i) {
      clamped[i] = target[i] > hi[i] + 1e-12 || target[i] < lo[i] - 1e-12;
      if (!clamped[i]) ++nfree;
    }
    if (nfree < kNu) {
      InputVector kc = InputVector::Zero();
      for (int i = 0; i < kNu; ++i)
        if (clamped[i]) kc[i] = std::clamp(target[i], lo[i], hi[i]) - traj.u[k][i];
      kk = kc;
      KK.setZero();
      if (nfree > 0) {
        DynMat Qff(nfree, nfree);
        DynVec rhs(nfree);
        Eigen::Matrix<double, Eigen::Dynamic, kNx, 0, kNu, kNx> Qfx(nfree, kNx);
        int a = 0;
        for (int i = 0; i < kNu; ++i) {
          if (clamped[i]) continue;
          int b = 0;
          for (int j = 0; j < kNu; ++j)
            if (!clamped[j]) Qff(a, b++) = Quu_reg(i, j);
          rhs[a] = Qu[i] + Quu.row(i).dot(kc);
          Qfx.row(a) = Qux.row(i);
          ++a;
        }
        Eigen::LLT<DynMat> lf(Qff);
        if (lf.info() != Eigen::Success) return false;
        const DynVec kf = -lf.solve(rhs);
        const Eigen::Matrix<double, Eigen::Dynamic, kNx, 0, kNu, kNx> Kf = -lf.solve(Qfx);
        a = 0;
        for (int i = 0; i < kNu; ++i) {
          if (clamped[i]) continue;
          kk[i] = kf[a];
          KK.row(i) = Kf.row(a);
          ++a;
        }
      }
    }
    kff_[k] = kk;
    K_[k] = KK;
    dV1 += kk.dot(Qu);
    dV2 += 0.5 * kk.dot(Quu * kk);
    const Eigen::Matrix<double, kNx, kNu> KtQuu = KK.transpose() * Quu;
    Vx = Qx + KtQuu * kk + KK.transpose() * Qu + Qux.transpose() * kk;
    Vxx = Qxx + KtQuu * KK + KK.transpose() * Qux + Qux.transpose() * KK;
    Vxx = 0.5 * (Vxx + Vxx.transpose()).eval();
  }
  return true;
}

double IlqrSolver::ForwardPass(const StateVector& x0, const std::vector<StageReference>& refs,
                               const Trajectory& nominal, double step, Trajectory& out) const {
  const int N = nominal.stages();
  out.t0_s = nominal.t0_s;
  out.dt_s = nominal.dt_s;
  out.Resize(N);
  const double dt = nominal.dt_s;
  out.x[0] = x0;
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    const StateVector dx = out.x[k] - nominal.x[k];
    const InputVector u = nominal.u[k] + step * kff_[k] + K_[k] * dx;
    out.u[k] = problem_.Project(out.x[k], u, dt);
    out.K[k] = K_[k];
    cost += problem_.StageCost(refs[k], out.x[k], out.u[k], dt, nullptr);
    out.x[k + 1] = problem_.model().Step(out.x[k], out.u[k], dt);
  }
  cost += problem_.TerminalCost(refs[N], out.x[N], nullptr);
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

SolveInfo IlqrSolver::Iterate(const StateVector& x0, const std::vector<StageReference>& refs, Trajectory& traj,
                              int max_iterations) {
  SolveInfo info;
  const int N = traj.stages();
  if (N < 1 || static_cast<int>(refs.size()) != N + 1 || static_cast<int>(traj.x.size()) != N + 1)
    throw std::invalid_argument("Iterate: trajectory and references do not match");
  double cost = Cost(refs, traj);
  info.cost_initial = cost;
  info.cost_history.push_back(cost);
  info.status = SolverStatus::kMaxIterations;
  for (int it = 0; it < max_iterations; ++it) {
    Linearize(refs, traj);
    double dV1 = 0.0, dV2 = 0.0;
    while (!BackwardPass(traj, rho_, dV1, dV2)) {
      rho_ *= params_.regularization_factor;
      if (rho_ > params_.regularization_max) {
        rho_ = params_.regularization_max;
        info.status = SolverStatus::kNumericalFailure;
        info.cost = cost;
        info.regularization = rho_;
        return info;
      }
    }
    ++info.iterations;
    info.expected_decrease = -(dV1 + dV2);
    if (info.expected_decrease < params_.convergence_abs_tol) {
      info.status = SolverStatus::kConverged;
      info.cost_history.push_back(cost);
      break;
    }
    double step = 1.0;
    bool accepted = false;
    double new_cost = cost;
    for (int ls = 0; ls < params_.max_line_search_steps; ++ls, step *= params_.line_search_shrink) {
      new_cost = ForwardPass(x0, refs, traj, step, candidate_);
      const double expected = -(step * dV1 + step * step * dV2);
      if (new_cost < cost && cost - new_cost >= params_.armijo * expected) {
        accepted = true;
        break;
      }
    }
    info.last_step = accepted ? step : 0.0;
    if (!accepted) {
      rho_ = std::min(rho_ * params_.regularization_factor, params_.regularization_max);
      info.cost_history.push_back(cost);
      info.status = SolverStatus::kNoDescent;
      continue;
    }
    ++info.accepted;
    std::swap(traj.x, candidate_.x);
    std::swap(traj.u, candidate_.u);
    std::swap(traj.K, candidate_.K);
    const double rel = (cost - new_cost) / std::max(std::abs(cost), 1e-300);
    cost = new_cost;
    info.cost_history.push_back(cost);
    rho_ = std::max(rho_ / params_.regularization_factor, params_.regularization_min);
    info.status = SolverStatus::kMaxIterations;
    if (rel < params_.convergence_rel_tol) {
      info.status = SolverStatus::kConverged;
      break;
    }
  }
  info.cost = cost;
  info.regularization = rho_;
  return info;
}

}  // namespace waco::mpc
