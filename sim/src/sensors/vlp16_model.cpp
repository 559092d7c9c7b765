#include "waco/sim/sensors/vlp16_model.hpp"

#include <cmath>

#include "waco/common/config.hpp"

namespace waco::sim {

void Vlp16Params::Validate() const {
  common::RequireInRange(rate_hz, 5.0, 20.0, "rate_hz");
  common::RequirePositive(firing_period_s, "firing_period_s");
  common::RequirePositive(laser_spacing_s, "laser_spacing_s");
  if (laser_spacing_s * hal::kNumLidarRings > firing_period_s)
    throw std::invalid_argument("laser_spacing_s * 16 must fit in firing_period_s");
  common::RequirePositive(min_range_m, "min_range_m");
  if (!(max_range_m > min_range_m)) throw std::invalid_argument("max_range_m must exceed min_range_m");
  common::RequireNonNegative(range_noise_sigma_m, "range_noise_sigma_m");
  common::RequireNonNegative(range_resolution_m, "range_resolution_m");
  common::RequireInRange(max_incidence_rad, 0.0, M_PI / 2, "max_incidence_rad");
  common::RequireNonNegative(latency_s, "latency_s");
  ValidateDropouts(dropouts_s, "dropouts_s");
  ValidateDropouts(blackouts_s, "blackouts_s");
}

const std::array<double, hal::kNumLidarRings>& Vlp16Model::LaserElevationsRad() {
  static const std::array<double, hal::kNumLidarRings> el = [] {
    std::array<double, hal::kNumLidarRings> e{};
    for (int i = 0; i < hal::kNumLidarRings; ++i) {
      const double deg = (i % 2 == 0) ? -15.0 + i : 1.0 + (i - 1);  // -15, 1, -13, 3, ..., -1, 15
      e[i] = deg * M_PI / 180.0;
    }
    return e;
  }();
  return el;
}

int Vlp16Model::RingOfLaser(int laser) { return laser % 2 == 0 ? laser / 2 : 8 + laser / 2; }

Vlp16Model::Vlp16Model(const Vlp16Params& params) : params_(params) {
  params_.Validate();
  firings_per_rev_ = static_cast<int>(std::lround(1.0 / (params_.rate_hz * params_.firing_period_s)));
  // The beam pattern repeats every revolution: tabulate it once.
  const auto& el = LaserElevationsRad();
  const double omega = 2.0 * M_PI * params_.rate_hz;
  dirs_lidar_.resize(static_cast<std::size_t>(firings_per_rev_));
  for (int k = 0; k < firings_per_rev_; ++k)
    for (int i = 0; i < hal::kNumLidarRings; ++i) {
      // Clockwise seen from above: azimuth decreases with time.
      const double az = -omega * (k * params_.firing_period_s + i * params_.laser_spacing_s);
      const double ce = std::cos(el[i]);
      dirs_lidar_[k][i] = Eigen::Vector3d(ce * std::cos(az), ce * std::sin(az), std::sin(el[i]));
    }
}

void Vlp16Model::FireBatch(const Batch& b, const AsBuiltWorld& world, common::Rng* rng, hal::LidarScan& scan) const {
  if (b.n == 0) return;
  const auto per_rev = static_cast<std::uint64_t>(firings_per_rev_);
  std::array<std::array<AsBuiltWorld::ScanHit, 16>, hal::kNumLidarRings> hits;   // [laser][firing]
  std::array<std::array<Eigen::Vector3d, 16>, hal::kNumLidarRings> dirs_world;
  std::array<Eigen::Vector3d, 16> origins;
  for (int j = 0; j < b.n; ++j) origins[j] = b.T[j].translation();
  for (int i = 0; i < hal::kNumLidarRings; ++i) {
    for (int j = 0; j < b.n; ++j) dirs_world[i][j] = b.T[j].linear() * dirs_lidar_[b.k[j] % per_rev][i];
    world.CastScan16(origins, dirs_world[i], b.t, b.n, params_.min_range_m * 0.5, params_.max_range_m, hits[i]);
  }
  const double cos_max = std::cos(params_.max_incidence_rad);
  for (int j = 0; j < b.n; ++j) {
    const auto& dirs_lidar = dirs_lidar_[b.k[j] % per_rev];
    for (int i = 0; i < hal::kNumLidarRings; ++i) {
      const AsBuiltWorld::ScanHit& h = hits[i][j];
      if (h.material < 0) continue;
      const Material& m = world.material(h.material);
      if (m.transparent) continue;
      const double cos_inc = h.cos_incidence;
      if (cos_inc < cos_max) continue;
      double r = h.range_m;
      if (rng) r += params_.range_noise_sigma_m * rng->Normal();
      if (params_.range_resolution_m > 0) r = std::nearbyint(r / params_.range_resolution_m) * params_.range_resolution_m;
      if (r < params_.min_range_m || r > params_.max_range_m) continue;
      hal::LidarPoint p;
      p.x_m = static_cast<float>(dirs_lidar[i].x() * r);
      p.y_m = static_cast<float>(dirs_lidar[i].y() * r);
      p.z_m = static_cast<float>(dirs_lidar[i].z() * r);
      p.intensity = static_cast<float>(std::max(1.0, std::nearbyint(255.0 * m.reflectivity * cos_inc)));
      p.t_offset_s = static_cast<float>(b.t[j] - scan.t_start_s + i * params_.laser_spacing_s);
      p.ring = static_cast<std::uint8_t>(RingOfLaser(i));
      scan.points.push_back(p);
    }
  }
}

void Vlp16Model::Advance(double t0, double t1, const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                         const AsBuiltWorld& world, common::Rng& rng, std::vector<hal::LidarScan>& done) {
  const Eigen::Quaterniond q0(T0.linear()), q1(T1.linear());
  const double span = t1 - t0;
  const auto per_rev = static_cast<std::uint64_t>(firings_per_rev_);
  Batch batch;
  auto flush = [&]() {
    if (!current_dropped_ && !current_blind_) FireBatch(batch, world, &rng, current_);
    batch.n = 0;
  };
  for (;;) {
    const double t_fire = static_cast<double>(next_firing_) * params_.firing_period_s;
    if (t_fire >= t1) break;
    const std::uint64_t k = next_firing_++;
    if (k % per_rev == 0) {
      current_ = hal::LidarScan{};
      current_.t_start_s = t_fire;
      current_.sequence = static_cast<std::uint32_t>(k / per_rev);
      current_.points.reserve(static_cast<std::size_t>(per_rev) * hal::kNumLidarRings);
      current_dropped_ = InDropout(params_.dropouts_s, t_fire);
      current_blind_ = InDropout(params_.blackouts_s, t_fire);
      sweep_open_ = true;
    }
    if (!current_dropped_ && !current_blind_) {
      const double s = span > 0 ? std::clamp((t_fire - t0) / span, 0.0, 1.0) : 0.0;
      Eigen::Isometry3d& T = batch.T[batch.n];
      T.setIdentity();
      T.linear() = q0.slerp(s, q1).toRotationMatrix();
      T.translation() = (1.0 - s) * T0.translation() + s * T1.translation();
      batch.k[batch.n] = k;
      batch.t[batch.n] = t_fire;
      ++batch.n;
    }
    const bool sweep_done = (k + 1) % per_rev == 0;
    if (batch.n == 16 || sweep_done) flush();
    if (sweep_done) {
      current_.t_end_s = t_fire + (hal::kNumLidarRings - 1) * params_.laser_spacing_s;
      if (!current_dropped_) done.push_back(std::move(current_));
      current_ = hal::LidarScan{};
      sweep_open_ = false;
    }
  }
  flush();
}

hal::LidarScan Vlp16Model::Revolution(double t_start, const Eigen::Isometry3d& T, const AsBuiltWorld& world,
                                      common::Rng* rng) const {
  hal::LidarScan scan;
  scan.t_start_s = t_start;
  scan.points.reserve(static_cast<std::size_t>(firings_per_rev_) * hal::kNumLidarRings);
  Batch batch;
  for (int k = 0; k < firings_per_rev_; ++k) {
    batch.k[batch.n] = static_cast<std::uint64_t>(k);
    batch.t[batch.n] = t_start + k * params_.firing_period_s;
    batch.T[batch.n] = T;
    if (++batch.n == 16 || k + 1 == firings_per_rev_) {
      FireBatch(batch, world, rng, scan);
      batch.n = 0;
    }
  }
  scan.t_end_s = t_start + (firings_per_rev_ - 1) * params_.firing_period_s +
                 (hal::kNumLidarRings - 1) * params_.laser_spacing_s;
  return scan;
}

}  // namespace waco::sim
