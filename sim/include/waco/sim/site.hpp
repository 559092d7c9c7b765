#pragma once
// Site: a building model (the as-planned mesh the stack sees) plus what only the
// simulator needs to know of it: the materials of its components, the state of
// its doors and named reference points. Loaded from a site YAML
// (scenes/<site>/site.yaml; fields: docs/scenes.md).

#include <array>
#include <map>
#include <vector>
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

// Whether a door's leaf hangs in its opening. An open door is not in the
// as-built world at all (no collision, no laser return, not rendered): its
// opening is free for the robot and the map.
enum class DoorState { kOpen, kClosed };
constexpr std::array<std::pair<DoorState, const char*>, 2> EnumValues(DoorState) {
  return {{{DoorState::kOpen, "open"}, {DoorState::kClosed, "closed"}}};
}

struct Site {
  std::string name;
  std::string yaml_path;       // the site file
  std::string mesh_path;       // resolved path of the as-planned mesh
  common::BuildingModel model; // as planned
  std::string default_material = "concrete";
  // component (name, GlobalId or a glob pattern such as "Fenster*") -> material
  std::map<std::string, std::string> component_materials;
  std::map<common::ComponentKind, std::string> kind_materials;   // by kind, below the above
  std::map<std::string, Material> materials;                // built-ins plus the site's own
  std::map<std::string, ReferencePoint> reference_points;
  DoorState default_door_state = DoorState::kClosed;
  std::map<std::string, DoorState> door_states;   // door (name or GlobalId) -> state

  // Material name of a component as planned: its entry in component_materials
  // by name or GlobalId, else the longest matching pattern there, else its
  // kind's, else the default.
  const std::string& MaterialOf(const std::string& component) const;
  // The state of a door component (by name): door_states, else the default.
  DoorState DoorStateOf(const std::string& component) const;
};

// The door components of a model (ComponentKind::kDoor), in model order.
std::vector<int> DoorComponents(const common::BuildingModel& model);
// Names of the doors that are open: the site's states overridden by
// `overrides` (door name or GlobalId -> state). Throws common::ConfigError-like
// std::invalid_argument naming an override that names no door.
std::vector<std::string> OpenDoors(const Site& site, const std::map<std::string, DoorState>& overrides);

// Throws common::ConfigError naming the file and field for malformed files, and
// std::runtime_error naming the mesh for broken meshes.
Site LoadSite(const std::string& yaml_path);

}  // namespace waco::sim
