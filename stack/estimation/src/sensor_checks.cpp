#include "waco/estimation/sensor_checks.hpp"

#include <cmath>
#include <stdexcept>

#include "waco/common/config.hpp"

namespace waco::estimation {

void ImuGateParams::Validate() const {
  common::RequirePositive(gyro_range_radps, "gyro_range_radps");
  common::RequirePositive(accel_range_mps2, "accel_range_mps2");
  common::RequireInRange(range_fraction, 0.5, 1.0, "range_fraction");
  common::RequirePositive(max_gyro_step_radps, "max_gyro_step_radps");
  common::RequirePositive(max_accel_step_mps2, "max_accel_step_mps2");
  if (max_consecutive_rejects < 1)
    throw std::invalid_argument("max_consecutive_rejects = " + std::to_string(max_consecutive_rejects) + ": must be >= 1");
  common::RequirePositive(max_gap_s, "max_gap_s");
}

ImuGate::ImuGate(const ImuGateParams& params) : params_(params) { params_.Validate(); }

bool ImuGate::Saturated(const hal::ImuSample& s) const {
  for (int k = 0; k < 3; ++k) {
    // A non-finite component is as unusable as a clipped one.
    if (!(std::abs(s.angular_velocity_radps[k]) < params_.range_fraction * params_.gyro_range_radps)) return true;
    if (!(std::abs(s.specific_force_mps2[k]) < params_.range_fraction * params_.accel_range_mps2)) return true;
  }
  return false;
}

ImuVerdict ImuGate::Check(const hal::ImuSample& s) {
  if (Saturated(s)) return ImuVerdict::kSaturated;
  bool jump = false;
  if (last_ && s.t_s - last_->t_s <= params_.max_gap_s) {
    for (int k = 0; k < 3; ++k) {
      jump |= std::abs(s.angular_velocity_radps[k] - last_->angular_velocity_radps[k]) > params_.max_gyro_step_radps;
      jump |= std::abs(s.specific_force_mps2[k] - last_->specific_force_mps2[k]) > params_.max_accel_step_mps2;
    }
  }
  if (jump && consecutive_ < params_.max_consecutive_rejects) {
    ++consecutive_;
    return ImuVerdict::kSpike;
  }
  consecutive_ = 0;
  last_ = s;
  return ImuVerdict::kAccepted;
}

void WheelCheckParams::Validate() const {
  common::RequirePositive(stuck_max_m, "stuck_max_m");
  if (!(partner_min_m > stuck_max_m))
    throw std::invalid_argument("partner_min_m = " + std::to_string(partner_min_m) + ": must exceed stuck_max_m = " +
                                std::to_string(stuck_max_m));
  if (intervals_to_declare < 1) throw std::invalid_argument("intervals_to_declare must be >= 1");
  if (intervals_to_readmit < 1) throw std::invalid_argument("intervals_to_readmit must be >= 1");
}

WheelConsistency::WheelConsistency(const WheelCheckParams& params) : params_(params) { params_.Validate(); }

std::array<bool, hal::kNumWheels> WheelConsistency::Update(const std::array<double, hal::kNumWheels>& travel_m) {
  std::array<bool, hal::kNumWheels> use{};
  for (int i = 0; i < hal::kNumWheels; ++i) {
    const double own = std::abs(travel_m[i]), partner = std::abs(travel_m[Partner(i)]);
    const bool suspect = own <= params_.stuck_max_m && partner >= params_.partner_min_m;
    const bool consistent = partner >= params_.partner_min_m && own > params_.stuck_max_m;
    suspect_[i] = suspect ? suspect_[i] + 1 : 0;
    consistent_[i] = consistent ? consistent_[i] + 1 : 0;
    if (suspect_[i] >= params_.intervals_to_declare) stuck_[i] = true;
    if (stuck_[i] && consistent_[i] >= params_.intervals_to_readmit) stuck_[i] = false;
    use[i] = !suspect && !stuck_[i];
  }
  return use;
}

}  // namespace waco::estimation
