#include "waco/sim/sensors/encoder_models.hpp"

#include <cmath>

#include "waco/common/config.hpp"

namespace waco::sim {

void WheelEncoderParams::Validate() const {
  common::RequirePositive(rate_hz, "rate_hz");
  common::RequirePositive(ticks_per_rev, "ticks_per_rev");
  ValidateDropouts(dropouts_s, "dropouts_s");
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
