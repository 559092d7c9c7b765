#include "waco/control/arm_dynamics.hpp"

#include <functional>
#include <stdexcept>

namespace waco::control {

BaseMotion BaseMotion::Tilted(const Eigen::Matrix3d& R_building_armbase, double g) {
  BaseMotion b;
  b.gravity_mps2 = R_building_armbase.transpose() * Eigen::Vector3d(0.0, 0.0, -g);
  return b;
}

ArmDynamics::ArmDynamics(const common::RobotModel& robot, const std::array<double, kArmDof>& armature_kgm2)
    : chain_(robot.Chain("arm_base", "flange")) {
  if (chain_.NumJoints() != kArmDof)
    throw std::invalid_argument(robot.source() + ": the chain arm_base -> flange has " +
                                std::to_string(chain_.NumJoints()) + " joints, expected 6");
  std::vector<int> chain_joints;
  for (const auto& s : chain_.segments()) chain_joints.push_back(s.joint_index);
  for (int i = 0; i < kArmDof; ++i) {
    const common::Joint& J = robot.joints()[chain_joints[i]];
    armature_[i] = armature_kgm2[i];
    effort_[i] = J.effort_limit;
    lower_[i] = J.lower;
    upper_[i] = J.upper;
    velocity_[i] = J.velocity_limit;
    // Lump the subtree of the child link, stopping at the next chain joint.
    const int next = i + 1 < kArmDof ? chain_joints[i + 1] : -1;
    double m = 0.0;
    Eigen::Vector3d mc = Eigen::Vector3d::Zero();
    Eigen::Matrix3d I_origin = Eigen::Matrix3d::Zero();   // about the body origin
    std::function<void(int, const common::Rigidd&)> add = [&](int link, const common::Rigidd& T_body_link) {
      const common::Link& L = robot.links()[link];
      if (L.mass_kg > 0.0) {
        const Eigen::Vector3d c = T_body_link * L.com_m;
        const Eigen::Matrix3d Ic = T_body_link.R * L.inertia_com * T_body_link.R.transpose();
        m += L.mass_kg;
        mc += L.mass_kg * c;
        I_origin += Ic + L.mass_kg * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
      }
      for (int cj : L.child_joints) {
        if (cj == next) continue;
        const common::Joint& C = robot.joints()[cj];   // movable non-chain joints (marker) at zero
        add(C.child_link, T_body_link * C.T_parent_child);
      }
    };
    add(J.child_link, common::Rigidd());
    Body& b = bodies_[i];
    b.mass_kg = m;
    if (m > 0.0) {
      b.com_m = mc / m;
      b.inertia_com = I_origin - m * (b.com_m.squaredNorm() * Eigen::Matrix3d::Identity() - b.com_m * b.com_m.transpose());
    }
  }
}

double ArmDynamics::total_mass_kg() const {
  double m = 0.0;
  for (const auto& b : bodies_) m += b.mass_kg;
  return m;
}

ArmVec ArmDynamics::InverseDynamics(const ArmVec& q, const ArmVec& dq, const ArmVec& ddq,
                                    const BaseMotion& base) const {
  // Forward: velocities and accelerations of each body in its own frame
  // (gravity enters as an upward acceleration of the base).
  std::array<Eigen::Matrix3d, kArmDof> R;   // R_{i-1,i}
  std::array<Eigen::Vector3d, kArmDof> p;   // origin of i in i-1
  std::array<Eigen::Vector3d, kArmDof> F, Nm;
  Eigen::Vector3d w = base.omega_radps, dw = base.domega_radps2, a = base.accel_mps2 - base.gravity_mps2;
  for (int i = 0; i < kArmDof; ++i) {
    const common::Rigidd T = chain_.SegmentTransform<double>(static_cast<std::size_t>(i), q[i]);
    R[i] = T.R;
    p[i] = T.p;
    const Eigen::Vector3d& z = chain_.segments()[i].axis;
    const Eigen::Matrix3d Rt = T.R.transpose();
    const Eigen::Vector3d a_new = Rt * (a + dw.cross(T.p) + w.cross(w.cross(T.p)));
    const Eigen::Vector3d w_par = Rt * w;
    w = w_par + dq[i] * z;
    dw = Rt * dw + w_par.cross(dq[i] * z) + ddq[i] * z;
    a = a_new;
    const Body& b = bodies_[i];
    const Eigen::Vector3d ac = a + dw.cross(b.com_m) + w.cross(w.cross(b.com_m));
    F[i] = b.mass_kg * ac;
    Nm[i] = b.inertia_com * dw + w.cross(b.inertia_com * w);
  }
  // Backward: forces and moments at each joint.
  ArmVec tau;
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  for (int i = kArmDof - 1; i >= 0; --i) {
    Eigen::Vector3d f_child = Eigen::Vector3d::Zero(), n_child = Eigen::Vector3d::Zero();
    if (i + 1 < kArmDof) {
      f_child = R[i + 1] * f;
      n_child = R[i + 1] * n + p[i + 1].cross(f_child);
    }
    const Body& b = bodies_[i];
    f = F[i] + f_child;
    n = Nm[i] + n_child + b.com_m.cross(F[i]);
    tau[i] = n.dot(chain_.segments()[i].axis) + armature_[i] * ddq[i];
  }
  return tau;
}

ArmVec ArmDynamics::Gravity(const ArmVec& q, const BaseMotion& base) const {
  BaseMotion g;
  g.gravity_mps2 = base.gravity_mps2;
  return InverseDynamics(q, ArmVec::Zero(), ArmVec::Zero(), g);
}

ArmMat ArmDynamics::MassMatrix(const ArmVec& q) const {
  BaseMotion none;
  none.gravity_mps2.setZero();
  ArmMat M;
  for (int j = 0; j < kArmDof; ++j) M.col(j) = InverseDynamics(q, ArmVec::Zero(), ArmVec::Unit(j), none);
  return M;
}

}  // namespace waco::control
