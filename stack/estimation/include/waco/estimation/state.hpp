#pragma once
// The estimator's state: pose, velocity and biases of the IMU in the building
// frame, as one 16-double parameter block [p(3), q(4: x y z w), v(3), b_g(3),
// b_a(3)] with a 15-dimensional tangent space [d_p, d_theta, d_v, d_b_g, d_b_a],
// the rotation perturbed on the right (in the IMU frame): q (+) d = q * Exp(d_theta).
// The quaternion algebra is templated so that Ceres Jets differentiate it.

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace waco::estimation {

inline constexpr int kStateSize = 16;
inline constexpr int kTangentSize = 15;

struct NavState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  void ToArray(double* x) const;
  static NavState FromArray(const double* x);
};

// Quaternions as arrays in Eigen order (x, y, z, w).
template <class T>
void QuatMul(const T* a, const T* b, T* out) {
  const T x = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
  const T y = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
  const T z = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
  const T w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
  out[0] = x;
  out[1] = y;
  out[2] = z;
  out[3] = w;
}

template <class T>
void QuatConj(const T* a, T* out) {
  out[0] = -a[0];
  out[1] = -a[1];
  out[2] = -a[2];
  out[3] = a[3];
}

// Rotates v by the unit quaternion q.
template <class T>
Eigen::Matrix<T, 3, 1> QuatRotate(const T* q, const Eigen::Matrix<T, 3, 1>& v) {
  const Eigen::Matrix<T, 3, 1> u(q[0], q[1], q[2]);
  const Eigen::Matrix<T, 3, 1> t = T(2) * u.cross(v);
  return v + q[3] * t + u.cross(t);
}

// Rotation vector of a unit quaternion (shortest way), safe at identity.
template <class T>
Eigen::Matrix<T, 3, 1> QuatLog(const T* q) {
  using std::atan2;
  using std::sqrt;
  T w = q[3];
  Eigen::Matrix<T, 3, 1> u(q[0], q[1], q[2]);
  if (w < T(0)) {
    w = -w;
    u = -u;
  }
  const T n2 = u.squaredNorm();
  if (n2 < T(1e-12)) return T(2) / w * u * (T(1) - n2 / (T(3) * w * w));
  const T n = sqrt(n2);
  return T(2) * atan2(n, w) / n * u;
}

// Unit quaternion of a rotation vector, safe at zero.
template <class T>
void QuatExp(const Eigen::Matrix<T, 3, 1>& w, T* q) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T th2 = w.squaredNorm();
  if (th2 < T(1e-12)) {
    q[0] = T(0.5) * w[0];
    q[1] = T(0.5) * w[1];
    q[2] = T(0.5) * w[2];
    q[3] = T(1) - th2 / T(8);
    return;
  }
  const T th = sqrt(th2);
  const T s = sin(T(0.5) * th) / th;
  q[0] = s * w[0];
  q[1] = s * w[1];
  q[2] = s * w[2];
  q[3] = cos(T(0.5) * th);
}

// y (-) x in the tangent space, templated (the prior residual uses it).
template <class T>
void StateMinus(const T* y, const double* x, T* d) {
  for (int k = 0; k < 3; ++k) d[k] = y[k] - T(x[k]);
  T xq_inv[4] = {T(-x[3]), T(-x[4]), T(-x[5]), T(x[6])};
  T dq[4];
  QuatMul(xq_inv, y + 3, dq);
  const Eigen::Matrix<T, 3, 1> th = QuatLog(dq);
  for (int k = 0; k < 3; ++k) d[3 + k] = th[k];
  for (int k = 0; k < 9; ++k) d[6 + k] = y[7 + k] - T(x[7 + k]);
}

class StateManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kStateSize; }
  int TangentSize() const override { return kTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace waco::estimation
