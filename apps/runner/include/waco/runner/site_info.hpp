#pragma once
// What a site loaded as: its components (name, IFC GlobalId, kind, storey,
// material, bounding box, triangles, how the simulator collides them), its
// storeys, its doors (width, state, host wall) and warnings (thin parts,
// sensed-only parts, unnamed elements, elements without geometry, doors the
// robot does not fit through). `waco site info` prints it; `waco validate`
// builds the same world, so what would fail at run time fails there.

#include <nlohmann/json.hpp>
#include <string>

#include "waco/sim/as_built.hpp"
#include "waco/sim/site.hpp"

namespace waco::runner {

// One JSON object: `site`, `mesh`, `components` (each `name`, `global_id` where
// the file has one, `entity`, `kind`, `storey`, `material`, `bbox_m`
// [[min xyz], [max xyz]], `triangles`, `collision` {rule, pieces}), `storeys`
// (`name`, `global_id`, `elevation_m`, `components`), `doors` (`name`,
// `global_id`, `width_m`, `state`, `host_wall`, `storey`, `centre_m`) and
// `warnings` (sentences). `world` is the site's as-built world without
// deviations (its collision pieces).
nlohmann::json SiteInfo(const sim::Site& site, const sim::AsBuiltWorld& world);

// The same as aligned text tables for a terminal.
std::string SiteInfoText(const nlohmann::json& info);

}  // namespace waco::runner
