#include "waco/control/joint_tracking_watch.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "waco/common/config.hpp"

namespace waco::control {

void JointTrackingWatchParams::Validate() const {
  common::RequirePositive(max_error_rad, "tracking_watch.max_error_rad");
  common::RequirePositive(max_torque_error_Nm, "tracking_watch.max_torque_error_Nm");
  common::RequirePositive(max_time_s, "tracking_watch.max_time_s");
}

std::string TrackingFault::Describe() const {
  std::ostringstream m;
  m << std::fixed << "joint j" << joint + 1;
  if (kind == Kind::kPosition)
    m << " not following: tracking error " << std::setprecision(3) << error << " rad";
  else
    m << " not delivering its torque: " << std::setprecision(2) << error << " N m short of the command";
  m << " for " << std::setprecision(2) << t_s - since_s << " s";
  return m.str();
}

JointTrackingWatch::JointTrackingWatch(const JointTrackingWatchParams& params) : params_(params) {
  params_.Validate();
  Reset();
}

std::optional<TrackingFault> JointTrackingWatch::Check(TrackingFault::Kind kind, int j, double e, double limit,
                                                       double t_s, double& since_s) const {
  if (!std::isfinite(e) || std::abs(e) <= limit) {   // a non-finite reading is the device policy's to judge
    since_s = -1.0;
    return std::nullopt;
  }
  if (since_s < 0.0) since_s = t_s;
  if (t_s - since_s < params_.max_time_s) return std::nullopt;
  return TrackingFault{kind, j, e, since_s, t_s};
}

std::optional<TrackingFault> JointTrackingWatch::Update(double t_s, const hal::ArmVector& q_ref,
                                                        const hal::ArmVector& q,
                                                        const std::optional<hal::ArmVector>& tau_cmd,
                                                        const hal::ArmVector& tau) {
  if (last_t_s_ >= 0.0 && t_s - last_t_s_ > params_.max_time_s) Reset();
  last_t_s_ = t_s;
  std::optional<TrackingFault> worst;
  double worst_ratio = 0.0;
  auto keep = [&](std::optional<TrackingFault> f, double limit) {
    if (f && std::abs(f->error) / limit > worst_ratio) {
      worst_ratio = std::abs(f->error) / limit;
      worst = f;
    }
  };
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    const double e = q_ref[j] - q[j];
    if (std::isfinite(e)) max_error_seen_rad_ = std::max(max_error_seen_rad_, std::abs(e));
    keep(Check(TrackingFault::Kind::kPosition, j, e, params_.max_error_rad, t_s, position_since_s_[j]),
         params_.max_error_rad);
    if (!tau_cmd) {
      torque_since_s_[j] = -1.0;
      continue;
    }
    const double de = (*tau_cmd)[j] - tau[j];
    if (std::isfinite(de)) max_torque_seen_Nm_ = std::max(max_torque_seen_Nm_, std::abs(de));
    keep(Check(TrackingFault::Kind::kTorque, j, de, params_.max_torque_error_Nm, t_s, torque_since_s_[j]),
         params_.max_torque_error_Nm);
  }
  return worst;
}

}  // namespace waco::control
