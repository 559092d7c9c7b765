#pragma once
// Site: a building model (the as-planned mesh the stack sees) plus what only the
// simulator needs to know of it: the materials of its components and named
// reference points. Loaded from a site YAML (scenes/<site>/site.yaml).

#include <map>
#include <string>

#include "waco/common/building_model.hpp"
#include "waco/sim/surface.hpp"

namespace waco::sim {

// A named task location on a wall face (building frame).
struct ReferencePoint {
  std::string component;                               // the task wall
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();   // outward unit normal of the face
  std::string lateral_reference;                       // component of the HAL lateral reference wall
  template <class V>
  void VisitFields(V& v) {
    v("component", component);
    v("point_m", point_m);
    v("normal", normal);
    v("lateral_reference", lateral_reference);
  }
  void Validate() const;
};

struct Site {
  std::string name;
  std::string yaml_path;       // the site file
  std::string mesh_path;       // resolved path of the as-planned mesh
  common::BuildingModel model; // as planned
  std::string default_material = "concrete";
  std::map<std::string, std::string> component_materials;   // component -> material name
  std::map<std::string, Material> materials;                // built-ins plus the site's own
  std::map<std::string, ReferencePoint> reference_points;

  // Material name of a component as planned.
  const std::string& MaterialOf(const std::string& component) const;
};

// Throws common::ConfigError naming the file and field for malformed files, and
// std::runtime_error naming the mesh for broken meshes.
Site LoadSite(const std::string& yaml_path);

}  // namespace waco::sim
