#include "waco/sim/sensors/encoder_models.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "waco/common/config.hpp"

namespace waco::sim {

void WheelEncoderParams::Validate() const {
  common::RequirePositive(rate_hz, "rate_hz");
  common::RequirePositive(ticks_per_rev, "ticks_per_rev");
  ValidateDropouts(dropouts_s, "dropouts_s");
  if (stuck_wheel < -1 || stuck_wheel >= hal::kNumWheels)
    throw std::invalid_argument("stuck_wheel = " + std::to_string(stuck_wheel) +
                                ": must be -1 (none) or a wheel index 0..3 (front_left, front_right, rear_left, rear_right)");
  common::RequireNonNegative(stuck_from_s, "stuck_from_s");
}

WheelEncoderModel::WheelEncoderModel(const WheelEncoderParams& params) : params_(params) { params_.Validate(); }

hal::WheelEncoderSample WheelEncoderModel::Sample(double t_s, const std::array<double, hal::kNumWheels>& angle) {
  hal::WheelEncoderSample s = SampleWheelEncoders(params_, t_s, angle);
  const int w = params_.stuck_wheel;
  if (w < 0 || t_s < params_.stuck_from_s) return s;
  if (!frozen_) {
    frozen_ = true;
    frozen_ticks_ = s.ticks[w];
  }
  s.ticks[w] = frozen_ticks_;
  return s;
}

hal::WheelEncoderSample SampleWheelEncoders(const WheelEncoderParams& p, double t_s,
                                            const std::array<double, hal::kNumWheels>& angle) {
  hal::WheelEncoderSample s;
  s.t_s = t_s;
  for (int i = 0; i < hal::kNumWheels; ++i)
    s.ticks[i] = static_cast<std::int64_t>(std::floor(angle[i] / (2.0 * M_PI) * p.ticks_per_rev));
  return s;
}

void ArmStateParams::Validate() const {
  common::RequirePositive(rate_hz, "rate_hz");
  common::RequirePositive(position_resolution_rad, "position_resolution_rad");
  common::RequireNonNegative(velocity_noise_radps, "velocity_noise_radps");
  common::RequireNonNegative(torque_noise_Nm, "torque_noise_Nm");
  ValidateDropouts(dropouts_s, "dropouts_s");
}

hal::ArmJointState SampleArmState(const ArmStateParams& p, double t_s, const ArmTruth& truth, common::Rng& rng) {
  hal::ArmJointState s;
  s.t_s = t_s;
  s.position_mode = truth.position_mode;
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    s.position_rad[j] = std::round(truth.q_rad[j] / p.position_resolution_rad) * p.position_resolution_rad;
    s.velocity_radps[j] = truth.dq_radps[j] + rng.Normal(0.0, p.velocity_noise_radps);
    s.torque_Nm[j] = truth.tau_Nm[j] + rng.Normal(0.0, p.torque_noise_Nm);
  }
  return s;
}

}  // namespace waco::sim
