#pragma once
// Surface materials of the as-built world, as the simulated range sensors see them.
//
// A material decides whether a laser returns (glass: no return), how bright the
// return is (LiDAR intensity), and how far the real surface deviates from the
// modelled plane (roughness): random texture plus, for masonry, per-brick offsets
// and recessed mortar joints. Displacements are deterministic functions of the
// surface point and a seed, so a beam that hits the same spot twice reads the same.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <string>

namespace waco::sim {

struct Material {
  double reflectivity = 0.4;             // diffuse reflectance 0..1
  bool transparent = false;              // lasers pass without return (glass)
  double roughness_rms_m = 0.0;          // random texture, rms along the normal
  double roughness_correlation_m = 0.02; // lateral scale of that texture
  // Masonry bond (0 = none): unit size including the joint, joint width and depth,
  // and the rms of per-unit offsets along the normal (bricks not in one plane).
  double unit_length_m = 0.0;
  double unit_height_m = 0.0;
  double joint_width_m = 0.0;
  double joint_depth_m = 0.0;
  double unit_offset_rms_m = 0.0;

  template <class V>
  void VisitFields(V& v) {
    v("reflectivity", reflectivity);
    v("transparent", transparent);
    v("roughness_rms_m", roughness_rms_m);
    v("roughness_correlation_m", roughness_correlation_m);
    v("unit_length_m", unit_length_m);
    v("unit_height_m", unit_height_m);
    v("joint_width_m", joint_width_m);
    v("joint_depth_m", joint_depth_m);
    v("unit_offset_rms_m", unit_offset_rms_m);
  }
  void Validate() const;
};

// concrete (unfinished, formed), brick (rough masonry), plaster, glass, metal,
// wood, fabric (people), cardboard.
const std::map<std::string, Material>& BuiltinMaterials();

// Outward displacement (m) of the real surface from the modelled plane at point p
// with unit normal n; positive means the surface stands proud (shorter range).
double SurfaceDisplacement(const Material& m, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                           std::uint64_t seed);

}  // namespace waco::sim
