#pragma once
// Plausibility checks on raw readings before the estimator fuses them
// (docs/faults.md). Pure, single-threaded (the estimator's thread), SI units.
//
//   ImuGate          rejects IMU samples that are saturated (a component at the
//                    sensor's range: the true value is unknown) or that jump from
//                    the last accepted sample by more than the base can move in
//                    one sample period (a spike). The estimator bridges a rejected
//                    sample by interpolating its neighbours.
//   WheelConsistency finds a stuck wheel encoder: over one keyframe interval its
//                    wheel stood still while the other wheel on the same side
//                    (skid-steer: both are driven alike) turned. A suspect wheel is
//                    left out of that interval's odometry at once; after
//                    `intervals_to_declare` suspect intervals in a row it is
//                    declared stuck (and stays out) until it turns with its
//                    partner again for `intervals_to_readmit` intervals.

#include <array>
#include <optional>
#include <utility>

#include "waco/common/config.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::estimation {

struct ImuGateParams {
  double gyro_range_radps = 450.0 * 0.017453292519943295;   // MTi-100 datasheet: +-450 deg/s
  double accel_range_mps2 = 20.0 * 9.80665;                 // MTi-100 datasheet: +-20 g
  double range_fraction = 0.999;      // a component at this fraction of its range or beyond is saturated
  // Largest plausible change between consecutive samples. Measured on the twin
  // (250 Hz): driving (e2e_short) gyro 0.019 rad/s, accelerometer 1.07 m/s^2
  // (wheel contact); the manager's hard stop from 0.48 m/s (fault_lidar_blackout)
  // gyro 0.055 rad/s, accelerometer 8.3 m/s^2. The gates sit above those with
  // margin and below the injected spikes (3 rad/s, 40 m/s^2).
  double max_gyro_step_radps = 1.0;
  double max_accel_step_mps2 = 15.0;
  int max_consecutive_rejects = 5;    // more jumps in a row: a real change of level; the gate re-anchors
  double max_gap_s = 0.05;            // a sample this long after the last accepted one re-anchors the gate
  template <class V>
  void VisitFields(V& v) {
    v("gyro_range_radps", gyro_range_radps);
    v("accel_range_mps2", accel_range_mps2);
    v("range_fraction", range_fraction);
    v("max_gyro_step_radps", max_gyro_step_radps);
    v("max_accel_step_mps2", max_accel_step_mps2);
    v("max_consecutive_rejects", max_consecutive_rejects);
    v("max_gap_s", max_gap_s);
  }
  void Validate() const;
};

enum class ImuVerdict { kAccepted, kSpike, kSaturated };
constexpr std::array<std::pair<ImuVerdict, const char*>, 3> EnumValues(ImuVerdict) {
  return {{{ImuVerdict::kAccepted, "accepted"}, {ImuVerdict::kSpike, "spike"}, {ImuVerdict::kSaturated, "saturated"}}};
}
inline const char* ToString(ImuVerdict v) { return common::EnumName(v); }

class ImuGate {
 public:
  explicit ImuGate(const ImuGateParams& params);
  ImuVerdict Check(const hal::ImuSample& s);
  // The last accepted sample (nullopt before the first).
  const std::optional<hal::ImuSample>& last_accepted() const { return last_; }

 private:
  bool Saturated(const hal::ImuSample& s) const;
  ImuGateParams params_;
  std::optional<hal::ImuSample> last_;
  int consecutive_ = 0;
};

struct WheelCheckParams {
  double stuck_max_m = 0.0005;      // the wheel's tyre moved at most this much in one interval ...
  double partner_min_m = 0.005;     // ... while its same-side partner's moved at least this much
  int intervals_to_declare = 3;     // suspect intervals in a row: stuck
  int intervals_to_readmit = 5;     // consistent intervals in a row: readmitted
  template <class V>
  void VisitFields(V& v) {
    v("stuck_max_m", stuck_max_m);
    v("partner_min_m", partner_min_m);
    v("intervals_to_declare", intervals_to_declare);
    v("intervals_to_readmit", intervals_to_readmit);
  }
  void Validate() const;
};

class WheelConsistency {
 public:
  explicit WheelConsistency(const WheelCheckParams& params);
  // One interval's tyre travel per wheel (m, hal order: front_left,
  // front_right, rear_left, rear_right; left = 0, 2, right = 1, 3). Returns
  // which wheels this interval's odometry may use.
  std::array<bool, hal::kNumWheels> Update(const std::array<double, hal::kNumWheels>& travel_m);
  // Wheels declared stuck.
  const std::array<bool, hal::kNumWheels>& stuck() const { return stuck_; }
  static int Partner(int wheel) { return wheel ^ 2; }

 private:
  WheelCheckParams params_;
  std::array<int, hal::kNumWheels> suspect_{}, consistent_{};
  std::array<bool, hal::kNumWheels> stuck_{};
};

}  // namespace waco::estimation
