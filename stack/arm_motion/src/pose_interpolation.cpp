#include "waco/arm_motion/pose_interpolation.hpp"

#include <algorithm>
#include <stdexcept>

namespace waco::arm_motion {

double SmoothProfile(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}
double SmoothProfileRate(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return 30.0 * u * u * (1.0 - u) * (1.0 - u);
}
double SmoothProfileAccel(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
}

PoseInterpolation::PoseInterpolation(const common::Rigidd& from, const common::Rigidd& to, double duration_s)
    : from_(from), to_(to), q0_(from.R), q1_(to.R), duration_(duration_s) {
  if (!(duration_s > 0)) throw std::invalid_argument("PoseInterpolation: duration must be positive");
  if (q0_.dot(q1_) < 0) q1_.coeffs() *= -1.0;   // the short way round
}

common::Rigidd PoseInterpolation::At(double t) const {
  const double s = SmoothProfile(t / duration_);
  common::Rigidd T;
  T.p = (1.0 - s) * from_.p + s * to_.p;
  T.R = q0_.slerp(s, q1_).toRotationMatrix();
  return T;
}

double PoseInterpolation::MinimumDuration(const common::Rigidd& from, const common::Rigidd& to, double v_max,
                                          double w_max) {
  const double d = (to.p - from.p).norm();
  const double a = Eigen::AngleAxisd(to.R * from.R.transpose()).angle();
  const double peak = 15.0 / 8.0;   // max of SmoothProfileRate
  return std::max({1e-3, peak * d / v_max, peak * a / w_max});
}

}  // namespace waco::arm_motion
