#include "waco/sim/surface.hpp"

#include <cmath>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/common/random.hpp"

namespace waco::sim {

void Material::Validate() const {
  common::RequireInRange(reflectivity, 0.0, 1.0, "reflectivity");
  common::RequireNonNegative(roughness_rms_m, "roughness_rms_m");
  common::RequirePositive(roughness_correlation_m, "roughness_correlation_m");
  common::RequireNonNegative(unit_length_m, "unit_length_m");
  common::RequireNonNegative(unit_height_m, "unit_height_m");
  common::RequireNonNegative(joint_width_m, "joint_width_m");
  common::RequireNonNegative(joint_depth_m, "joint_depth_m");
  common::RequireNonNegative(unit_offset_rms_m, "unit_offset_rms_m");
  if ((unit_length_m > 0) != (unit_height_m > 0))
    throw std::invalid_argument("unit_length_m and unit_height_m must both be set for a masonry bond");
}

const std::map<std::string, Material>& BuiltinMaterials() {
  static const std::map<std::string, Material> materials = [] {
    std::map<std::string, Material> m;
    Material concrete;  // formwork finish: sub-millimetre texture
    concrete.reflectivity = 0.45;
    concrete.roughness_rms_m = 0.0004;
    concrete.roughness_correlation_m = 0.03;
    m["concrete"] = concrete;
    Material brick;     // 240 x 71 mm bricks, 10 mm joints recessed 6 mm, bricks +-2 mm out of plane
    brick.reflectivity = 0.30;
    brick.roughness_rms_m = 0.0008;
    brick.roughness_correlation_m = 0.01;
    brick.unit_length_m = 0.25;
    brick.unit_height_m = 0.081;
    brick.joint_width_m = 0.010;
    brick.joint_depth_m = 0.006;
    brick.unit_offset_rms_m = 0.002;
    m["brick"] = brick;
    Material plaster;
    plaster.reflectivity = 0.7;
    plaster.roughness_rms_m = 0.0001;
    m["plaster"] = plaster;
    Material glass;
    glass.reflectivity = 0.05;
    glass.transparent = true;
    m["glass"] = glass;
    Material metal;
    metal.reflectivity = 0.6;
    m["metal"] = metal;
    Material wood;
    wood.reflectivity = 0.5;
    wood.roughness_rms_m = 0.0005;
    m["wood"] = wood;
    Material fabric;
    fabric.reflectivity = 0.3;
    fabric.roughness_rms_m = 0.003;
    fabric.roughness_correlation_m = 0.05;
    m["fabric"] = fabric;
    Material cardboard;
    cardboard.reflectivity = 0.55;
    cardboard.roughness_rms_m = 0.001;
    m["cardboard"] = cardboard;
    return m;
  }();
  return materials;
}

namespace {

double Smooth(double t) { return t * t * (3.0 - 2.0 * t); }

// Value noise in [-1, 1] on a lattice of unit spacing, trilinear with smoothstep.
double ValueNoise(const Eigen::Vector3d& x, std::uint64_t seed) {
  const double fx = std::floor(x.x()), fy = std::floor(x.y()), fz = std::floor(x.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy), iz = static_cast<std::int64_t>(fz);
  const double tx = Smooth(x.x() - fx), ty = Smooth(x.y() - fy), tz = Smooth(x.z() - fz);
  double acc = 0.0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
        acc += w * (2.0 * common::HashToUnit(seed, ix + dx, iy + dy, iz + dz) - 1.0);
      }
  return acc;
}

// rms of ValueNoise over space (measured, see tests/sim/surface_test.cpp).
constexpr double kValueNoiseRms = 0.40;

}  // namespace

double SurfaceDisplacement(const Material& m, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                           std::uint64_t seed) {
  double d = 0.0;
  if (m.roughness_rms_m > 0.0)
    d += m.roughness_rms_m / kValueNoiseRms * ValueNoise(p / m.roughness_correlation_m, seed);
  if (m.unit_length_m > 0.0) {
    // Surface coordinates: u horizontal along the face, v up (floors: x and y).
    Eigen::Vector3d u, v;
    if (std::abs(n.z()) < 0.7) {
      u = Eigen::Vector3d::UnitZ().cross(n).normalized();
      v = Eigen::Vector3d::UnitZ();
    } else {
      u = Eigen::Vector3d::UnitX();
      v = Eigen::Vector3d::UnitY();
    }
    const double pu = p.dot(u), pv = p.dot(v);
    const double row = std::floor(pv / m.unit_height_m);
    const double shift = (static_cast<std::int64_t>(row) % 2 == 0) ? 0.0 : 0.5 * m.unit_length_m;  // stretcher bond
    const double col = std::floor((pu + shift) / m.unit_length_m);
    const double in_u = (pu + shift) - col * m.unit_length_m;
    const double in_v = pv - row * m.unit_height_m;
    if (in_u < m.joint_width_m || in_v < m.joint_width_m) {
      d -= m.joint_depth_m;
    } else if (m.unit_offset_rms_m > 0.0) {
      // Uniform offset per unit, scaled to the requested rms (uniform rms = half-width / sqrt 3).
      const double r = 2.0 * common::HashToUnit(seed ^ 0x5bd1e995u, static_cast<std::int64_t>(row),
                                                static_cast<std::int64_t>(col), 7) - 1.0;
      d += r * m.unit_offset_rms_m * std::sqrt(3.0);
    }
  }
  return d;
}

}  // namespace waco::sim
