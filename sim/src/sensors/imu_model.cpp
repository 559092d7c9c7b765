#include "waco/sim/sensors/imu_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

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
  ValidateDropouts(spike_windows_s, "spike_windows_s");
  common::RequireInRange(spike_probability, 0.0, 1.0, "spike_probability");
  common::RequireNonNegative(spike_gyro_radps, "spike_gyro_radps");
  common::RequireNonNegative(spike_accel_mps2, "spike_accel_mps2");
  ValidateDropouts(saturation_windows_s, "saturation_windows_s");
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(saturation_gyro_radps[k]))
      throw std::invalid_argument("saturation_gyro_radps[" + std::to_string(k) + "] must be finite");
    if (!std::isfinite(saturation_accel_mps2[k]))
      throw std::invalid_argument("saturation_accel_mps2[" + std::to_string(k) + "] must be finite");
  }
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

void ImuModel::AddInjectedFaults(double t_s, Eigen::Vector3d& w, Eigen::Vector3d& a, common::Rng& rng) {
  if (InDropout(params_.saturation_windows_s, t_s)) {
    w += Eigen::Vector3d(params_.saturation_gyro_radps.data());
    a += Eigen::Vector3d(params_.saturation_accel_mps2.data());
  }
  if (params_.spike_probability <= 0.0 || !InDropout(params_.spike_windows_s, t_s)) return;
  if (rng.Uniform() >= params_.spike_probability) return;
  const auto sign = [&rng] { return rng.Uniform() < 0.5 ? -1.0 : 1.0; };
  w[static_cast<int>(rng.Below(3))] += sign() * params_.spike_gyro_radps;
  a[static_cast<int>(rng.Below(3))] += sign() * params_.spike_accel_mps2;
  ++spikes_;
}

hal::ImuSample ImuModel::Sample(double t_s, const ImuTruth& truth, common::Rng& rng) {
  const double sqrt_rate = std::sqrt(params_.rate_hz);
  const double sqrt_dt = 1.0 / sqrt_rate;
  hal::ImuSample s;
  s.t_s = t_s;
  Eigen::Vector3d w_true = truth.angular_velocity_radps, a_true = truth.specific_force_mps2;
  AddInjectedFaults(t_s, w_true, a_true, rng);
  for (int k = 0; k < 3; ++k) {
    const double w = w_true[k] + gyro_bias_[k] + rng.Normal(0.0, params_.gyro_noise_density * sqrt_rate);
    const double a = a_true[k] + accel_bias_[k] + rng.Normal(0.0, params_.accel_noise_density * sqrt_rate);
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
