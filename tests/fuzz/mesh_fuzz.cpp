// Fuzz targets mesh_obj, mesh_stl, mesh_ply, mesh_gltf and mesh_ifc: a building
// model through common::BuildingModel::Load (a site's `mesh:`), one target per
// format: the build compiles this file with WACO_FUZZ_MESH_EXT set to the file
// extension that selects the format (assimp's importer, and for IFC the STEP
// reader of common/ifc_file.hpp as well). Load documents std::runtime_error
// naming the file for unreadable, empty or broken meshes.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "waco/common/building_model.hpp"

#ifndef WACO_FUZZ_MESH_EXT
#error "WACO_FUZZ_MESH_EXT (obj, stl, ply, gltf or ifc) must be defined"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  const std::string path = waco::fuzz::WriteInput("model/model." WACO_FUZZ_MESH_EXT, data, n);
  try {
    waco::common::BuildingModel::Load(path);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
