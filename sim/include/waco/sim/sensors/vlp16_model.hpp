#pragma once
// Velodyne VLP-16: 16 lasers at -15..+15 deg every 2 deg, fired in the real
// interleaved order (laser 0 = -15, 1 = +1, 2 = -13, ... 15 = +15 deg), 2.304 us
// apart; one firing sequence every 1/18000 s, so 1800 firings (28,800 points)
// per revolution at 10 Hz and 0.2 deg azimuth steps. The sensor spins clockwise
// seen from above. Each firing is cast at its own time from the sensor pose of
// that time, so motion distorts a scan exactly as on the real sensor; every point
// carries its ring and its time offset within the sweep. Ranges: Gaussian noise
// (datasheet: +-3 cm typical accuracy, read as 2 sigma), 2 mm quantization
// (packet units), 0.5-100 m; no return off glass, past max range, or at grazing
// incidence. Points are in the `lidar` frame at their firing time.

#include <Eigen/Geometry>
#include <vector>

#include "waco/common/random.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/sim/sensors/common.hpp"

namespace waco::sim {

struct Vlp16Params {
  double rate_hz = 10.0;                   // 5-20 Hz (300-1200 RPM)
  double firing_period_s = 1.0 / 18000.0;  // real: 55.296 us; 1/18000 gives exactly 1800 firings at 10 Hz
  double laser_spacing_s = 2.304e-6;       // between consecutive lasers of a firing sequence
  double min_range_m = 0.5;                // no return closer or farther
  double max_range_m = 100.0;
  double range_noise_sigma_m = 0.015;      // 1-sigma (datasheet +-3 cm read as 2 sigma)
  double range_resolution_m = 0.002;       // quantization (packet units)
  double max_incidence_rad = 1.50;         // ~86 deg: steeper grazing returns are lost
  double latency_s = 0.0;                  // after the last firing of a sweep
  DropoutWindows dropouts_s;               // sweeps starting within these [start, end) (s) are lost
  // Injected fault: sweeps starting within these [start, end) (s) arrive on time
  // but with no return at all (the window covered, dust, a dead emitter): the
  // link is alive, the sensor sees nothing.
  DropoutWindows blackouts_s;
  template <class V>
  void VisitFields(V& v) {
    v("rate_hz", rate_hz);
    v("firing_period_s", firing_period_s);
    v("laser_spacing_s", laser_spacing_s);
    v("min_range_m", min_range_m);
    v("max_range_m", max_range_m);
    v("range_noise_sigma_m", range_noise_sigma_m);
    v("range_resolution_m", range_resolution_m);
    v("max_incidence_rad", max_incidence_rad);
    v("latency_s", latency_s);
    v("dropouts_s", dropouts_s);
    v("blackouts_s", blackouts_s);
  }
  void Validate() const;
};

class Vlp16Model {
 public:
  explicit Vlp16Model(const Vlp16Params& params);

  // Elevation of each laser in firing order (rad), and its ring (0 = lowest).
  static const std::array<double, hal::kNumLidarRings>& LaserElevationsRad();
  static int RingOfLaser(int laser);

  int FiringsPerRevolution() const { return firings_per_rev_; }
  // The sweep being fired (every firing before the last Advance's t1), or null
  // between sweeps and in a dropout. The device emulator packs it into packets
  // as it grows.
  const hal::LidarScan* SweepInProgress() const { return sweep_open_ && !current_dropped_ ? &current_ : nullptr; }
  const Vlp16Params& params() const { return params_; }

  // Fires every firing sequence whose time lies in [t0, t1), with the sensor pose
  // interpolated between T0 (at t0) and T1 (at t1). Completed sweeps are appended.
  void Advance(double t0, double t1, const Eigen::Isometry3d& T_world_lidar0, const Eigen::Isometry3d& T_world_lidar1,
               const AsBuiltWorld& world, common::Rng& rng, std::vector<hal::LidarScan>& done);

  // One whole revolution from a fixed pose (tests, benchmarks); noiseless if rng is null.
  hal::LidarScan Revolution(double t_start, const Eigen::Isometry3d& T_world_lidar, const AsBuiltWorld& world,
                            common::Rng* rng) const;

 private:
  // Up to 16 consecutive firings of one sweep, cast laser by laser: the 16 rays
  // of a packet are one laser at neighbouring azimuths, which Embree traverses
  // far faster than the 16 lasers of one firing.
  struct Batch {
    int n = 0;
    std::array<std::uint64_t, 16> k{};
    std::array<double, 16> t{};
    std::array<Eigen::Isometry3d, 16> T;
  };
  void FireBatch(const Batch& b, const AsBuiltWorld& world, common::Rng* rng, hal::LidarScan& scan) const;
  Vlp16Params params_;
  int firings_per_rev_ = 0;
  // Unit beam directions in the lidar frame, [firing phase][laser].
  std::vector<std::array<Eigen::Vector3d, hal::kNumLidarRings>> dirs_lidar_;
  std::uint64_t next_firing_ = 0;
  hal::LidarScan current_;
  bool current_dropped_ = false;
  bool current_blind_ = false;   // a blackout sweep: delivered, no returns
  bool sweep_open_ = false;   // between a sweep's first and last firing
};

}  // namespace waco::sim
