#include "waco/sim/sensors/laser_distance_model.hpp"

#include <cmath>

#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"

namespace waco::sim {

Eigen::Isometry3d ExtrinsicError::Transform() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = common::RotationFromRpy(rotation_rad.x(), rotation_rad.y(), rotation_rad.z());
  T.translation() = offset_m;
  return T;
}

void LaserDistanceParams::Validate() const {
  common::RequireNonNegative(noise_sigma_m, "noise_sigma_m");
  common::RequirePositive(min_range_m, "min_range_m");
  if (!(max_range_m > min_range_m)) throw std::invalid_argument("max_range_m must exceed min_range_m");
  common::RequireInRange(max_incidence_rad, 0.0, M_PI / 2, "max_incidence_rad");
  common::RequireNonNegative(latency_s, "latency_s");
  for (const auto& e : calibration_error) {
    if (e.rotation_rad.cwiseAbs().maxCoeff() > 0.1)
      throw std::invalid_argument("calibration_error.rotation_rad above 0.1 rad: calibration errors are small");
    if (e.offset_m.cwiseAbs().maxCoeff() > 0.05)
      throw std::invalid_argument("calibration_error.offset_m above 0.05 m: calibration errors are small");
  }
  ValidateDropouts(dropouts_s, "dropouts_s");
  ValidateDropouts(no_return_s, "no_return_s");
}

LaserDistanceModel::LaserDistanceModel(const LaserDistanceParams& params) : params_(params) {
  params_.Validate();
  for (int i = 0; i < hal::kNumLaserSensors; ++i) T_nominal_true_[i] = params_.calibration_error[i].Transform();
}

std::optional<double> LaserDistanceModel::Measure(int sensor, const Eigen::Isometry3d& T_world_nominal, double t_s,
                                                  const AsBuiltWorld& world, common::Rng* rng) const {
  if (InDropout(params_.no_return_s, t_s)) return std::nullopt;
  const Eigen::Isometry3d T = T_world_nominal * T_nominal_true_[sensor];
  const Eigen::Vector3d o = T.translation();
  const Eigen::Vector3d d = T.linear().col(2);
  auto hit = world.Cast(o, d, t_s, 1e-4, params_.max_range_m * 1.5, true);
  if (!hit) return std::nullopt;
  if (world.material(hit->material).transparent) return std::nullopt;
  if (std::abs(hit->normal.dot(d)) < std::cos(params_.max_incidence_rad)) return std::nullopt;
  double r = hit->range_m;
  if (rng) r += rng->Normal(0.0, params_.noise_sigma_m);
  if (r < params_.min_range_m || r > params_.max_range_m) return std::nullopt;
  return r;
}

}  // namespace waco::sim
