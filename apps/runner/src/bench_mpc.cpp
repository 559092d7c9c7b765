#include "waco/runner/bench_mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "waco/common/cpu_time.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/mpc/ipopt_reference.hpp"
#include "waco/mpc/mpc.hpp"

namespace waco::runner {

using namespace mpc;

namespace {

using Clock = std::chrono::steady_clock;

using common::ThreadCpuMs;

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * (v.size() - 1))));
  return v[i];
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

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

RunStats Run(const common::RobotModel& robot, const MpcParams& params,
             const MpcBenchOptions& opt, int ipopt_samples) {
  WholeBodyMpc mpc(robot, params);
  control::WholeBodyController controller(robot, control::WholeBodyControllerParams{});
  const Scenario sc = MakeScenario(mpc.model(), params);
  StateVector x = sc.x0;
  RunStats st;
  const int cycles = static_cast<int>(std::lround(opt.seconds / opt.cycle_s));
  const int every = ipopt_samples > 0 ? std::max(1, cycles / ipopt_samples) : 0;
  std::vector<double> ratio_rt, ratio_conv, ipopt_ms, ipopt_it, ratio_jump;
  const int jump_cycle = static_cast<int>(std::lround(Scenario::kJump / opt.cycle_s));
  int ipopt_failures = 0;
  IlqrSolver converged(mpc.problem(), params.solver);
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

    // The controller, fed the MPC's input and a measurement of the plant.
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
    const hal::Commands cmd = controller.Step(cref, meas, opt.cycle_s);
    const auto c1 = Clock::now();
    st.controller_us.push_back(std::chrono::duration<double, std::micro>(c1 - c0).count());
    (void)cmd;

    const bool after_jump = every > 0 && i >= jump_cycle && i < jump_cycle + 3;
    if ((every > 0 && i % every == every / 2) || after_jump) {
      Trajectory best = mpc.solution();
      converged.ResetRegularization();
      const SolveInfo ci = converged.Iterate(x, mpc.stage_references(), best, 500);
      Trajectory zero = mpc.solution();
      for (auto& uu : zero.u) uu.setZero();
      const IpoptResult ip = SolveWithIpopt(mpc.problem(), x, mpc.stage_references(), zero);
      if (ip.success && after_jump) {
        ratio_jump.push_back(info.cost / ip.cost);
      } else if (ip.success) {
        ratio_rt.push_back(info.cost / ip.cost);
        ratio_conv.push_back(ci.cost / ip.cost);
        ipopt_ms.push_back(ip.solve_time_ms);
        ipopt_it.push_back(ip.iterations);
      } else {
        ++ipopt_failures;
      }
    }
    x = mpc.model().Step(x, u, opt.cycle_s);
  }
  st.ee_error_m = (mpc.model().EePose(x, {}).p - sc.At(opt.seconds).ee_goal->p).norm();
  if (ipopt_samples > 0) {
    st.ipopt["available"] = IpoptAvailable();
    if (IpoptAvailable()) {
      st.ipopt["samples"] = ratio_rt.size();
      st.ipopt["failures"] = ipopt_failures;
      st.ipopt["cost_ratio_realtime_over_optimum_median"] = Percentile(ratio_rt, 0.5);
      st.ipopt["cost_ratio_realtime_over_optimum_max"] = Percentile(ratio_rt, 1.0);
      st.ipopt["cost_ratio_realtime_over_optimum_after_goal_jump"] = ratio_jump;
      st.ipopt["cost_ratio_converged_ilqr_over_optimum_median"] = Percentile(ratio_conv, 0.5);
      st.ipopt["cost_ratio_converged_ilqr_over_optimum_max"] = Percentile(ratio_conv, 1.0);
      st.ipopt["ipopt_solve_ms_median"] = Percentile(ipopt_ms, 0.5);
      st.ipopt["ipopt_iterations_median"] = Percentile(ipopt_it, 0.5);
      st.ipopt["method"] = "IPOPT 3.11, single shooting over the inputs, exact adjoint gradient, L-BFGS Hessian, from zero inputs";
    }
  }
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
  out["solve_ms_median"] = Percentile(main.solve_ms, 0.5);
  out["solve_ms_p99"] = Percentile(main.solve_ms, 0.99);
  out["solve_ms_max"] = Percentile(main.solve_ms, 1.0);
  out["solve_ms_mean"] = Mean(main.solve_ms);
  out["solve_cpu_ms_median"] = Percentile(main.solve_cpu_ms, 0.5);
  out["solve_cpu_ms_p99"] = Percentile(main.solve_cpu_ms, 0.99);
  out["solve_cpu_ms_max"] = Percentile(main.solve_cpu_ms, 1.0);
  out["controller_step_us_median"] = Percentile(main.controller_us, 0.5);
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
                {"solve_ms_median", Percentile(alt.solve_ms, 0.5)},
                {"solve_ms_p99", Percentile(alt.solve_ms, 0.99)},
                {"solve_cpu_ms_p99", Percentile(alt.solve_cpu_ms, 0.99)},
                {"ee_error_at_end_m", alt.ee_error_m}};
  // Two iterations per cycle at the configured grid.
  MpcParams two = params;
  two.iterations_per_cycle = 2;
  const RunStats it2 = Run(robot, two, opt, 0);
  out["two_iterations"] = {{"solve_ms_median", Percentile(it2.solve_ms, 0.5)},
                           {"solve_ms_p99", Percentile(it2.solve_ms, 0.99)},
                           {"solve_cpu_ms_p99", Percentile(it2.solve_cpu_ms, 0.99)},
                           {"ee_error_at_end_m", it2.ee_error_m}};
  return out;
}

}  // namespace waco::runner
