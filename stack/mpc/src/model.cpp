#include "waco/mpc/model.hpp"

#include <cmath>
#include <stdexcept>

namespace waco::mpc {

Integrator ParseIntegrator(const std::string& name) {
  if (name == "euler") return Integrator::kEuler;
  if (name == "rk2") return Integrator::kMidpoint;
  throw std::invalid_argument("integrator = '" + name + "': must be 'rk2' or 'euler'");
}

WholeBodyModel::WholeBodyModel(const common::RobotModel& robot, Integrator integrator)
    : chain_(robot.Chain("arm_base", "ee")),
      T_base_armbase_(robot.FixedTransform(robot.links()[robot.root_link()].name, "arm_base")),
      integrator_(integrator) {
  if (chain_.NumJoints() != kNq)
    throw std::invalid_argument(robot.source() + ": the chain arm_base -> ee has " +
                                std::to_string(chain_.NumJoints()) + " joints, the MPC model needs " +
                                std::to_string(kNq));
  for (int j = 0; j < kNq; ++j) {
    const auto& J = robot.joints()[chain_.segments()[j].joint_index];
    continuous_[j] = J.type == common::JointType::kContinuous;
    lower_[j] = chain_.lower()[j];
    upper_[j] = chain_.upper()[j];
    vel_limit_[j] = chain_.velocity_limit()[j];
    if (!std::isfinite(vel_limit_[j]))
      throw std::invalid_argument(robot.source() + ": joint '" + J.name + "' has no velocity limit");
  }
}

StateVector WholeBodyModel::Step(const StateVector& x, const InputVector& u, double dt) const {
  StateVector xn = x;
  const double th = integrator_ == Integrator::kMidpoint ? x[kItheta] + 0.5 * dt * u[kIomega] : x[kItheta];
  xn[kIx] += dt * u[kIv] * std::cos(th);
  xn[kIy] += dt * u[kIv] * std::sin(th);
  xn[kItheta] += dt * u[kIomega];
  xn.tail<kNq>() += dt * u.tail<kNq>();
  return xn;
}

void WholeBodyModel::StepJacobians(const StateVector& x, const InputVector& u, double dt, StateMatrix& A,
                                   InputMatrix& B) const {
  A.setIdentity();
  B.setZero();
  const bool mid = integrator_ == Integrator::kMidpoint;
  const double th = mid ? x[kItheta] + 0.5 * dt * u[kIomega] : x[kItheta];
  const double c = std::cos(th), s = std::sin(th), v = u[kIv];
  A(kIx, kItheta) = -dt * v * s;
  A(kIy, kItheta) = dt * v * c;
  B(kIx, kIv) = dt * c;
  B(kIy, kIv) = dt * s;
  if (mid) {
    B(kIx, kIomega) = -dt * v * s * 0.5 * dt;
    B(kIy, kIomega) = dt * v * c * 0.5 * dt;
  }
  B(kItheta, kIomega) = dt;
  for (int j = 0; j < kNq; ++j) B(kIq + j, kIdq + j) = dt;
}

StateVector PlanarStateFromPose(const common::Rigidd& T_building_base, const JointVector& q_rad,
                                common::Rigidd* T_planar_base) {
  const double yaw = common::YawOf(T_building_base.R);
  StateVector x;
  x << T_building_base.p.x(), T_building_base.p.y(), yaw, q_rad;
  if (T_planar_base) *T_planar_base = common::PlanarPose(x[kIx], x[kIy], yaw).Inverse() * T_building_base;
  return x;
}

Pose WholeBodyModel::EePose(const StateVector& x, const common::Rigidd& T_planar_base) const {
  const common::Rigidd T = EePose<double>(x.data(), T_planar_base);
  Pose out;
  out.p = T.p;
  out.q = Eigen::Quaterniond(T.R).normalized();
  return out;
}

}  // namespace waco::mpc
