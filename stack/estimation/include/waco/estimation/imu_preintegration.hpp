#pragma once
// IMU preintegration between two estimator states (Forster et al., "On-Manifold
// Preintegration", 2017): the rotation, velocity and position increments in the
// frame of the first state, their covariance, and first-order Jacobians with
// respect to the biases so that a change of bias estimate needs no re-integration.

#include <Eigen/Core>

namespace waco::estimation {

struct ImuNoise {
  double gyro_noise_density = 0.01 * 0.017453292519943295;   // rad/s/sqrt(Hz), MTi-100 datasheet
  double accel_noise_density = 60e-6 * 9.80665;              // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 4.8e-6;                     // rad/s/sqrt(s)
  double accel_bias_random_walk = 1.5e-5;                    // m/s^2/sqrt(s)
  // Factor on the white-noise densities: vibration and unmodelled effects.
  double noise_inflation = 2.0;
  template <class V>
  void VisitFields(V& v) {
    v("gyro_noise_density", gyro_noise_density);
    v("accel_noise_density", accel_noise_density);
    v("gyro_bias_random_walk", gyro_bias_random_walk);
    v("accel_bias_random_walk", accel_bias_random_walk);
    v("noise_inflation", noise_inflation);
  }
  void Validate() const;
};

class ImuPreintegration {
 public:
  ImuPreintegration() { Reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()); }
  // Starts over with the bias linearization point.
  void Reset(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias);
  // One IMU interval of dt seconds with the (mid-interval) measurements.
  void Integrate(double dt, const Eigen::Vector3d& gyro_radps, const Eigen::Vector3d& accel_mps2, const ImuNoise& noise);

  double dt() const { return dt_; }
  const Eigen::Matrix3d& dR() const { return dR_; }
  const Eigen::Vector3d& dv() const { return dv_; }
  const Eigen::Vector3d& dp() const { return dp_; }
  // Covariance of [d_theta, d_v, d_p].
  const Eigen::Matrix<double, 9, 9>& covariance() const { return cov_; }
  const Eigen::Vector3d& gyro_bias_lin() const { return bg_; }
  const Eigen::Vector3d& accel_bias_lin() const { return ba_; }
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

 private:
  double dt_ = 0.0;
  Eigen::Matrix3d dR_;
  Eigen::Vector3d dv_, dp_;
  Eigen::Matrix<double, 9, 9> cov_;
  Eigen::Vector3d bg_, ba_;
  Eigen::Matrix3d dR_dbg_, dv_dbg_, dv_dba_, dp_dbg_, dp_dba_;
};

// Right Jacobian of SO(3).
Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& w);

}  // namespace waco::estimation
