#include "waco/mpc/approach.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "waco/mpc/cost_terms.hpp"

namespace waco::mpc {

namespace {

double ValueOf(double v) { return v; }
template <class T, int N>
double ValueOf(const ceres::Jet<T, N>& j) {
  return j.a;
}

struct EeResidual {
  const WholeBodyModel* model;
  Pose goal;
  common::Rigidd T_planar_base;
  Eigen::Matrix<double, 6, 1> sqrt_w;
  template <class T>
  bool operator()(const T* x, T* r) const {
    EePoseResidual(*model, x, goal, T_planar_base, r);
    for (int i = 0; i < 6; ++i) r[i] *= T(sqrt_w[i]);
    return true;
  }
};

struct PostureResidual {
  StateVector x_d;
  StateVector sqrt_w;
  std::array<bool, kNq> continuous;
  template <class T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < kNx; ++i) {
      T d = x[i] - T(x_d[i]);
      const bool wrap = i == kItheta || (i >= kIq && continuous[i - kIq]);
      if (wrap) {
        // Wrapped to (-pi, pi] by the nearest multiple of 2 pi of the value (not
        // differentiated: a constant shift).
        const double k = std::round(ValueOf(d) / (2.0 * M_PI));
        d -= T(2.0 * M_PI * k);
      }
      r[i] = d * T(sqrt_w[i]);
    }
    return true;
  }
};

}  // namespace

ApproachResult ApproachState(const WholeBodyModel& model, const MpcParams& params, const Pose& ee_goal,
                             const StateVector& x_guess, const common::Rigidd& T_planar_base) {
  ApproachResult res;
  res.x = x_guess;
  const auto& terms = params.terms;
  Eigen::Matrix<double, 6, 1> w_ee = Eigen::Matrix<double, 6, 1>::Zero();
  if (terms.ee_tracking.enabled) w_ee += params.horizon_s * terms.ee_tracking.weight * terms.ee_tracking.weights;
  if (terms.ee_terminal.enabled) w_ee += terms.ee_terminal.weight * terms.ee_terminal.weights;
  if (!(w_ee.array() > 0.0).any()) {
    res.message = "no end-effector term is enabled: the rest state is undefined";
    return res;
  }
  ceres::Problem problem;
  double* x = res.x.data();
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<EeResidual, 6, kNx>(
                               new EeResidual{&model, ee_goal, T_planar_base, w_ee.cwiseSqrt()}),
                           nullptr, x);
  if (terms.default_posture.enabled) {
    StateVector x_d = StateVector::Zero();
    x_d.segment<kNq>(kIq) = params.posture_joints_rad;
    PostureResidual* pr = new PostureResidual;
    pr->x_d = x_d;
    pr->sqrt_w = (params.horizon_s * terms.default_posture.weight * terms.default_posture.weights).cwiseSqrt();
    for (int j = 0; j < kNq; ++j) pr->continuous[j] = model.continuous(j);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PostureResidual, kNx, kNx>(pr), nullptr, x);
  }
  for (int j = 0; j < kNq; ++j) {
    if (model.continuous(j)) continue;
    const double margin = params.limits.joint_position_margin_rad;
    const double lo = model.joint_lower()[j] + margin, hi = model.joint_upper()[j] - margin;
    res.x[kIq + j] = std::clamp(res.x[kIq + j], lo, hi);
    problem.SetParameterLowerBound(x, kIq + j, lo);
    problem.SetParameterUpperBound(x, kIq + j, hi);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = 200;
  opt.function_tolerance = 1e-14;
  opt.gradient_tolerance = 1e-14;
  opt.parameter_tolerance = 1e-12;
  opt.logging_type = ceres::SILENT;
  opt.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    res.message = "rest-state solve failed: " + summary.message;
    return res;
  }
  const Pose at = model.EePose(res.x, T_planar_base);
  res.ee_position_error_m = (at.p - ee_goal.p).norm();
  res.ee_angle_error_rad = at.q.angularDistance(ee_goal.q);
  res.x[kItheta] = common::WrapAngle(res.x[kItheta]);
  res.ok = true;
  return res;
}

}  // namespace waco::mpc
