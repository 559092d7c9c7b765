#include "waco/arm_motion/ik.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "waco/common/config.hpp"

namespace waco::arm_motion {

void IkParams::Validate() const {
  if (max_iterations < 1) throw std::invalid_argument("max_iterations must be >= 1");
  common::RequirePositive(position_tolerance_m, "position_tolerance_m");
  common::RequirePositive(rotation_tolerance_rad, "rotation_tolerance_rad");
  common::RequirePositive(damping, "damping");
  common::RequirePositive(max_step_rad, "max_step_rad");
  common::RequirePositive(rotation_weight_m, "rotation_weight_m");
  if (restarts < 0) throw std::invalid_argument("restarts must be >= 0");
}

InverseKinematics::InverseKinematics(const common::KinematicChain& chain, const IkParams& params)
    : chain_(chain), params_(params) {
  params_.Validate();
}

bool InverseKinematics::WithinLimits(const std::vector<double>& q) const {
  for (int j = 0; j < chain_.NumJoints(); ++j)
    if (q[j] < chain_.lower()[j] - 1e-12 || q[j] > chain_.upper()[j] + 1e-12) return false;
  return true;
}

bool InverseKinematics::Descend(const common::Rigidd& target, std::vector<double>& q, int& iterations,
                                double& pos_err, double& rot_err) const {
  const int n = chain_.NumJoints();
  std::vector<common::Rigidd> frames;
  const double w = 1.0 / params_.rotation_weight_m;
  for (int it = 0; it < params_.max_iterations; ++it, ++iterations) {
    chain_.Frames(q.data(), frames);
    const common::Rigidd& tip = frames.back();
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = target.p - tip.p;
    e.tail<3>() = common::LogSO3(target.R * tip.R.transpose());
    pos_err = e.head<3>().norm();
    rot_err = e.tail<3>().norm();
    if (pos_err < params_.position_tolerance_m && rot_err < params_.rotation_tolerance_rad) return true;
    // Geometric Jacobian: joint i turns about its axis through its frame origin.
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
    for (int j = 0; j < n; ++j) {
      const common::Rigidd& F = frames[j];
      const Eigen::Vector3d a = F.R * chain_.segments()[j].axis;
      if (chain_.segments()[j].type == common::JointType::kPrismatic) {
        J.col(j) << a, Eigen::Vector3d::Zero();
      } else {
        J.col(j) << a.cross(tip.p - F.p), a;
      }
    }
    J.bottomRows<3>() *= w;
    e.tail<3>() *= w;
    const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + params_.damping * params_.damping * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
    const double big = dq.cwiseAbs().maxCoeff();
    if (big > params_.max_step_rad) dq *= params_.max_step_rad / big;
    for (int j = 0; j < n; ++j) {
      q[j] += dq[j];
      // Limited joints stay inside their range (projection).
      q[j] = std::clamp(q[j], chain_.lower()[j], chain_.upper()[j]);
    }
  }
  return false;
}

IkResult InverseKinematics::Solve(const common::Rigidd& target, const std::vector<double>& seed) const {
  return Search(target, seed, /*nearest=*/false);
}

IkResult InverseKinematics::SolveNearest(const common::Rigidd& target, const std::vector<double>& seed) const {
  return Search(target, seed, /*nearest=*/true);
}

double InverseKinematics::MoveTime(const std::vector<double>& q0, const std::vector<double>& q1) const {
  double t = 0.0;
  for (int j = 0; j < chain_.NumJoints(); ++j) {
    const double v_lim = chain_.velocity_limit()[j];
    const double v = std::isfinite(v_lim) && v_lim > 0.0 ? v_lim : 1.0;   // unlimited: 1 rad/s
    t = std::max(t, std::abs(q1[j] - q0[j]) / v);
  }
  return t;
}

IkResult InverseKinematics::Search(const common::Rigidd& target, const std::vector<double>& seed, bool nearest) const {
  const int n = chain_.NumJoints();
  if (static_cast<int>(seed.size()) != n)
    throw std::invalid_argument("IK seed has " + std::to_string(seed.size()) + " joints, the chain " + std::to_string(n));
  IkResult best;
  best.position_error_m = best.rotation_error_rad = 1e300;
  double best_time = 1e300;
  int iterations = 0;
  common::Rng rng(params_.seed);
  for (int attempt = 0; attempt <= params_.restarts; ++attempt) {
    std::vector<double> q = seed;
    if (attempt > 0) {
      for (int j = 0; j < n; ++j) {
        const double lo = std::isfinite(chain_.lower()[j]) ? chain_.lower()[j] : seed[j] - M_PI;
        const double hi = std::isfinite(chain_.upper()[j]) ? chain_.upper()[j] : seed[j] + M_PI;
        q[j] = rng.Uniform(lo, hi);
      }
    }
    for (int j = 0; j < n; ++j) q[j] = std::clamp(q[j], chain_.lower()[j], chain_.upper()[j]);
    double pe = 0, re = 0;
    const bool ok = Descend(target, q, iterations, pe, re);
    // Continuous joints: the equivalent angle nearest to the seed.
    for (int j = 0; j < n; ++j)
      if (!std::isfinite(chain_.lower()[j]) && !std::isfinite(chain_.upper()[j]))
        q[j] = seed[j] + std::remainder(q[j] - seed[j], 2.0 * M_PI);
    const double time = MoveTime(seed, q);
    const bool better =
        ok ? (best.status != IkStatus::kConverged || time < best_time)
           : best.status != IkStatus::kConverged &&
                 pe + params_.rotation_weight_m * re < best.position_error_m + params_.rotation_weight_m * best.rotation_error_rad;
    if (better) {
      best.q = q;
      best.position_error_m = pe;
      best.rotation_error_rad = re;
      best.status = ok ? IkStatus::kConverged : IkStatus::kNotConverged;
      best_time = time;
    }
    if (ok && !nearest) break;
  }
  best.iterations = iterations;
  return best;
}

}  // namespace waco::arm_motion
