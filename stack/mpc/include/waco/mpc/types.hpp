#pragma once
// Dimensions and vector types of the whole-body MPC (paper Sec. III-D.2).
//
//   state x = (x_b, y_b, theta_b, q0..q5)     base pose in the building's horizontal
//                                               plane (m, m, rad), arm joints (rad,
//                                               Kinova's angle convention, j1..j6)
//   input u = (v_b, dtheta_b, dq0..dq5)       base forward speed (m/s), yaw rate
//                                               (rad/s), joint rates (rad/s)

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace waco::mpc {

inline constexpr int kNx = 9;   // state dimension
inline constexpr int kNu = 8;   // input dimension
inline constexpr int kNq = 6;   // arm joints

// State indices.
inline constexpr int kIx = 0, kIy = 1, kItheta = 2, kIq = 3;
// Input indices.
inline constexpr int kIv = 0, kIomega = 1, kIdq = 2;

using StateVector = Eigen::Matrix<double, kNx, 1>;
using InputVector = Eigen::Matrix<double, kNu, 1>;
using JointVector = Eigen::Matrix<double, kNq, 1>;
using StateMatrix = Eigen::Matrix<double, kNx, kNx>;     // A, l_xx, V_xx
using InputMatrix = Eigen::Matrix<double, kNx, kNu>;     // B
using InputHessian = Eigen::Matrix<double, kNu, kNu>;    // l_uu
using FeedbackGain = Eigen::Matrix<double, kNu, kNx>;    // K, l_ux

// A pose in the building frame.
struct Pose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

// Quadratic model of a cost around (x, u): c + l_x' dx + l_u' du + 1/2 [dx du]' H [dx du].
struct CostQuadratic {
  double c = 0.0;
  StateVector lx = StateVector::Zero();
  InputVector lu = InputVector::Zero();
  StateMatrix lxx = StateMatrix::Zero();
  InputHessian luu = InputHessian::Zero();
  FeedbackGain lux = FeedbackGain::Zero();
  void SetZero() {
    c = 0.0;
    lx.setZero();
    lu.setZero();
    lxx.setZero();
    luu.setZero();
    lux.setZero();
  }
};

}  // namespace waco::mpc
