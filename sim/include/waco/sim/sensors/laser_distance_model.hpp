#pragma once
// The sensor head's three laser distance sensors (lds_0..2), each measuring along
// +z of its frame. Industrial modules of this class: +-1 mm (2 sigma), 0.05-30 m,
// no return off glass, out of range, or at steep incidence. Each sensor may carry
// an injected extrinsic calibration error (small rotation and offset applied in
// its own frame): the simulator measures with the erroneous pose, the stack
// believes the nominal one, as on the real robot where this was the paper's
// largest error source. Measures the real (rough) as-built surface.

#include <Eigen/Geometry>
#include <optional>

#include "waco/common/random.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/sim/sensors/common.hpp"

namespace waco::sim {

struct ExtrinsicError {
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();   // roll, pitch, yaw in the sensor frame
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();       // in the sensor frame
  template <class V>
  void VisitFields(V& v) {
    v("rotation_rad", rotation_rad);
    v("offset_m", offset_m);
  }
  Eigen::Isometry3d Transform() const;   // T_nominal_true
};

struct LaserDistanceParams {
  double noise_sigma_m = 0.0005;        // 1-sigma range noise (+-1 mm at 2 sigma)
  double min_range_m = 0.05;            // no return closer or farther
  double max_range_m = 30.0;
  double max_incidence_rad = 1.3;       // ~75 deg: no return at steeper incidence
  double latency_s = 0.02;              // trigger to reading
  std::array<ExtrinsicError, hal::kNumLaserSensors> calibration_error{};   // injected, per sensor lds_0..2
  DropoutWindows dropouts_s;            // no readings within these [start, end) (s)
  // Injected fault: within these [start, end) (s) every beam of every reading
  // is "no return" (a dirty or blinded head): readings still arrive, unlike a dropout.
  DropoutWindows no_return_s;
  template <class V>
  void VisitFields(V& v) {
    v("noise_sigma_m", noise_sigma_m);
    v("min_range_m", min_range_m);
    v("max_range_m", max_range_m);
    v("max_incidence_rad", max_incidence_rad);
    v("latency_s", latency_s);
    v("calibration_error", calibration_error);
    v("dropouts_s", dropouts_s);
    v("no_return_s", no_return_s);
  }
  void Validate() const;
};

class LaserDistanceModel {
 public:
  explicit LaserDistanceModel(const LaserDistanceParams& params);
  // Range along +z of the *true* sensor pose (nominal pose times the injected
  // error); noiseless when rng is null; no return (nullopt) within no_return_s.
  std::optional<double> Measure(int sensor, const Eigen::Isometry3d& T_world_lds_nominal, double t_s,
                                const AsBuiltWorld& world, common::Rng* rng) const;
  const LaserDistanceParams& params() const { return params_; }
  const Eigen::Isometry3d& T_nominal_true(int sensor) const { return T_nominal_true_[sensor]; }

 private:
  LaserDistanceParams params_;
  std::array<Eigen::Isometry3d, hal::kNumLaserSensors> T_nominal_true_;
};

}  // namespace waco::sim
