#pragma once
// Residuals of the moving-horizon estimator (ConFusion's design, paper Sec. III-A),
// each templated on the scalar so that Ceres differentiates it automatically, and
// each weighted by its square-root information:
//
//   ImuFactor       15: rotation, velocity, position and bias random walk between
//                       two states, from preintegrated IMU samples.
//   OdometryFactor   6: relative motion of the base between two states from the
//                       wheels (two-wheel differential-drive model); weak while
//                       the wheels turn (skid-steer slip), strong at standstill.
//   PoseFactor       6: absolute pose of the lidar from ICP, at the scan's time.
//   PriorFactor     15: the marginalized past, S (x (-) x_lin) + e.
//
// States are 16-double blocks (state.hpp); residual rotations are rotation vectors.

#include <ceres/ceres.h>

#include "waco/common/geometry.hpp"
#include "waco/estimation/imu_preintegration.hpp"
#include "waco/estimation/state.hpp"

namespace waco::estimation {

using Mat15 = Eigen::Matrix<double, 15, 15>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec15 = Eigen::Matrix<double, 15, 1>;

struct ImuFactor {
  ImuFactor(const ImuPreintegration& pre, const Eigen::Vector3d& gravity, const ImuNoise& noise);
  template <class T>
  bool operator()(const T* xi, const T* xj, T* residual) const;
  static ceres::CostFunction* Create(const ImuPreintegration& pre, const Eigen::Vector3d& gravity,
                                     const ImuNoise& noise);
  ImuPreintegration pre;
  Eigen::Vector3d gravity;
  Mat15 sqrt_info;
  double dq[4];   // pre.dR() as a quaternion
};

// Wheel odometry between two states: the base moved `distance_m` along its
// heading and turned `yaw_rad` (from the encoders), with the given confidence.
struct OdometryMeasurement {
  double distance_m = 0.0;
  double yaw_rad = 0.0;
  Eigen::Matrix<double, 6, 1> sigma;   // [x, y, z (m), roll, pitch, yaw (rad)] in the base frame at i
};

struct OdometryFactor {
  OdometryFactor(const OdometryMeasurement& m, const common::Rigidd& T_imu_base);
  template <class T>
  bool operator()(const T* xi, const T* xj, T* residual) const;
  static ceres::CostFunction* Create(const OdometryMeasurement& m, const common::Rigidd& T_imu_base);
  OdometryMeasurement m;
  double q_ib[4];
  Eigen::Vector3d t_ib;
};

// Absolute pose of the lidar; covariance over [rotation (building frame, left),
// position] (rad, m).
struct PoseFactor {
  PoseFactor(const common::Rigidd& T_building_lidar, const Mat6& covariance, const common::Rigidd& T_imu_lidar);
  template <class T>
  bool operator()(const T* x, T* residual) const;
  static ceres::CostFunction* Create(const common::Rigidd& T_building_lidar, const Mat6& covariance,
                                     const common::Rigidd& T_imu_lidar);
  double q_m[4];
  Eigen::Vector3d p_m;
  double q_il[4];
  Eigen::Vector3d t_il;
  Mat6 sqrt_info;
};

struct PriorFactor {
  PriorFactor(const double* x_lin, const Mat15& S, const Vec15& e);
  template <class T>
  bool operator()(const T* x, T* residual) const;
  static ceres::CostFunction* Create(const double* x_lin, const Mat15& S, const Vec15& e);
  double x_lin[kStateSize];
  Mat15 S;
  Vec15 e;
};

// Upper-triangular square root of the inverse of a covariance.
template <int N>
Eigen::Matrix<double, N, N> SqrtInformation(const Eigen::Matrix<double, N, N>& covariance);

// ------------------------------------------------------------------ templates

template <class T>
bool ImuFactor::operator()(const T* xi, const T* xj, T* r) const {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const V3 pi(xi[0], xi[1], xi[2]), pj(xj[0], xj[1], xj[2]);
  const V3 vi(xi[7], xi[8], xi[9]), vj(xj[7], xj[8], xj[9]);
  const V3 bgi(xi[10], xi[11], xi[12]), bgj(xj[10], xj[11], xj[12]);
  const V3 bai(xi[13], xi[14], xi[15]), baj(xj[13], xj[14], xj[15]);
  const V3 dbg = bgi - pre.gyro_bias_lin().cast<T>();
  const V3 dba = bai - pre.accel_bias_lin().cast<T>();
  // Bias-corrected increments.
  T dq_corr[4], dq_c[4];
  QuatExp<T>(pre.dR_dbg().cast<T>() * dbg, dq_corr);
  const T dq_t[4] = {T(dq[0]), T(dq[1]), T(dq[2]), T(dq[3])};
  QuatMul(dq_t, dq_corr, dq_c);
  const V3 dv_c = pre.dv().cast<T>() + pre.dv_dbg().cast<T>() * dbg + pre.dv_dba().cast<T>() * dba;
  const V3 dp_c = pre.dp().cast<T>() + pre.dp_dbg().cast<T>() * dbg + pre.dp_dba().cast<T>() * dba;
  const T dt = T(pre.dt());
  const V3 g = gravity.cast<T>();
  T qi_inv[4], tmp[4], err[4], dq_c_inv[4];
  QuatConj(xi + 3, qi_inv);
  QuatConj(dq_c, dq_c_inv);
  QuatMul(qi_inv, xj + 3, tmp);
  QuatMul(dq_c_inv, tmp, err);
  Eigen::Matrix<T, 15, 1> res;
  res.template segment<3>(0) = QuatLog(err);
  res.template segment<3>(3) = QuatRotate(qi_inv, V3(vj - vi - g * dt)) - dv_c;
  res.template segment<3>(6) = QuatRotate(qi_inv, V3(pj - pi - vi * dt - T(0.5) * g * dt * dt)) - dp_c;
  res.template segment<3>(9) = bgj - bgi;
  res.template segment<3>(12) = baj - bai;
  Eigen::Map<Eigen::Matrix<T, 15, 1>> out(r);
  out = sqrt_info.cast<T>() * res;
  return true;
}

template <class T>
bool OdometryFactor::operator()(const T* xi, const T* xj, T* r) const {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const T qib[4] = {T(q_ib[0]), T(q_ib[1]), T(q_ib[2]), T(q_ib[3])};
  // Base poses at i and j.
  T qbi[4], qbj[4];
  QuatMul(xi + 3, qib, qbi);
  QuatMul(xj + 3, qib, qbj);
  const V3 pbi = V3(xi[0], xi[1], xi[2]) + QuatRotate(xi + 3, V3(t_ib.cast<T>()));
  const V3 pbj = V3(xj[0], xj[1], xj[2]) + QuatRotate(xj + 3, V3(t_ib.cast<T>()));
  T qbi_inv[4], dq[4];
  QuatConj(qbi, qbi_inv);
  QuatMul(qbi_inv, qbj, dq);
  const V3 d = QuatRotate(qbi_inv, V3(pbj - pbi));
  const V3 drot = QuatLog(dq);
  const double half = 0.5 * m.yaw_rad;
  const V3 d_pred(T(m.distance_m * std::cos(half)), T(m.distance_m * std::sin(half)), T(0));
  for (int k = 0; k < 3; ++k) r[k] = (d[k] - d_pred[k]) / T(m.sigma[k]);
  r[3] = drot[0] / T(m.sigma[3]);
  r[4] = drot[1] / T(m.sigma[4]);
  r[5] = (drot[2] - T(m.yaw_rad)) / T(m.sigma[5]);
  return true;
}

template <class T>
bool PoseFactor::operator()(const T* x, T* r) const {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const T qil[4] = {T(q_il[0]), T(q_il[1]), T(q_il[2]), T(q_il[3])};
  T ql[4];
  QuatMul(x + 3, qil, ql);
  const V3 pl = V3(x[0], x[1], x[2]) + QuatRotate(x + 3, V3(t_il.cast<T>()));
  const T qm_inv[4] = {T(-q_m[0]), T(-q_m[1]), T(-q_m[2]), T(q_m[3])};
  T err[4];
  QuatMul(ql, qm_inv, err);   // R_l R_m^T: left (building-frame) rotation error
  Eigen::Matrix<T, 6, 1> res;
  res.template head<3>() = QuatLog(err);
  res.template tail<3>() = pl - p_m.cast<T>();
  Eigen::Map<Eigen::Matrix<T, 6, 1>> out(r);
  out = sqrt_info.cast<T>() * res;
  return true;
}

template <class T>
bool PriorFactor::operator()(const T* x, T* r) const {
  T d[kTangentSize];
  StateMinus(x, x_lin, d);
  Eigen::Map<const Eigen::Matrix<T, 15, 1>> dm(d);
  Eigen::Map<Eigen::Matrix<T, 15, 1>> out(r);
  out = S.cast<T>() * dm + e.cast<T>();
  return true;
}

}  // namespace waco::estimation
