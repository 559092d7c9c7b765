#include "waco/sim/sensors/imu_model.hpp"

#include <cmath>

#include "waco/common/config.hpp"

namespace waco::sim {

void ImuParams::Validate() const {
  common::RequirePositive(rate_hz, "rate_hz");
  common::RequireNonNegative(gyro_noise_density, "gyro_noise_density");
  common::RequireNonNegative(accel_noise_density, "accel_noise_density");
  common::RequireNonNegative(gyro_bias_random_walk, "gyro_bias_random_walk");
  common::RequireNonNegative(accel_bias_random_walk, "accel_bias_random_walk");
  common::RequireNonNegative(gyro_bias_initial_sigma_radps, "gyro_bias_initial_sigma_radps");
  common::RequireNonNegative(accel_bias_initial_sigma_mps2, "accel_bias_initial_sigma_mps2");
  common::RequirePositive(gyro_range_radps, "gyro_range_radps");
  common::RequirePositive(accel_range_mps2, "accel_range_mps2");
  ValidateDropouts(dropouts_s, "dropouts_s");
}

ImuModel::ImuModel(const ImuParams& params, common::Rng& rng) : params_(params) {
  params_.Validate();
  for (int k = 0; k < 3; ++k) gyro_bias_[k] = rng.Normal(0.0, params_.gyro_bias_initial_sigma_radps);
  for (int k = 0; k < 3; ++k) accel_bias_[k] = rng.Normal(0.0, params_.accel_bias_initial_sigma_mps2);
}

hal::ImuSample ImuModel::Ideal(double t_s, const ImuTruth& truth) {
  hal::ImuSample s;
  s.t_s = t_s;
  for (int k = 0; k < 3; ++k) {
    s.angular_velocity_radps[k] = truth.angular_velocity_radps[k];
    s.specific_force_mps2[k] = truth.specific_force_mps2[k];
  }
  return s;
}

hal::ImuSample ImuModel::Sample(double t_s, const ImuTruth& truth, common::Rng& rng) {
  const double sqrt_rate = std::sqrt(params_.rate_hz);
  const double sqrt_dt = 1.0 / sqrt_rate;
  hal::ImuSample s;
  s.t_s = t_s;
  for (int k = 0; k < 3; ++k) {
    const double w = truth.angular_velocity_radps[k] + gyro_bias_[k] + rng.Normal(0.0, params_.gyro_noise_density * sqrt_rate);
    const double a = truth.specific_force_mps2[k] + accel_bias_[k] + rng.Normal(0.0, params_.accel_noise_density * sqrt_rate);
    s.angular_velocity_radps[k] = std::clamp(w, -params_.gyro_range_radps, params_.gyro_range_radps);
    s.specific_force_mps2[k] = std::clamp(a, -params_.accel_range_mps2, params_.accel_range_mps2);
  }
  for (int k = 0; k < 3; ++k) {
    gyro_bias_[k] += rng.Normal(0.0, params_.gyro_bias_random_walk * sqrt_dt);
    accel_bias_[k] += rng.Normal(0.0, params_.accel_bias_random_walk * sqrt_dt);
  }
  return s;
}

}  // namespace waco::sim
