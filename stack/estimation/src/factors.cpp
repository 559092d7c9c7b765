#include "waco/estimation/factors.hpp"

#include <Eigen/Cholesky>

namespace waco::estimation {

template <int N>
Eigen::Matrix<double, N, N> SqrtInformation(const Eigen::Matrix<double, N, N>& covariance) {
  const Eigen::Matrix<double, N, N> info = covariance.inverse();
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(0.5 * (info + info.transpose()));
  return llt.matrixU();
}
template Eigen::Matrix<double, 6, 6> SqrtInformation<6>(const Eigen::Matrix<double, 6, 6>&);
template Eigen::Matrix<double, 15, 15> SqrtInformation<15>(const Eigen::Matrix<double, 15, 15>&);

ImuFactor::ImuFactor(const ImuPreintegration& p, const Eigen::Vector3d& g, const ImuNoise& noise)
    : pre(p), gravity(g) {
  Mat15 cov = Mat15::Zero();
  cov.topLeftCorner<9, 9>() = pre.covariance();
  const double dt = std::max(pre.dt(), 1e-6);
  cov.block<3, 3>(9, 9) = Eigen::Matrix3d::Identity() * noise.gyro_bias_random_walk * noise.gyro_bias_random_walk * dt;
  cov.block<3, 3>(12, 12) =
      Eigen::Matrix3d::Identity() * noise.accel_bias_random_walk * noise.accel_bias_random_walk * dt;
  // A floor on the increments' variance keeps very short intervals well posed.
  cov.topLeftCorner<9, 9>() += 1e-12 * Eigen::Matrix<double, 9, 9>::Identity();
  sqrt_info = SqrtInformation<15>(cov);
  const Eigen::Quaterniond q(pre.dR());
  dq[0] = q.x();
  dq[1] = q.y();
  dq[2] = q.z();
  dq[3] = q.w();
}

ceres::CostFunction* ImuFactor::Create(const ImuPreintegration& pre, const Eigen::Vector3d& g, const ImuNoise& noise) {
  return new ceres::AutoDiffCostFunction<ImuFactor, 15, kStateSize, kStateSize>(new ImuFactor(pre, g, noise));
}

OdometryFactor::OdometryFactor(const OdometryMeasurement& meas, const common::Rigidd& T_imu_base) : m(meas) {
  const Eigen::Quaterniond q(T_imu_base.R);
  q_ib[0] = q.x();
  q_ib[1] = q.y();
  q_ib[2] = q.z();
  q_ib[3] = q.w();
  t_ib = T_imu_base.p;
}

ceres::CostFunction* OdometryFactor::Create(const OdometryMeasurement& m, const common::Rigidd& T_imu_base) {
  return new ceres::AutoDiffCostFunction<OdometryFactor, 6, kStateSize, kStateSize>(new OdometryFactor(m, T_imu_base));
}

PoseFactor::PoseFactor(const common::Rigidd& T_bl, const Mat6& covariance, const common::Rigidd& T_il) {
  const Eigen::Quaterniond qm(T_bl.R);
  q_m[0] = qm.x();
  q_m[1] = qm.y();
  q_m[2] = qm.z();
  q_m[3] = qm.w();
  p_m = T_bl.p;
  const Eigen::Quaterniond q(T_il.R);
  q_il[0] = q.x();
  q_il[1] = q.y();
  q_il[2] = q.z();
  q_il[3] = q.w();
  t_il = T_il.p;
  sqrt_info = SqrtInformation<6>(covariance);
}

ceres::CostFunction* PoseFactor::Create(const common::Rigidd& T_bl, const Mat6& covariance, const common::Rigidd& T_il) {
  return new ceres::AutoDiffCostFunction<PoseFactor, 6, kStateSize>(new PoseFactor(T_bl, covariance, T_il));
}

PriorFactor::PriorFactor(const double* x, const Mat15& S_, const Vec15& e_) : S(S_), e(e_) {
  std::copy(x, x + kStateSize, x_lin);
}

ceres::CostFunction* PriorFactor::Create(const double* x, const Mat15& S, const Vec15& e) {
  return new ceres::AutoDiffCostFunction<PriorFactor, 15, kStateSize>(new PriorFactor(x, S, e));
}

}  // namespace waco::estimation
