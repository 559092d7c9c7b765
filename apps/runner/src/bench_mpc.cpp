#include "waco/runner/bench_mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "waco/common/cpu_time.hpp"
#include "waco/common/stats.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/mpc/ipopt_reference.hpp"
#include "waco/mpc/mpc.hpp"

namespace waco::runner {

using namespace mpc;

namespace {

using Clock = std::chrono::steady_clock;

using common::ThreadCpuMs;

using common::Max;
using common::Mean;
using common::Median;
using common::Percentile;

// The benchmark's references as functions of time: a base plan at 0.3 m/s for
// 3 s; alpha 0 -> 1 over 3-4 s toward a goal 1.7 m away; from 12 s the goal moves
// on a 0.1 m circle at 0.5 rad/s; at 16 s it jumps 0.15 m sideways and stays.
struct Scenario {
  static constexpr double kMoveStart = 12.0, kJump = 16.0;
  StateVector x0;
  Pose goal;
  std::vector<BasePlanSample> plan;
  Reference At(double t) const {
    Reference r;
    r.base_plan = plan;
    r.alpha = AlphaSchedule::Constant(0.0);
    r.alpha.SwitchTo(3.0, 1.0, 1.0);
    Pose g = goal;
    if (t >= kJump) {
      g.p += Eigen::Vector3d(0.0, 0.15, 0.0);
    } else if (t > kMoveStart) {
      const double a = 0.5 * (t - kMoveStart);
      g.p += 0.1 * Eigen::Vector3d(0.0, std::sin(a), 1.0 - std::cos(a));
    }
    r.ee_goal = g;
    return r;
  }
};

Scenario MakeScenario(const WholeBodyModel& model, const MpcParams& p) {
  Scenario s;
  s.x0 = MakeState(1.0, 2.0, 0.3, p.default_joints_rad);
  const Eigen::Vector2d dir(std::cos(0.3), std::sin(0.3));
  s.plan = {{0.0, 1.0, 2.0, 0.3}, {3.0, 1.0 + 0.9 * dir.x(), 2.0 + 0.9 * dir.y(), 0.3}};
  s.goal = model.EePose(s.x0, {});
  s.goal.p += Eigen::Vector3d(1.6 * dir.x() - 0.4 * dir.y(), 1.6 * dir.y() + 0.4 * dir.x(), 0.1);
  s.goal.q = (Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 0.5, 0.8).normalized())) * s.goal.q)
                 .normalized();
  return s;
}

struct RunStats {
  std::vector<double> solve_ms, solve_cpu_ms, controller_us, cost;
  std::map<std::string, int> status;
  double ee_error_m = 0.0;
  nlohmann::json ipopt;
};

// One WholeBodyController::Step fed the MPC's input u and a measurement of the
// plant at x; its wall time in us.
double TimeController(control::WholeBodyController& controller, const InputVector& u, const StateVector& x, double t,
                      double cycle_s) {
  control::WholeBodyReference cref;
  cref.base = {u[kIv], u[kIomega]};
  control::WholeBodyMeasurement meas;
  meas.base = {u[kIv], u[kIomega]};
  meas.arm.t_s = t;
  for (int j = 0; j < kNq; ++j) {
    cref.dq_radps[j] = u[kIdq + j];
    meas.arm.position_rad[j] = x[kIq + j];
    meas.arm.velocity_radps[j] = u[kIdq + j];
  }
  const auto c0 = Clock::now();
  const hal::Commands cmd = controller.Step(cref, meas, cycle_s);
  const auto c1 = Clock::now();
  (void)cmd;
  return std::chrono::duration<double, std::micro>(c1 - c0).count();
}

// The real-time solution's cost against IPOPT's optimum of the same problem
// (and against iLQR run to convergence), at sampled cycles.
class IpoptComparison {
 public:
  IpoptComparison(const WholeBodyMpc& mpc, const MpcParams& params) : mpc_(mpc), converged_(mpc.problem(), params.solver) {}
  // The cycle just solved from x at cost `cost`; `after_goal_jump` keeps it apart.
  void Sample(const StateVector& x, double cost, bool after_goal_jump) {
    Trajectory best = mpc_.solution();
    converged_.ResetRegularization();
    const SolveInfo ci = converged_.Iterate(x, mpc_.stage_references(), best, 500);
    Trajectory zero = mpc_.solution();
    for (auto& uu : zero.u) uu.setZero();
    const IpoptResult ip = SolveWithIpopt(mpc_.problem(), x, mpc_.stage_references(), zero);
    if (ip.success && after_goal_jump) {
      ratio_jump_.push_back(cost / ip.cost);
    } else if (ip.success) {
      ratio_rt_.push_back(cost / ip.cost);
      ratio_conv_.push_back(ci.cost / ip.cost);
      ipopt_ms_.push_back(ip.solve_time_ms);
      ipopt_it_.push_back(ip.iterations);
    } else {
      ++failures_;
    }
  }
  nlohmann::json Json() const {
    nlohmann::json j;
    j["available"] = IpoptAvailable();
    if (!IpoptAvailable()) return j;
    j["samples"] = ratio_rt_.size();
    j["failures"] = failures_;
    j["cost_ratio_realtime_over_optimum_median"] = Median(ratio_rt_);
    j["cost_ratio_realtime_over_optimum_max"] = Max(ratio_rt_);
    j["cost_ratio_realtime_over_optimum_after_goal_jump"] = ratio_jump_;
    j["cost_ratio_converged_ilqr_over_optimum_median"] = Median(ratio_conv_);
    j["cost_ratio_converged_ilqr_over_optimum_max"] = Max(ratio_conv_);
    j["ipopt_solve_ms_median"] = Median(ipopt_ms_);
    j["ipopt_iterations_median"] = Median(ipopt_it_);
    j["method"] = "IPOPT 3.11, single shooting over the inputs, exact adjoint gradient, L-BFGS Hessian, from zero inputs";
    return j;
  }

 private:
  const WholeBodyMpc& mpc_;
  IlqrSolver converged_;
  std::vector<double> ratio_rt_, ratio_conv_, ipopt_ms_, ipopt_it_, ratio_jump_;
  int failures_ = 0;
};

RunStats Run(const common::RobotModel& robot, const MpcParams& params,
             const MpcBenchOptions& opt, int ipopt_samples) {
  WholeBodyMpc mpc(robot, params);
  control::WholeBodyController controller(robot, control::WholeBodyControllerParams{});
  const Scenario sc = MakeScenario(mpc.model(), params);
  StateVector x = sc.x0;
  RunStats st;
  const int cycles = static_cast<int>(std::lround(opt.seconds / opt.cycle_s));
  const int every = ipopt_samples > 0 ? std::max(1, cycles / ipopt_samples) : 0;
  const int jump_cycle = static_cast<int>(std::lround(Scenario::kJump / opt.cycle_s));
  IpoptComparison ipopt(mpc, params);
  for (int i = 0; i < cycles; ++i) {
    const double t = i * opt.cycle_s;
    const Reference ref = sc.At(t);
    const double cpu0 = ThreadCpuMs();
    const auto t0 = Clock::now();
    const SolveInfo info = mpc.Solve(t, x, ref);
    const auto t1 = Clock::now();
    st.solve_cpu_ms.push_back(ThreadCpuMs() - cpu0);
    st.solve_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    st.cost.push_back(info.cost);
    ++st.status[ToString(info.status)];
    const InputVector u = mpc.InputAt(t, x);
    st.controller_us.push_back(TimeController(controller, u, x, t, opt.cycle_s));
    const bool after_jump = every > 0 && i >= jump_cycle && i < jump_cycle + 3;
    if ((every > 0 && i % every == every / 2) || after_jump) ipopt.Sample(x, info.cost, after_jump);
    x = mpc.model().Step(x, u, opt.cycle_s);
  }
  st.ee_error_m = (mpc.model().EePose(x, {}).p - sc.At(opt.seconds).ee_goal->p).norm();
  if (ipopt_samples > 0) st.ipopt = ipopt.Json();
  return st;
}

}  // namespace

nlohmann::json MpcSolveBench(const MpcBenchOptions& opt) {
  const common::RobotModel robot = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
  const MpcParams params = LoadMpcParamsFile(opt.config_path.empty() ? DefaultMpcConfigPath() : opt.config_path);
  nlohmann::json out;
  const RunStats main = Run(robot, params, opt, opt.ipopt_samples);
  out["horizon_s"] = params.horizon_s;
  out["dt_s"] = params.horizon_s / params.NumStages();
  out["stages"] = params.NumStages();
  out["iterations_per_cycle"] = params.iterations_per_cycle;
  out["cycles"] = main.solve_ms.size();
  out["solve_ms_median"] = Median(main.solve_ms);
  out["solve_ms_p99"] = Percentile(main.solve_ms, 0.99);
  out["solve_ms_max"] = Max(main.solve_ms);
  out["solve_ms_mean"] = Mean(main.solve_ms);
  out["solve_cpu_ms_median"] = Median(main.solve_cpu_ms);
  out["solve_cpu_ms_p99"] = Percentile(main.solve_cpu_ms, 0.99);
  out["solve_cpu_ms_max"] = Max(main.solve_cpu_ms);
  out["controller_step_us_median"] = Median(main.controller_us);
  out["controller_step_us_p99"] = Percentile(main.controller_us, 0.99);
  out["status_counts"] = main.status;
  out["ee_error_at_end_m"] = main.ee_error_m;
  if (!main.ipopt.is_null()) out["ipopt"] = main.ipopt;
  // The same sequence at 0.1 s x 10 stages, for the discretization trade-off.
  MpcParams coarse = params;
  coarse.dt_s = 0.1;
  const RunStats alt = Run(robot, coarse, opt, 0);
  out["alt"] = {{"dt_s", coarse.dt_s},
                {"stages", coarse.NumStages()},
                {"solve_ms_median", Median(alt.solve_ms)},
                {"solve_ms_p99", Percentile(alt.solve_ms, 0.99)},
                {"solve_cpu_ms_p99", Percentile(alt.solve_cpu_ms, 0.99)},
                {"ee_error_at_end_m", alt.ee_error_m}};
  // Two iterations per cycle at the configured grid.
  MpcParams two = params;
  two.iterations_per_cycle = 2;
  const RunStats it2 = Run(robot, two, opt, 0);
  out["two_iterations"] = {{"solve_ms_median", Median(it2.solve_ms)},
                           {"solve_ms_p99", Percentile(it2.solve_ms, 0.99)},
                           {"solve_cpu_ms_p99", Percentile(it2.solve_cpu_ms, 0.99)},
                           {"ee_error_at_end_m", it2.ee_error_m}};
  return out;
}

}  // namespace waco::runner
