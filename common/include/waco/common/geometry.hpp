#pragma once
// Rigid transforms templated on the scalar type, so that the same forward
// kinematics runs on double and on ceres::Jet (automatic differentiation).
//
// Notation: `T_a_b` is the pose of frame b in frame a; it maps points from b to a:
// p_a = T_a_b * p_b. Rotations compose as R_a_c = R_a_b * R_b_c.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace waco::common {

template <class T> using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T> using Mat3 = Eigen::Matrix<T, 3, 3>;

// A rigid transform (R, p) with a scalar type T.
template <class T>
struct Rigid {
  Mat3<T> R = Mat3<T>::Identity();
  Vec3<T> p = Vec3<T>::Zero();

  static Rigid Identity() { return Rigid(); }
  Rigid operator*(const Rigid& o) const { return Rigid{R * o.R, R * o.p + p}; }
  Vec3<T> operator*(const Vec3<T>& x) const { return R * x + p; }
  Rigid Inverse() const {
    Rigid out;
    out.R = R.transpose();
    out.p = -(out.R * p);
    return out;
  }
  template <class U>
  Rigid<U> cast() const {
    Rigid<U> o;
    o.R = R.template cast<U>();
    o.p = p.template cast<U>();
    return o;
  }
};

using Rigidd = Rigid<double>;

inline Rigidd FromIsometry(const Eigen::Isometry3d& T) { return Rigidd{T.linear(), T.translation()}; }
inline Eigen::Isometry3d ToIsometry(const Rigidd& T) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = T.R;
  out.translation() = T.p;
  return out;
}

// Rotation of angle q (rad) about the unit axis a (Rodrigues), for any scalar.
template <class T>
Mat3<T> AxisAngle(const Eigen::Vector3d& a, const T& q) {
  using std::cos;
  using std::sin;
  const T c = cos(q), s = sin(q), v = T(1) - c;
  Mat3<T> R;
  R(0, 0) = c + T(a.x() * a.x()) * v;
  R(0, 1) = T(a.x() * a.y()) * v - T(a.z()) * s;
  R(0, 2) = T(a.x() * a.z()) * v + T(a.y()) * s;
  R(1, 0) = T(a.y() * a.x()) * v + T(a.z()) * s;
  R(1, 1) = c + T(a.y() * a.y()) * v;
  R(1, 2) = T(a.y() * a.z()) * v - T(a.x()) * s;
  R(2, 0) = T(a.z() * a.x()) * v - T(a.y()) * s;
  R(2, 1) = T(a.z() * a.y()) * v + T(a.x()) * s;
  R(2, 2) = c + T(a.z() * a.z()) * v;
  return R;
}

// Rotation about z by yaw (rad).
template <class T>
Mat3<T> RotZ(const T& yaw) {
  using std::cos;
  using std::sin;
  Mat3<T> R = Mat3<T>::Identity();
  R(0, 0) = cos(yaw);
  R(0, 1) = -sin(yaw);
  R(1, 0) = sin(yaw);
  R(1, 1) = cos(yaw);
  return R;
}

// Planar pose (x, y, yaw) lifted to 3-D at height z = 0.
template <class T>
Rigid<T> PlanarPose(const T& x, const T& y, const T& yaw) {
  Rigid<T> out;
  out.R = RotZ(yaw);
  out.p << x, y, T(0);
  return out;
}

// Roll-pitch-yaw (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw);
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);

// Heading of the x axis of R projected on the horizontal plane (rad, (-pi, pi]).
double YawOf(const Eigen::Matrix3d& R);

// Wraps an angle to (-pi, pi] (a half turn is +pi), to within rounding (an
// angle in range may come back an ulp off). Finite in, finite out, for any
// magnitude; NaN and +-inf give NaN (refuse them where they enter: scenario
// files, task submission).
double WrapAngle(double a);
// A heading where it enters (a planner, a task, a scenario): one already in
// (-pi, pi] is returned unchanged, to the bit (goal yaws are compared
// exactly, and a rounding must not move a plan), anything else WrapAngle'd.
double WrapHeading(double a);

// Quaternion logarithm distance between two rotations (rad), in [0, pi].
double RotationAngleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B);

// Skew-symmetric matrix of v.
template <class T>
Mat3<T> Skew(const Vec3<T>& v) {
  Mat3<T> S;
  S << T(0), -v.z(), v.y(), v.z(), T(0), -v.x(), -v.y(), v.x(), T(0);
  return S;
}

// Exponential map of so(3) (rotation vector to matrix), any scalar; safe near 0.
template <class T>
Mat3<T> ExpSO3(const Vec3<T>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T th2 = w.squaredNorm();
  const Mat3<T> W = Skew(w);
  if (th2 < T(1e-16)) return Mat3<T>::Identity() + W;
  const T th = sqrt(th2);
  return Mat3<T>::Identity() + (sin(th) / th) * W + ((T(1) - cos(th)) / th2) * (W * W);
}

// Logarithm map of SO(3) (rotation matrix to rotation vector), double only.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

}  // namespace waco::common
