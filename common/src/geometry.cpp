#include "waco/common/geometry.hpp"

#include <cmath>

#include <algorithm>

namespace waco::common {

Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  if (std::abs(R(2, 0)) > 1.0 - 1e-12) {
    // Gimbal lock (pitch = -+90 deg): only roll -+ yaw is defined; take yaw = 0.
    if (R(2, 0) < 0) return {std::atan2(R(0, 1), R(1, 1)), M_PI / 2, 0.0};
    return {std::atan2(-R(0, 1), R(1, 1)), -M_PI / 2, 0.0};
  }
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

double YawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double WrapHeading(double a) { return a > -M_PI && a <= M_PI ? a : WrapAngle(a); }

double WrapAngle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double RotationAngleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace waco::common
