#include "waco/planning/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "waco/common/config.hpp"

namespace waco::planning {

void PathFollowerParams::Validate() const {
  common::RequireNonNegative(k_x_per_s, "k_x_per_s");
  common::RequireNonNegative(k_y_per_m2, "k_y_per_m2");
  common::RequireNonNegative(k_yaw_per_s, "k_yaw_per_s");
  common::RequirePositive(v_max_mps, "v_max_mps");
  common::RequirePositive(omega_max_radps, "omega_max_radps");
  common::RequirePositive(a_max_mps2, "a_max_mps2");
  common::RequirePositive(alpha_max_radps2, "alpha_max_radps2");
  common::RequirePositive(slow_position_error_m, "slow_position_error_m");
  common::RequirePositive(slow_yaw_error_rad, "slow_yaw_error_rad");
  if (!(stop_position_error_m > slow_position_error_m))
    throw std::invalid_argument("stop_position_error_m must exceed slow_position_error_m");
  if (!(stop_yaw_error_rad > slow_yaw_error_rad))
    throw std::invalid_argument("stop_yaw_error_rad must exceed slow_yaw_error_rad");
  common::RequirePositive(goal_position_tolerance_m, "goal_position_tolerance_m");
  common::RequirePositive(goal_yaw_tolerance_rad, "goal_yaw_tolerance_rad");
}

const char* ToString(FollowStatus s) {
  switch (s) {
    case FollowStatus::kIdle: return "idle";
    case FollowStatus::kTracking: return "tracking";
    case FollowStatus::kSettling: return "settling";
    case FollowStatus::kDone: return "done";
  }
  return "?";
}

PathFollower::PathFollower(const PathFollowerParams& params) : params_(params) { params_.Validate(); }

void PathFollower::SetTrajectory(const BaseTrajectory& trajectory, double t_s) {
  trajectory_ = trajectory;
  active_ = !trajectory_.empty();
  tau_ = trajectory_.start_time_s();
  last_t_ = t_s;
}

void PathFollower::Stop() {
  active_ = false;
  trajectory_ = BaseTrajectory();
}

BaseCommand PathFollower::Update(const Pose2& T, double t_s) {
  const double dt = std::max(0.0, t_s - last_t_);
  last_t_ = t_s;
  BaseCommand cmd;
  double v = 0.0, w = 0.0;
  if (active_) {
    const BaseSample ref = trajectory_.At(tau_);
    const double dx = ref.x_m - T.x_m, dy = ref.y_m - T.y_m;
    const double c = std::cos(T.yaw_rad), s = std::sin(T.yaw_rad);
    const double ex = c * dx + s * dy, ey = -s * dx + c * dy;
    const double eyaw = common::WrapAngle(ref.yaw_rad - T.yaw_rad);
    cmd.position_error_m = std::hypot(dx, dy);
    cmd.yaw_error_rad = eyaw;
    // Time scaling: the reference waits for a base that fell behind it or off
    // it, and the feed-forward slows with it (the reference's rate is scale
    // times its own). A base ahead of the reference (after a re-plan restarted
    // it from rest, say) does not hold it back.
    const double dir = ref.yaw_rad + (ref.v_mps < 0 ? M_PI : 0.0);
    const double along = std::abs(ref.v_mps) > 1e-6 ? std::cos(dir) * dx + std::sin(dir) * dy : 0.0;
    const double lateral = std::abs(ref.v_mps) > 1e-6 ? std::abs(-std::sin(dir) * dx + std::cos(dir) * dy) : cmd.position_error_m;
    const double lag = std::hypot(std::max(0.0, along), lateral);
    auto ramp = [](double e, double lo, double hi) { return std::clamp((hi - e) / (hi - lo), 0.0, 1.0); };
    const double scale = std::min(ramp(lag, params_.slow_position_error_m, params_.stop_position_error_m),
                                  ramp(std::abs(eyaw), params_.slow_yaw_error_rad, params_.stop_yaw_error_rad));
    const double v_ref = scale * ref.v_mps, w_ref = scale * ref.omega_radps;
    v = v_ref * std::cos(eyaw) + params_.k_x_per_s * ex;
    w = w_ref + params_.k_y_per_m2 * v_ref * ey + params_.k_yaw_per_s * std::sin(eyaw);
    tau_ = std::min(trajectory_.end_time_s(), tau_ + scale * dt);
    cmd.reference_time_s = tau_;
    if (tau_ >= trajectory_.end_time_s()) {
      const bool there = cmd.position_error_m <= params_.goal_position_tolerance_m &&
                         std::abs(eyaw) <= params_.goal_yaw_tolerance_rad;
      cmd.status = there ? FollowStatus::kDone : FollowStatus::kSettling;
      if (there) v = w = 0.0;
    } else {
      cmd.status = FollowStatus::kTracking;
    }
  }
  v = std::clamp(v, -params_.v_max_mps, params_.v_max_mps);
  w = std::clamp(w, -params_.omega_max_radps, params_.omega_max_radps);
  v = std::clamp(v, v_ - params_.a_max_mps2 * dt, v_ + params_.a_max_mps2 * dt);
  w = std::clamp(w, omega_ - params_.alpha_max_radps2 * dt, omega_ + params_.alpha_max_radps2 * dt);
  v_ = v;
  omega_ = w;
  cmd.v_mps = v;
  cmd.omega_radps = w;
  return cmd;
}

}  // namespace waco::planning
