#include "motion_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace waco::runner {

using nlohmann::json;

namespace {
// Below these the base or an arm joint counts as at rest (m/s, rad/s).
constexpr double kMovingSpeedMps = 0.02;
constexpr double kMovingRateRadps = 0.02;
}  // namespace

LimitTolerance LimitTolerance::FromIntegrator(double dt, double joint_accel, double base_accel, double vmax) {
  LimitTolerance t;
  t.joint_position_rad = vmax * dt;
  t.joint_velocity_radps = joint_accel * dt;
  t.base_speed_mps = base_accel * dt;
  return t;
}

MotionMetrics::MotionMetrics(const TruthView& sim, const common::RobotModel& robot, double base_speed_max_mps,
                             const LimitTolerance& tolerance)
    : sim_(sim), base_speed_max_mps_(base_speed_max_mps), tol_(tolerance) {
  const auto chain = robot.Chain("arm_base", "ee");
  for (int j = 0; j < 6; ++j) {
    lower_[j] = chain.lower()[j];
    upper_[j] = chain.upper()[j];
    vmax_[j] = chain.velocity_limit()[j];
  }
}

void MotionMetrics::Observe(const sim::GroundTruth& g) {
  const double t = g.t_s;
  const double v = g.v_building_base_mps.head<2>().norm();
  double dq = 0;
  for (int j = 0; j < 6; ++j) {
    const double rate = std::abs(g.arm_dq_radps[j]);
    dq = std::max(dq, rate);
    if (std::isfinite(lower_[j])) {
      const double excess = std::max(lower_[j] - g.arm_q_rad[j], g.arm_q_rad[j] - upper_[j]);
      joint_position_max_excess_rad_ = std::max(joint_position_max_excess_rad_, excess);
      if (excess > tol_.joint_position_rad) ++position_violations_;
    }
    if (vmax_[j] <= 0) continue;
    if (rate / vmax_[j] > joint_velocity_max_ratio_) {
      joint_velocity_max_ratio_ = rate / vmax_[j];
      joint_velocity_max_joint_ = j;
      joint_velocity_max_t_s_ = t;
    }
    if (rate > vmax_[j] + tol_.joint_velocity_radps) ++velocity_violations_;
  }
  if (v / base_speed_max_mps_ > base_speed_max_ratio_) {
    base_speed_max_ratio_ = v / base_speed_max_mps_;
    base_speed_max_t_s_ = t;
  }
  if (v > base_speed_max_mps_ + tol_.base_speed_mps) ++base_speed_violations_;
  const double dt = last_t_ < 0 ? 0.0 : t - last_t_;
  last_t_ = t;
  if (v > kMovingSpeedMps && dq > kMovingRateRadps) simultaneous_s_ += dt;
  if (v > kMovingSpeedMps) base_moving_s_ += dt;
  if (dq > kMovingRateRadps) arm_moving_s_ += dt;
  if (stop_t_s_ >= 0 && t >= stop_t_s_ && t <= stop_t_s_ + stop_window_s_) {
    // After a safe stop: when did base and arm come to rest, and do they stay there?
    if (v > kMovingSpeedMps) last_base_moving_s_ = t;
    if (dq > kMovingRateRadps) last_arm_moving_s_ = t;
    last_moving_after_stop_s_ = std::max(last_base_moving_s_, last_arm_moving_s_);
    if (t >= stop_t_s_ + kStopSettleS) {
      speed_after_stop_max_ = std::max(speed_after_stop_max_, v);
      arm_rate_after_stop_max_ = std::max(arm_rate_after_stop_max_, dq);
    }
  }
}

json MotionMetrics::StopSummary() const {
  if (stop_t_s_ < 0) return nullptr;
  return {{"stop_t_s", stop_t_s_},
          {"at_rest_after_s", std::max(0.0, last_moving_after_stop_s_ - stop_t_s_)},
          {"base_at_rest_after_s", std::max(0.0, last_base_moving_s_ - stop_t_s_)},
          {"arm_at_rest_after_s", std::max(0.0, last_arm_moving_s_ - stop_t_s_)},
          {"base_speed_max_after_settle_mps", speed_after_stop_max_},
          {"arm_speed_max_after_settle_radps", arm_rate_after_stop_max_},
          {"settle_s", kStopSettleS},
          {"window_s", std::isfinite(stop_window_s_) ? json(stop_window_s_) : json(nullptr)},
          {"rest", {{"base_speed_mps", kMovingSpeedMps}, {"joint_speed_radps", kMovingRateRadps}}}};
}

json MotionMetrics::Summary() const {
  return {{"joint_position_violations", position_violations_},
          {"joint_velocity_violations", velocity_violations_},
          {"base_speed_violations", base_speed_violations_},
          {"limit_violations", position_violations_ + velocity_violations_ + base_speed_violations_},
          {"simultaneous_motion_s", simultaneous_s_},
          {"base_moving_s", base_moving_s_},
          {"arm_moving_s", arm_moving_s_}};
}

json MotionMetrics::LimitsSummary() const {
  return {{"joint_velocity_max_ratio", joint_velocity_max_ratio_},
          {"joint_velocity_max_joint", joint_velocity_max_joint_ < 0 ? json(nullptr) : json("j" + std::to_string(joint_velocity_max_joint_ + 1))},
          {"joint_velocity_max_t_s", joint_velocity_max_t_s_},
          {"base_speed_max_ratio", base_speed_max_ratio_},
          {"base_speed_max_t_s", base_speed_max_t_s_},
          {"joint_position_max_excess_rad", joint_position_max_excess_rad_},
          {"violations", position_violations_ + velocity_violations_ + base_speed_violations_},
          {"joint_velocity_limits_radps", vmax_},
          {"base_speed_limit_mps", base_speed_max_mps_},
          {"tolerance", {{"joint_position_rad", tol_.joint_position_rad},
                         {"joint_velocity_radps", tol_.joint_velocity_radps},
                         {"base_speed_mps", tol_.base_speed_mps}}},
          {"sampled", "every physics step, from ground truth"}};
}

}  // namespace waco::runner
