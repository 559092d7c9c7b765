#pragma once
// The MPC's kinematic plant (paper Sec. III-D.2): a unicycle base in the building's
// horizontal plane and six integrators for the arm joints,
//
//   x_b' = v_b cos(theta_b),  y_b' = v_b sin(theta_b),  theta_b' = dtheta_b,  q' = dq,
//
// discretized per stage of length dt with the midpoint rule ("rk2": the heading
// at the middle of the step, exact for straight lines and second order on arcs)
// or explicit Euler. The joint part is exact for piecewise-constant inputs.
//
// End-effector map xi(x) = T_building_planar(x_b, y_b, theta_b) * T_planar_base *
// T_base_armbase * chain_armbase_ee(q), templated on the scalar so that ceres::Jet
// differentiates it. T_planar_base carries what the planar state does not: the
// base's height and roll/pitch (from the estimator), a fixed offset per solve
// (identity for a level base on a floor at z = 0).

#include <array>
#include <string>

#include "waco/common/robot_model.hpp"
#include "waco/mpc/types.hpp"

namespace waco::mpc {

enum class Integrator { kEuler, kMidpoint };
Integrator ParseIntegrator(const std::string& name);   // "euler" | "rk2"; throws std::invalid_argument

class WholeBodyModel {
 public:
  // Uses the chain arm_base -> ee and the fixed transform base_link -> arm_base.
  explicit WholeBodyModel(const common::RobotModel& robot, Integrator integrator = Integrator::kMidpoint);

  StateVector Step(const StateVector& x, const InputVector& u, double dt) const;
  // A = df/dx, B = df/du of Step.
  void StepJacobians(const StateVector& x, const InputVector& u, double dt, StateMatrix& A, InputMatrix& B) const;

  template <class T>
  common::Rigid<T> EePose(const T* x, const common::Rigidd& T_planar_base) const;
  Pose EePose(const StateVector& x, const common::Rigidd& T_planar_base) const;

  const common::KinematicChain& chain() const { return chain_; }
  const common::Rigidd& T_base_armbase() const { return T_base_armbase_; }
  Integrator integrator() const { return integrator_; }
  // URDF joint data of j1..j6; continuous joints have infinite position limits.
  const JointVector& joint_lower() const { return lower_; }
  const JointVector& joint_upper() const { return upper_; }
  const JointVector& joint_velocity_limit() const { return vel_limit_; }
  bool continuous(int joint) const { return continuous_[joint]; }

 private:
  common::KinematicChain chain_;
  common::Rigidd T_base_armbase_;
  Integrator integrator_;
  JointVector lower_, upper_, vel_limit_;
  std::array<bool, kNq> continuous_{};
};

// Splits an estimated 3-D base pose into the MPC's planar state (x, y, yaw of
// base_link in the building frame) and the fixed offset T_planar_base (height,
// roll, pitch) such that T_building_base = PlanarPose(x, y, yaw) * T_planar_base.
StateVector PlanarStateFromPose(const common::Rigidd& T_building_base, const JointVector& q_rad,
                                common::Rigidd* T_planar_base);

template <class T>
common::Rigid<T> WholeBodyModel::EePose(const T* x, const common::Rigidd& T_planar_base) const {
  const common::Rigid<T> T_b_planar = common::PlanarPose<T>(x[kIx], x[kIy], x[kItheta]);
  const common::Rigidd T_planar_armbase = T_planar_base * T_base_armbase_;
  return T_b_planar * T_planar_armbase.cast<T>() * chain_.Pose<T>(x + kIq);
}

}  // namespace waco::mpc
