#include "waco/sim/site.hpp"

#include "waco/common/config.hpp"
#include "waco/common/io.hpp"

namespace waco::sim {

using common::ConfigContext;
using common::ThrowConfigError;

void ReferencePoint::Validate() const {
  if (component.empty()) throw std::invalid_argument("component must be named");
  if (std::abs(normal.norm() - 1.0) > 1e-6) throw std::invalid_argument("normal must be a unit vector");
}

const std::string& Site::MaterialOf(const std::string& component) const {
  auto it = component_materials.find(component);
  return it == component_materials.end() ? default_material : it->second;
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
    if (site.model.FindComponent(comp) < 0)
      ThrowConfigError(c, root["component_materials"][comp], "no component '" + comp + "' in " + site.mesh_path);
    check_material(mat, c, root["component_materials"][comp]);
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
