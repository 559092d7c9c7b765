#pragma once
// Wheel encoders (quadrature counts, quantization only) and the arm's joint
// sensors (position encoders with finite resolution, velocity estimate and joint
// torque sensors with white noise). Pure functions of the truth and an Rng,
// except the injected stuck encoder (WheelEncoderModel), whose count freezes.

#include <array>

#include "waco/common/random.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/sim/sensors/common.hpp"

namespace waco::sim {

struct WheelEncoderParams {
  double rate_hz = 100.0;          // sample rate
  double ticks_per_rev = 4096.0;   // counts per wheel revolution, from drives.yaml unless overridden
  DropoutWindows dropouts_s;       // no samples within these [start, end) (s)
  // Injected fault: wheel `stuck_wheel` (hal order: front_left, front_right,
  // rear_left, rear_right; -1: none) reports the count it had at stuck_from_s
  // from then on (a broken encoder coupling: the wheel turns, its count does not).
  int stuck_wheel = -1;
  double stuck_from_s = 0.0;
  template <class V>
  void VisitFields(V& v) {
    v("rate_hz", rate_hz);
    v("ticks_per_rev", ticks_per_rev);
    v("dropouts_s", dropouts_s);
    v("stuck_wheel", stuck_wheel);
    v("stuck_from_s", stuck_from_s);
  }
  void Validate() const;
};

// Wheel angles (rad, positive forward) to counts: floor(angle / 2 pi * ticks).
hal::WheelEncoderSample SampleWheelEncoders(const WheelEncoderParams& p, double t_s,
                                            const std::array<double, hal::kNumWheels>& wheel_angle_rad);

// The four encoders with the injected stuck wheel: the counts of
// SampleWheelEncoders, the stuck one frozen at its first count at or after
// stuck_from_s. Samples must come in time order.
class WheelEncoderModel {
 public:
  explicit WheelEncoderModel(const WheelEncoderParams& params);
  hal::WheelEncoderSample Sample(double t_s, const std::array<double, hal::kNumWheels>& wheel_angle_rad);
  const WheelEncoderParams& params() const { return params_; }

 private:
  WheelEncoderParams params_;
  bool frozen_ = false;
  std::int64_t frozen_ticks_ = 0;
};

struct ArmStateParams {
  double rate_hz = 100.0;                  // Jaco2 reports at 100 Hz
  double position_resolution_rad = 1e-4;   // from drives.yaml unless overridden
  double velocity_noise_radps = 0.002;     // 1-sigma white noise of the velocity estimate
  double torque_noise_Nm = 0.05;           // 1-sigma white noise of the torque sensors
  DropoutWindows dropouts_s;               // no samples within these [start, end) (s)
  template <class V>
  void VisitFields(V& v) {
    v("rate_hz", rate_hz);
    v("position_resolution_rad", position_resolution_rad);
    v("velocity_noise_radps", velocity_noise_radps);
    v("torque_noise_Nm", torque_noise_Nm);
    v("dropouts_s", dropouts_s);
  }
  void Validate() const;
};

struct ArmTruth {
  hal::ArmVector q_rad{}, dq_radps{}, tau_Nm{};
  bool position_mode = true;
};

hal::ArmJointState SampleArmState(const ArmStateParams& p, double t_s, const ArmTruth& truth, common::Rng& rng);

}  // namespace waco::sim
