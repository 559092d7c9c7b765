#include "waco/runner/site_info.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "waco/common/config.hpp"
#include "waco/manager/manager.hpp"
#include "waco/planning/door_passage.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// `text` padded with spaces to `width` characters (UTF-8 code points, so that
// umlauts keep the columns straight).
std::string Pad(const std::string& text, std::size_t width) {
  std::size_t chars = 0;
  for (unsigned char c : text) chars += (c & 0xC0) != 0x80;
  return text + std::string(width > chars ? width - chars : 1, ' ');
}

std::string StoreyName(const common::BuildingModel& m, int storey) {
  return storey >= 0 && storey < static_cast<int>(m.storeys().size()) ? m.storeys()[storey].name : "";
}

// Per component: its parts' rules (rule -> collision pieces made) and the
// warnings of thin and sensed-only parts.
std::map<std::string, std::map<std::string, int>> CollisionRules(const sim::AsBuiltWorld& world, json& warnings) {
  std::map<std::string, std::map<std::string, int>> rules;
  for (const sim::PieceRule& r : world.piece_rules()) {
    rules[r.component][sim::ToString(r.rule)] += r.pieces;
    const std::string why = r.detail.empty() ? "" : " (" + r.detail + ")";
    if (r.rule == sim::PieceRule::Rule::kThin)
      warnings.push_back(r.label + ": part " + std::to_string(r.part) + " has no thickness: collided as a thin slab" + why);
    if (r.rule == sim::PieceRule::Rule::kSensedOnly)
      warnings.push_back(r.label + ": part " + std::to_string(r.part) + " is a line or a point: sensed only, no collision" + why);
  }
  return rules;
}

json Components(const sim::Site& site, const sim::AsBuiltWorld& world, json& warnings) {
  const common::BuildingModel& m = site.model;
  const auto collision = CollisionRules(world, warnings);
  json out = json::array();
  for (std::size_t c = 0; c < m.components().size(); ++c) {
    const common::Component& comp = m.components()[c];
    const Eigen::AlignedBox3d b = m.ComponentBounds(static_cast<int>(c));
    json j = {{"name", comp.name},
              {"kind", common::ToString(comp.kind)},
              {"storey", StoreyName(m, comp.storey)},
              {"material", site.MaterialOf(comp.name)},
              {"bbox_m", {Vec(b.min()), Vec(b.max())}},
              {"triangles", comp.triangles.size()}};
    if (!comp.global_id.empty()) {
      j["global_id"] = comp.global_id;
      j["entity"] = comp.entity;
      if (comp.name == comp.global_id)
        warnings.push_back(comp.entity + " " + comp.global_id + " has no Name: named by its GlobalId");
    }
    auto col = collision.find(comp.name);
    if (col != collision.end()) j["collision"] = col->second;   // rule -> pieces
    out.push_back(j);
  }
  return out;
}

json Storeys(const common::BuildingModel& m) {
  json out = json::array();
  for (std::size_t s = 0; s < m.storeys().size(); ++s) {
    int n = 0;
    for (const auto& c : m.components()) n += c.storey == static_cast<int>(s);
    json j = {{"name", m.storeys()[s].name}, {"elevation_m", m.storeys()[s].elevation_m}, {"components", n}};
    if (!m.storeys()[s].global_id.empty()) j["global_id"] = m.storeys()[s].global_id;
    out.push_back(j);
  }
  return out;
}

json Doors(const sim::Site& site, json& warnings) {
  const common::BuildingModel& m = site.model;
  const planning::FootprintParams fp = manager::ManagerParams{}.navigation.planner.footprint;   // as it plans
  const double need_m = 2.0 * fp.HalfWidth();
  const std::vector<int> doors = sim::DoorComponents(m);
  const std::vector<planning::Door> passages = planning::DoorsOf(m);   // the same doors, in the same order
  json out = json::array();
  for (std::size_t i = 0; i < doors.size(); ++i) {
    const int d = doors[i];
    const common::Component& c = m.components()[d];
    const double w = passages[i].width_m;   // as the navigator takes it
    json j = {{"name", c.name},
              {"width_m", w},
              {"state", common::EnumName(site.DoorStateOf(c.name))},
              {"host_wall", c.host_wall},
              {"storey", StoreyName(m, c.storey)},
              {"centre_m", Vec(m.ComponentBounds(d).center())}};
    if (!c.global_id.empty()) j["global_id"] = c.global_id;
    if (w < need_m) {
      std::ostringstream msg;
      msg.precision(3);
      msg << "door " << common::Label(c) << " is " << w << " m wide: narrower than the robot's footprint plus the "
          << "navigator's margin (" << need_m << " m); the base cannot pass it";
      warnings.push_back(msg.str());
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace

json SiteInfo(const sim::Site& site, const sim::AsBuiltWorld& world) {
  json warnings = json::array();
  for (const auto& w : site.model.warnings()) warnings.push_back(w);
  json info = {{"site", site.name}, {"site_file", site.yaml_path}, {"mesh", site.mesh_path}};
  info["components"] = Components(site, world, warnings);
  info["storeys"] = Storeys(site.model);
  info["doors"] = Doors(site, warnings);
  info["warnings"] = warnings;
  return info;
}

std::string SiteInfoText(const json& info) {
  std::ostringstream o;
  char line[512];
  o << info["site"].get<std::string>() << ": " << info["mesh"].get<std::string>() << "\n\nstoreys:\n";
  for (const auto& s : info["storeys"]) {
    std::snprintf(line, sizeof line, "%8.3f m  %3d components\n", s["elevation_m"].get<double>(), s["components"].get<int>());
    o << "  " << Pad(s["name"].get<std::string>(), 24) << line;
  }
  o << "\ncomponents (" << info["components"].size() << "):\n";
  std::snprintf(line, sizeof line, "  %-32s %-22s %-9s %-14s %-9s %9s  %-22s %s\n", "name", "global_id", "kind",
                "storey", "material", "triangles", "collision", "size (m)");
  o << line;
  for (const auto& c : info["components"]) {
    const auto& b = c["bbox_m"];
    char size[64];
    std::snprintf(size, sizeof size, "%.2f x %.2f x %.2f", b[1][0].get<double>() - b[0][0].get<double>(),
                  b[1][1].get<double>() - b[0][1].get<double>(), b[1][2].get<double>() - b[0][2].get<double>());
    std::string col;
    if (c.contains("collision"))
      for (const auto& [rule, n] : c["collision"].items())
        col += (col.empty() ? "" : ",") + rule + " x" + std::to_string(n.get<int>());
    if (col.empty()) col = "-";
    std::snprintf(line, sizeof line, "%9zu  %-22s %s\n", c["triangles"].get<std::size_t>(), col.c_str(), size);
    o << "  " << Pad(c["name"].get<std::string>(), 33) << Pad(c.value("global_id", std::string("-")), 23)
      << Pad(c["kind"].get<std::string>(), 10) << Pad(c["storey"].get<std::string>(), 15)
      << Pad(c["material"].get<std::string>(), 10) << line;
  }
  o << "\ndoors (" << info["doors"].size() << "):\n";
  for (const auto& d : info["doors"]) {
    std::snprintf(line, sizeof line, "%5.2f m wide, %-6s in ", d["width_m"].get<double>(),
                  d["state"].get<std::string>().c_str());
    const std::string host = d["host_wall"].get<std::string>();
    o << "  " << Pad(d["name"].get<std::string>(), 32) << line << (host.empty() ? "?" : host) << " ("
      << d["storey"].get<std::string>() << ")\n";
  }
  o << "\nwarnings (" << info["warnings"].size() << "):\n";
  for (const auto& w : info["warnings"]) o << "  " << w.get<std::string>() << "\n";
  return o.str();
}

}  // namespace waco::runner
