#pragma once
// IMU of the Xsens MTi-100 class: white noise, bias random walk, a turn-on bias,
// saturation, and two injectable faults (scenario `sim.sensors.imu`): spikes
// (single-sample outliers on one axis, at random samples within windows) and a
// blow (a value added to the truth within windows, e.g. a bump, which drives
// the reading into its range and clips there). Defaults from the MTi 100-series datasheet (gyro noise density
// 0.01 deg/s/sqrt(Hz), in-run bias stability 10 deg/h, range 450 deg/s;
// accelerometer 60 ug/sqrt(Hz), 15 ug, 20 g). Discrete noise per sample is
// density * sqrt(rate). The model is stateful (the bias walks); all randomness
// comes from the Rng passed in.

#include <Eigen/Core>
#include <array>

#include "waco/common/random.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/sim/sensors/common.hpp"

namespace waco::sim {

struct ImuParams {
  double rate_hz = 250.0;                                   // MTi outputs up to 2 kHz; 200-400 typical for fusion
  double gyro_noise_density = 0.01 * 0.017453292519943295;  // rad/s/sqrt(Hz)
  double accel_noise_density = 60e-6 * 9.80665;             // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 4.8e-6;                    // rad/s/sqrt(s): ~10 deg/h over 100 s
  double accel_bias_random_walk = 1.5e-5;                   // m/s^2/sqrt(s): ~15 ug over 100 s
  double gyro_bias_initial_sigma_radps = 0.05 * 0.017453292519943295;   // 1-sigma of the turn-on bias
  double accel_bias_initial_sigma_mps2 = 0.005;                         // 1-sigma of the turn-on bias
  double gyro_range_radps = 450.0 * 0.017453292519943295;               // saturation
  double accel_range_mps2 = 20.0 * 9.80665;                             // saturation
  DropoutWindows dropouts_s;                                            // no samples within these [start, end) (s)
  // Injected spikes: within spike_windows_s each sample is hit with
  // spike_probability; a hit adds +-spike_gyro_radps to one gyro axis and
  // +-spike_accel_mps2 to one accelerometer axis (sign and axes drawn from the
  // IMU's stream). No draw outside the windows.
  DropoutWindows spike_windows_s;
  double spike_probability = 0.0;
  double spike_gyro_radps = 0.0;
  double spike_accel_mps2 = 0.0;
  // Injected blow: within saturation_windows_s these are added to the true
  // angular velocity and specific force (IMU frame) before the range clips.
  DropoutWindows saturation_windows_s;
  std::array<double, 3> saturation_gyro_radps{};
  std::array<double, 3> saturation_accel_mps2{};
  template <class V>
  void VisitFields(V& v) {
    v("rate_hz", rate_hz);
    v("gyro_noise_density", gyro_noise_density);
    v("accel_noise_density", accel_noise_density);
    v("gyro_bias_random_walk", gyro_bias_random_walk);
    v("accel_bias_random_walk", accel_bias_random_walk);
    v("gyro_bias_initial_sigma_radps", gyro_bias_initial_sigma_radps);
    v("accel_bias_initial_sigma_mps2", accel_bias_initial_sigma_mps2);
    v("gyro_range_radps", gyro_range_radps);
    v("accel_range_mps2", accel_range_mps2);
    v("dropouts_s", dropouts_s);
    v("spike_windows_s", spike_windows_s);
    v("spike_probability", spike_probability);
    v("spike_gyro_radps", spike_gyro_radps);
    v("spike_accel_mps2", spike_accel_mps2);
    v("saturation_windows_s", saturation_windows_s);
    v("saturation_gyro_radps", saturation_gyro_radps);
    v("saturation_accel_mps2", saturation_accel_mps2);
  }
  void Validate() const;
};

// True angular velocity and specific force, both in the IMU frame.
struct ImuTruth {
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
};

class ImuModel {
 public:
  ImuModel(const ImuParams& params, common::Rng& rng);   // draws the turn-on biases
  // Noiseless reading.
  static hal::ImuSample Ideal(double t_s, const ImuTruth& truth);
  // One sample at t_s; advances the bias random walk by one period.
  hal::ImuSample Sample(double t_s, const ImuTruth& truth, common::Rng& rng);
  int spikes_injected() const { return spikes_; }
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  const ImuParams& params() const { return params_; }

 private:
  ImuParams params_;
  // The injected faults' additions to the truth at t_s (zero outside their windows).
  void AddInjectedFaults(double t_s, Eigen::Vector3d& w, Eigen::Vector3d& a, common::Rng& rng);
  Eigen::Vector3d gyro_bias_, accel_bias_;
  int spikes_ = 0;
};

}  // namespace waco::sim
