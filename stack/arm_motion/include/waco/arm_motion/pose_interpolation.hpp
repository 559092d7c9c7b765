#pragma once
// Smooth pose interpolation (paper Sec. III-D.3): a quintic time profile with zero
// velocity and acceleration at both ends, applied to a straight line in position
// and a slerp in orientation.

#include "waco/common/geometry.hpp"

namespace waco::arm_motion {

// s(u) = 10u^3 - 15u^4 + 6u^5 on u in [0, 1]; its first two derivatives vanish at 0 and 1.
double SmoothProfile(double u);
double SmoothProfileRate(double u);   // ds/du
double SmoothProfileAccel(double u);  // d2s/du2

class PoseInterpolation {
 public:
  PoseInterpolation(const common::Rigidd& from, const common::Rigidd& to, double duration_s);
  // Pose at t in [0, duration] (clamped).
  common::Rigidd At(double t_s) const;
  double duration_s() const { return duration_; }
  // The shortest duration that keeps the tool's speed below v_max and its turn
  // rate below w_max under this profile (peak rate 15/8 of the mean).
  static double MinimumDuration(const common::Rigidd& from, const common::Rigidd& to, double v_max_mps,
                                double w_max_radps);

 private:
  common::Rigidd from_, to_;
  Eigen::Quaterniond q0_, q1_;
  double duration_;
};

}  // namespace waco::arm_motion
