#include "waco/estimation/imu_preintegration.hpp"

#include <cmath>

#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"

namespace waco::estimation {

void ImuNoise::Validate() const {
  common::RequirePositive(gyro_noise_density, "gyro_noise_density");
  common::RequirePositive(accel_noise_density, "accel_noise_density");
  common::RequirePositive(gyro_bias_random_walk, "gyro_bias_random_walk");
  common::RequirePositive(accel_bias_random_walk, "accel_bias_random_walk");
  common::RequireInRange(noise_inflation, 1.0, 100.0, "noise_inflation");
}

Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& w) {
  const double th = w.norm();
  const Eigen::Matrix3d W = common::Skew<double>(w);
  if (th < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * W;
  return Eigen::Matrix3d::Identity() - (1 - std::cos(th)) / (th * th) * W + (th - std::sin(th)) / (th * th * th) * W * W;
}

void ImuPreintegration::Reset(const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  dt_ = 0.0;
  dR_.setIdentity();
  dv_.setZero();
  dp_.setZero();
  cov_.setZero();
  bg_ = bg;
  ba_ = ba;
  dR_dbg_.setZero();
  dv_dbg_.setZero();
  dv_dba_.setZero();
  dp_dbg_.setZero();
  dp_dba_.setZero();
}

void ImuPreintegration::Integrate(double dt, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                                  const ImuNoise& noise) {
  const Eigen::Vector3d w = gyro - bg_;
  const Eigen::Vector3d a = accel - ba_;
  const Eigen::Matrix3d dRi = common::ExpSO3<double>(w * dt);
  const Eigen::Matrix3d Jr = RightJacobianSO3(w * dt);
  const Eigen::Matrix3d A = common::Skew<double>(a);

  // Bias Jacobians (before updating the increments, which they reference).
  dp_dba_ += dv_dba_ * dt - 0.5 * dR_ * dt * dt;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * dR_ * A * dR_dbg_ * dt * dt;
  dv_dba_ += -dR_ * dt;
  dv_dbg_ += -dR_ * A * dR_dbg_ * dt;
  dR_dbg_ = dRi.transpose() * dR_dbg_ - Jr * dt;

  // Covariance propagation of [d_theta, d_v, d_p].
  Eigen::Matrix<double, 9, 9> F = Eigen::Matrix<double, 9, 9>::Identity();
  F.block<3, 3>(0, 0) = dRi.transpose();
  F.block<3, 3>(3, 0) = -dR_ * A * dt;
  F.block<3, 3>(6, 0) = -0.5 * dR_ * A * dt * dt;
  F.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt;
  Eigen::Matrix<double, 9, 6> G = Eigen::Matrix<double, 9, 6>::Zero();
  G.block<3, 3>(0, 0) = Jr * dt;
  G.block<3, 3>(3, 3) = dR_ * dt;
  G.block<3, 3>(6, 3) = 0.5 * dR_ * dt * dt;
  const double k = noise.noise_inflation;
  // Continuous densities to per-sample variances: sigma_d^2 = density^2 / dt.
  const double sg2 = std::pow(k * noise.gyro_noise_density, 2) / dt;
  const double sa2 = std::pow(k * noise.accel_noise_density, 2) / dt;
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  Q.diagonal() << sg2, sg2, sg2, sa2, sa2, sa2;
  cov_ = F * cov_ * F.transpose() + G * Q * G.transpose();

  // Increments.
  dp_ += dv_ * dt + 0.5 * dR_ * a * dt * dt;
  dv_ += dR_ * a * dt;
  dR_ = dR_ * dRi;
  // Keep dR a rotation.
  const Eigen::Quaterniond q(dR_);
  dR_ = q.normalized().toRotationMatrix();
  dt_ += dt;
}

}  // namespace waco::estimation
