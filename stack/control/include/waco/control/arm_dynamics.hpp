#pragma once
// Inverse dynamics of the Jaco2 arm by the recursive Newton-Euler algorithm, from
// the URDF inertias (robot_models/waco/waco.urdf) and the reflected rotor inertias
// (tau_j += armature_j * ddq_j; the stack's own figures, control.yaml). Each moving body lumps the links
// rigidly attached to it (flange, tool, marker at rest, sensor head); the marker's
// spring joint is taken at zero compression.
//
// The arm base may move: BaseMotion gives its angular velocity and acceleration,
// the acceleration of its origin and gravity, all in arm_base coordinates, so the
// same code serves a level, a tilted and an accelerating base. Joint friction and
// damping are not modelled (on purpose; the controller's feedback
// handles them).

#include <array>
#include <vector>

#include "waco/common/robot_model.hpp"

namespace waco::control {

inline constexpr int kArmDof = 6;
using ArmVec = Eigen::Matrix<double, kArmDof, 1>;
using ArmMat = Eigen::Matrix<double, kArmDof, kArmDof>;

// Motion of the arm_base frame, expressed in arm_base coordinates.
struct BaseMotion {
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};     // gravity vector (level base: -9.81 z)
  Eigen::Vector3d omega_radps = Eigen::Vector3d::Zero();     // angular velocity of arm_base
  Eigen::Vector3d domega_radps2 = Eigen::Vector3d::Zero();   // its angular acceleration
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();   // acceleration of the arm_base origin
  // Gravity for a base with the given attitude (R_building_armbase).
  static BaseMotion Tilted(const Eigen::Matrix3d& R_building_armbase, double g_mps2 = 9.81);
};

class ArmDynamics {
 public:
  // Bodies: the child links of j1..j6 (the chain arm_base -> flange) with
  // everything rigidly attached to them.
  // armature_kgm2: the reflected rotor inertia of j1..j6 (kg m^2).
  ArmDynamics(const common::RobotModel& robot, const std::array<double, kArmDof>& armature_kgm2);

  // tau = M(q) ddq + c(q, dq) + g(q) for the given base motion, with the armature.
  ArmVec InverseDynamics(const ArmVec& q, const ArmVec& dq, const ArmVec& ddq, const BaseMotion& base = {}) const;
  ArmVec Gravity(const ArmVec& q, const BaseMotion& base = {}) const;
  // Joint-space inertia including the armature (columns by unit accelerations).
  ArmMat MassMatrix(const ArmVec& q) const;

  const ArmVec& effort_limit() const { return effort_; }
  const ArmVec& lower() const { return lower_; }
  const ArmVec& upper() const { return upper_; }
  const ArmVec& velocity_limit() const { return velocity_; }
  const ArmVec& armature() const { return armature_; }
  const common::KinematicChain& chain() const { return chain_; }
  double total_mass_kg() const;

  // Lumped rigid body of each moving link, in its link frame.
  struct Body {
    double mass_kg = 0.0;
    Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();   // about the com, link axes
  };
  const std::array<Body, kArmDof>& bodies() const { return bodies_; }

 private:
  common::KinematicChain chain_;
  std::array<Body, kArmDof> bodies_;
  ArmVec armature_, effort_, lower_, upper_, velocity_;
};

inline ArmVec ToArmVec(const std::array<double, kArmDof>& a) { return Eigen::Map<const ArmVec>(a.data()); }
inline std::array<double, kArmDof> ToArray(const ArmVec& v) {
  std::array<double, kArmDof> a{};
  Eigen::Map<ArmVec>(a.data()) = v;
  return a;
}

}  // namespace waco::control
