#include "waco/mpc/ipopt_reference.hpp"

#include <chrono>
#include <cmath>

#ifdef WACO_HAVE_IPOPT
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#endif

namespace waco::mpc {

#ifdef WACO_HAVE_IPOPT

namespace {

using Ipopt::Index;
using Ipopt::Number;

class MpcNlp final : public Ipopt::TNLP {
 public:
  MpcNlp(const OptimalControlProblem& problem, const StateVector& x0, const std::vector<StageReference>& refs,
         const Trajectory& guess)
      : problem_(problem), x0_(x0), refs_(refs), guess_(guess), N_(guess.stages()), dt_(guess.dt_s) {
    for (int j = 0; j < kNq; ++j)
      if (std::isfinite(problem_.limits().q_lower[j]) || std::isfinite(problem_.limits().q_upper[j]))
        limited_.push_back(j);
    traj_.t0_s = guess.t0_s;
    traj_.dt_s = dt_;
    traj_.Resize(N_);
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = N_ * kNu;
    m = N_ * static_cast<Index>(limited_.size());
    nnz_jac_g = static_cast<Index>(limited_.size()) * N_ * (N_ + 1) / 2;
    nnz_h_lag = 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    const Limits& L = problem_.limits();
    for (int k = 0; k < N_; ++k)
      for (int i = 0; i < kNu; ++i) {
        x_l[k * kNu + i] = std::isfinite(L.u_max[i]) ? -L.u_max[i] : -1e19;
        x_u[k * kNu + i] = std::isfinite(L.u_max[i]) ? L.u_max[i] : 1e19;
      }
    int c = 0;
    for (int k = 1; k <= N_; ++k)
      for (int j : limited_) {
        g_l[c] = std::isfinite(L.q_lower[j]) ? L.q_lower[j] : -1e19;
        g_u[c] = std::isfinite(L.q_upper[j]) ? L.q_upper[j] : 1e19;
        ++c;
      }
    return c == m && n == N_ * kNu;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x)
      for (int k = 0; k < N_; ++k)
        for (int i = 0; i < kNu; ++i) x[k * kNu + i] = guess_.u[k][i];
    return true;
  }

  bool eval_f(Index, const Number* x, bool new_x, Number& f) override {
    Forward(x, false);
    f = cost_;
    return std::isfinite(f);
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    Forward(x, true);
    // Adjoint: lambda_N = Phi_x; grad_u_k = l_u + B' lambda_{k+1}; lambda_k = l_x + A' lambda_{k+1}.
    StateVector lambda = quad_N_.lx;
    for (int k = N_ - 1; k >= 0; --k) {
      StateMatrix A;
      InputMatrix B;
      problem_.model().StepJacobians(traj_.x[k], traj_.u[k], dt_, A, B);
      const InputVector g = quad_[k].lu + B.transpose() * lambda;
      for (int i = 0; i < kNu; ++i) grad[k * kNu + i] = g[i];
      lambda = quad_[k].lx + A.transpose() * lambda;
    }
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    int c = 0;
    for (int k = 1; k <= N_; ++k)
      for (int j : limited_) {
        double q = x0_[kIq + j];
        for (int i = 0; i < k; ++i) q += dt_ * x[i * kNu + kIdq + j];
        g[c++] = q;
      }
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) override {
    int e = 0, c = 0;
    for (int k = 1; k <= N_; ++k)
      for (int j : limited_) {
        for (int i = 0; i < k; ++i) {
          if (values) {
            values[e] = dt_;
          } else {
            iRow[e] = c;
            jCol[e] = i * kNu + kIdq + j;
          }
          ++e;
        }
        ++c;
      }
    return e == nele;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    final_status_ = status;
    Forward(x, false);
  }

  Trajectory traj_;
  double cost_ = 0.0;
  Ipopt::SolverReturn final_status_ = Ipopt::INTERNAL_ERROR;

 private:
  // Rolls out the inputs x (no projection: IPOPT keeps them feasible) and
  // evaluates the cost, with the cost models when `with_gradient`.
  void Forward(const Number* x, bool with_gradient) {
    quad_.resize(N_);
    traj_.x[0] = x0_;
    double cost = 0.0;
    for (int k = 0; k < N_; ++k) {
      for (int i = 0; i < kNu; ++i) traj_.u[k][i] = x[k * kNu + i];
      cost += problem_.StageCost(refs_[k], traj_.x[k], traj_.u[k], dt_, with_gradient ? &quad_[k] : nullptr);
      traj_.x[k + 1] = problem_.model().Step(traj_.x[k], traj_.u[k], dt_);
    }
    cost += problem_.TerminalCost(refs_[N_], traj_.x[N_], with_gradient ? &quad_N_ : nullptr);
    cost_ = cost;
  }

  const OptimalControlProblem& problem_;
  StateVector x0_;
  const std::vector<StageReference>& refs_;
  const Trajectory& guess_;
  int N_;
  double dt_;
  std::vector<int> limited_;
  std::vector<CostQuadratic> quad_;
  CostQuadratic quad_N_;
};

const char* StatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solve_succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "solved_to_acceptable_level";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible_problem_detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "search_direction_becomes_too_small";
    case Ipopt::Maximum_Iterations_Exceeded: return "maximum_iterations_exceeded";
    case Ipopt::Restoration_Failed: return "restoration_failed";
    case Ipopt::Error_In_Step_Computation: return "error_in_step_computation";
    default: return "ipopt_error";
  }
}

}  // namespace

bool IpoptAvailable() { return true; }

IpoptResult SolveWithIpopt(const OptimalControlProblem& problem, const StateVector& x0,
                           const std::vector<StageReference>& refs, const Trajectory& initial_guess,
                           const IpoptOptions& options) {
  IpoptResult result;
  result.available = true;
  MpcNlp* nlp = new MpcNlp(problem, x0, refs, initial_guess);
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = nlp;   // owns nlp
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", options.tol);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("limited_memory_max_history", 30);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    result.status = "initialize_failed";
    return result;
  }
  const auto start = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  result.solve_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  result.status = StatusName(status);
  result.success = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (Ipopt::IsValid(app->Statistics())) result.iterations = app->Statistics()->IterationCount();
  result.trajectory = nlp->traj_;
  result.cost = nlp->cost_;
  return result;
}

#else

bool IpoptAvailable() { return false; }

IpoptResult SolveWithIpopt(const OptimalControlProblem&, const StateVector&, const std::vector<StageReference>&,
                           const Trajectory& initial_guess, const IpoptOptions&) {
  IpoptResult r;
  r.status = "ipopt not available in this build";
  r.trajectory = initial_guess;
  return r;
}

#endif

}  // namespace waco::mpc
