#include "waco/estimation/state.hpp"

namespace waco::estimation {

void NavState::ToArray(double* x) const {
  for (int k = 0; k < 3; ++k) x[k] = p[k];
  const Eigen::Quaterniond qn = q.normalized();
  x[3] = qn.x();
  x[4] = qn.y();
  x[5] = qn.z();
  x[6] = qn.w();
  for (int k = 0; k < 3; ++k) {
    x[7 + k] = v[k];
    x[10 + k] = bg[k];
    x[13 + k] = ba[k];
  }
}

NavState NavState::FromArray(const double* x) {
  NavState s;
  s.p = Eigen::Vector3d(x[0], x[1], x[2]);
  s.q = Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized();
  s.v = Eigen::Vector3d(x[7], x[8], x[9]);
  s.bg = Eigen::Vector3d(x[10], x[11], x[12]);
  s.ba = Eigen::Vector3d(x[13], x[14], x[15]);
  return s;
}

bool StateManifold::Plus(const double* x, const double* d, double* out) const {
  for (int k = 0; k < 3; ++k) out[k] = x[k] + d[k];
  double dq[4];
  QuatExp<double>(Eigen::Vector3d(d[3], d[4], d[5]), dq);
  QuatMul(x + 3, dq, out + 3);
  const double n = std::sqrt(out[3] * out[3] + out[4] * out[4] + out[5] * out[5] + out[6] * out[6]);
  for (int k = 3; k < 7; ++k) out[k] /= n;
  for (int k = 0; k < 9; ++k) out[7 + k] = x[7 + k] + d[6 + k];
  return true;
}

bool StateManifold::PlusJacobian(const double* x, double* jac) const {
  Eigen::Map<Eigen::Matrix<double, kStateSize, kTangentSize, Eigen::RowMajor>> J(jac);
  J.setZero();
  J.block<3, 3>(0, 0).setIdentity();
  const double qx = x[3], qy = x[4], qz = x[5], qw = x[6];
  // d(q * [d/2, 1]) / d(d) at d = 0.
  J.block<4, 3>(3, 3) << qw, -qz, qy, qz, qw, -qx, -qy, qx, qw, -qx, -qy, -qz;
  J.block<4, 3>(3, 3) *= 0.5;
  J.block<9, 9>(7, 6).setIdentity();
  return true;
}

bool StateManifold::Minus(const double* y, const double* x, double* d) const {
  StateMinus<double>(y, x, d);
  return true;
}

bool StateManifold::MinusJacobian(const double* x, double* jac) const {
  Eigen::Map<Eigen::Matrix<double, kTangentSize, kStateSize, Eigen::RowMajor>> J(jac);
  J.setZero();
  J.block<3, 3>(0, 0).setIdentity();
  const double qx = x[3], qy = x[4], qz = x[5], qw = x[6];
  // Left inverse of the quaternion block of PlusJacobian (its columns are
  // orthogonal with norm 1/2).
  J.block<3, 4>(3, 3) << qw, qz, -qy, -qx, -qz, qw, qx, -qy, qy, -qx, qw, -qz;
  J.block<3, 4>(3, 3) *= 2.0;
  J.block<9, 9>(6, 7).setIdentity();
  return true;
}

}  // namespace waco::estimation
