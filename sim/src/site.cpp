#include "waco/sim/site.hpp"

#include "waco/common/config.hpp"
#include "waco/common/io.hpp"

#include <fnmatch.h>

namespace waco::sim {

using common::ConfigContext;
using common::ThrowConfigError;

namespace {
bool MatchesAnyComponent(const common::BuildingModel& model, const std::string& pattern) {
  if (model.FindComponent(pattern) >= 0) return true;
  for (const auto& c : model.components())
    if (fnmatch(pattern.c_str(), c.name.c_str(), 0) == 0) return true;
  return false;
}
}  // namespace

void ReferencePoint::Validate() const {
  if (component.empty()) throw std::invalid_argument("component must be named");
  if (std::abs(normal.norm() - 1.0) > 1e-6) throw std::invalid_argument("normal must be a unit vector");
}

const std::string& Site::MaterialOf(const std::string& component) const {
  auto it = component_materials.find(component);
  if (it != component_materials.end()) return it->second;
  const int ci = model.FindComponent(component);
  if (ci < 0) return default_material;
  const common::Component& c = model.components()[ci];
  it = component_materials.find(c.global_id);
  if (!c.global_id.empty() && it != component_materials.end()) return it->second;
  const std::string* best = nullptr;
  std::size_t best_len = 0;
  for (const auto& [pattern, material] : component_materials)
    if (pattern.size() > best_len && fnmatch(pattern.c_str(), c.name.c_str(), 0) == 0) {
      best = &material;
      best_len = pattern.size();
    }
  if (best) return *best;
  auto k = kind_materials.find(c.kind);
  return k == kind_materials.end() ? default_material : k->second;
}

DoorState Site::DoorStateOf(const std::string& component) const {
  auto it = door_states.find(component);
  if (it != door_states.end()) return it->second;
  const int ci = model.FindComponent(component);
  if (ci >= 0 && !model.components()[ci].global_id.empty()) {
    it = door_states.find(model.components()[ci].global_id);
    if (it != door_states.end()) return it->second;
  }
  return default_door_state;
}

std::vector<int> DoorComponents(const common::BuildingModel& model) {
  std::vector<int> doors;
  for (std::size_t c = 0; c < model.components().size(); ++c)
    if (model.components()[c].kind == common::ComponentKind::kDoor) doors.push_back(static_cast<int>(c));
  return doors;
}

std::vector<std::string> OpenDoors(const Site& site, const std::map<std::string, DoorState>& overrides) {
  const std::vector<int> doors = DoorComponents(site.model);
  for (const auto& [name, state] : overrides) {
    const int ci = site.model.FindComponent(name);
    if (ci < 0 || site.model.components()[ci].kind != common::ComponentKind::kDoor) {
      std::string known;
      for (int d : doors) known += " '" + site.model.components()[d].name + "'";
      throw std::invalid_argument("'" + name + "' is no door of " + site.mesh_path + "; doors:" +
                                  (known.empty() ? " none" : known));
    }
  }
  std::vector<std::string> open;
  for (int d : doors) {
    const common::Component& c = site.model.components()[d];
    DoorState state = site.DoorStateOf(c.name);
    for (const auto& [name, st] : overrides)
      if (name == c.name || (!c.global_id.empty() && name == c.global_id)) state = st;
    if (state == DoorState::kOpen) open.push_back(c.name);
  }
  return open;
}

Site LoadSite(const std::string& yaml_path) {
  const YAML::Node root = common::LoadYamlFile(yaml_path);
  const ConfigContext ctx{yaml_path, ""};
  if (!root.IsMap()) ThrowConfigError(ctx, root, "a site file must be a mapping");
  Site site;
  site.yaml_path = yaml_path;
  std::string mesh;
  std::map<std::string, Material> own_materials;
  common::FieldReader reader(root, ctx);
  reader("name", site.name);
  reader("mesh", mesh);
  reader("default_material", site.default_material);
  reader("component_materials", site.component_materials);
  std::map<std::string, std::string> kind_materials;
  reader("kind_materials", kind_materials);
  reader("door_default", site.default_door_state);
  reader("doors", site.door_states);
  reader("materials", own_materials);
  reader("reference_points", site.reference_points);
  std::string description, up_axis = "auto";
  reader("description", description);
  reader("mesh_up_axis", up_axis);
  reader.RejectUnknownKeys();
  if (mesh.empty()) ThrowConfigError(ctx.Child("mesh"), root["mesh"], "the site must name its building model mesh");
  site.mesh_path = common::ResolvePath(yaml_path, mesh);
  common::UpAxis up = common::UpAxis::kAuto;
  if (up_axis == "y") up = common::UpAxis::kY;
  else if (up_axis == "z") up = common::UpAxis::kZ;
  else if (up_axis != "auto")
    ThrowConfigError(ctx.Child("mesh_up_axis"), root["mesh_up_axis"], "must be auto, y or z, got '" + up_axis + "'");
  site.model = common::BuildingModel::Load(site.mesh_path, up);

  site.materials = BuiltinMaterials();
  for (const auto& [name, m] : own_materials) site.materials[name] = m;
  auto check_material = [&](const std::string& mat, const ConfigContext& c, const YAML::Node& n) {
    if (!site.materials.count(mat)) {
      std::string known;
      for (const auto& kv : site.materials) known += " " + kv.first;
      ThrowConfigError(c, n, "unknown material '" + mat + "'; known:" + known);
    }
  };
  check_material(site.default_material, ctx.Child("default_material"), root["default_material"]);
  for (const auto& [comp, mat] : site.component_materials) {
    const ConfigContext c = ctx.Child("component_materials").Child(comp);
    if (!MatchesAnyComponent(site.model, comp))
      ThrowConfigError(c, root["component_materials"][comp],
                       "no component named, with the GlobalId or matching '" + comp + "' in " + site.mesh_path);
    check_material(mat, c, root["component_materials"][comp]);
  }
  for (const auto& [kind_name, mat] : kind_materials) {
    const ConfigContext c = ctx.Child("kind_materials").Child(kind_name);
    common::ComponentKind kind;
    if (!common::ParseComponentKind(kind_name, kind))
      ThrowConfigError(c, root["kind_materials"][kind_name], "'" + kind_name + "' is not a component kind");
    check_material(mat, c, root["kind_materials"][kind_name]);
    site.kind_materials[kind] = mat;
  }
  try {
    OpenDoors(site, site.door_states);   // every named door exists
  } catch (const std::invalid_argument& e) {
    ThrowConfigError(ctx.Child("doors"), root["doors"], e.what());
  }
  for (const auto& [name, rp] : site.reference_points) {
    const ConfigContext c = ctx.Child("reference_points").Child(name);
    if (site.model.FindComponent(rp.component) < 0)
      ThrowConfigError(c.Child("component"), root["reference_points"][name]["component"],
                       "no component '" + rp.component + "' in " + site.mesh_path);
    if (!rp.lateral_reference.empty() && site.model.FindComponent(rp.lateral_reference) < 0)
      ThrowConfigError(c.Child("lateral_reference"), root["reference_points"][name]["lateral_reference"],
                       "no component '" + rp.lateral_reference + "' in " + site.mesh_path);
  }
  return site;
}

}  // namespace waco::sim
