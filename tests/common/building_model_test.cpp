// Building models from every supported format, named components, and clear
// errors for broken files.

#include "waco/common/building_model.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "support/paths.hpp"

namespace waco::common {
namespace {

std::string WriteTemp(const std::string& name, const std::string& content) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << content;
  return path;
}

std::string ErrorOf(const std::string& path) {
  try {
    BuildingModel::Load(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(BuildingModel, ShippedHallHasTheNamedComponents) {
  const BuildingModel m = BuildingModel::Load(test::SourcePath("scenes/hall/hall.obj"));
  for (const char* c : {"floor_main", "floor_C", "wall_A", "wall_B", "wall_C", "wall_east", "wall_west", "window_west",
                        "column_1"})
    EXPECT_GE(m.FindComponent(c), 0) << c;
  EXPECT_EQ(m.components()[m.ComponentIndex("floor_C")].kind, ComponentKind::kFloor);
  EXPECT_EQ(m.components()[m.ComponentIndex("wall_A")].kind, ComponentKind::kWall);
  EXPECT_EQ(m.components()[m.ComponentIndex("window_west")].kind, ComponentKind::kWindow);
  EXPECT_EQ(m.components()[m.ComponentIndex("column_3")].kind, ComponentKind::kColumn);
  // Objects named like Blender duplicates (wall_west.001) join their component,
  // each as its own piece.
  EXPECT_EQ(m.ConnectedPieces(m.ComponentIndex("wall_west")).size(), 4u);
  EXPECT_EQ(m.ConnectedPieces(m.ComponentIndex("floor_main")).size(), 3u);
  const auto b = m.Bounds();
  EXPECT_NEAR(b.min().x(), -0.25, 1e-9);
  EXPECT_NEAR(b.max().x(), 24.25, 1e-9);
  EXPECT_NEAR(b.max().z(), 3.0, 1e-9);
}

TEST(BuildingModel, ReadsStlPlyAndGltf) {
  const std::string stl = WriteTemp("walls.stl",
                                    "solid wall_x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                                    "endloop\nendfacet\nendsolid wall_x\nsolid floor_y\nfacet normal 0 0 1\nouter loop\n"
                                    "vertex 0 0 -1\nvertex 1 0 -1\nvertex 0 1 -1\nendloop\nendfacet\nendsolid floor_y\n");
  BuildingModel a = BuildingModel::Load(stl);
  EXPECT_GE(a.FindComponent("wall_x"), 0);
  EXPECT_EQ(a.components()[a.ComponentIndex("floor_y")].kind, ComponentKind::kFloor);

  const std::string ply = WriteTemp("slab_1.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                    "end_header\n0 0 0\n2 0 0\n0 2 0\n3 0 1 2\n");
  BuildingModel b = BuildingModel::Load(ply);
  ASSERT_EQ(b.components().size(), 1u);
  EXPECT_EQ(b.components()[0].name, "slab_1") << "unnamed meshes take the file's name";
  EXPECT_NEAR(b.TotalArea(), 2.0, 1e-9);

  // glTF 2.0: one triangle in an embedded buffer, node named wall_g, translated.
  const std::string gltf = WriteTemp("one.gltf", R"({
    "asset": {"version": "2.0"},
    "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "wall_g", "mesh": 0, "translation": [10, 0, 0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]
  })");
  BuildingModel c = BuildingModel::Load(gltf);
  ASSERT_GE(c.FindComponent("wall_g"), 0);
  EXPECT_NEAR(c.Bounds().min().x(), 10.0, 1e-6);
}

// A model reads only files in its own folder: a glTF buffer or an OBJ mtllib
// that points outside it is refused by name, never read (issue #23); the same
// references inside the folder load.
TEST(BuildingModel, ReadsReferencedFilesOnlyInsideItsFolder) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "confined_model";
  fs::create_directories(dir / "inside");
  const std::string triangle(36, '\0');
  std::ofstream(dir / "outside.bin", std::ios::binary) << triangle;
  std::ofstream(dir / "inside" / "tri.bin", std::ios::binary) << triangle;
  std::ofstream(dir / "outside.mtl") << "newmtl concrete\nKd 0.5 0.5 0.5\n";
  std::ofstream(dir / "inside" / "local.mtl") << "newmtl concrete\nKd 0.5 0.5 0.5\n";
  const auto gltf = [&](const std::string& name, const std::string& uri) {
    const fs::path p = dir / "inside" / name;
    std::ofstream(p) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"name": "wall_g", "mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36, "uri": ")" +
                            uri + "\"}]}";
    return p.string();
  };
  const std::string out_gltf = gltf("out.gltf", "../outside.bin");
  EXPECT_NE(ErrorOf(out_gltf).find("outside.bin: outside the model's folder"), std::string::npos) << ErrorOf(out_gltf);
  const std::string abs_gltf = gltf("abs.gltf", (dir / "outside.bin").string());
  // assimp joins an absolute URI to the model's folder: not read either.
  EXPECT_NE(ErrorOf(abs_gltf).find("refers to a file it may not read"), std::string::npos) << ErrorOf(abs_gltf);
  // The in-folder buffer is read (its triangle is degenerate, so the load then
  // fails on the geometry, not on the file).
  EXPECT_EQ(ErrorOf(gltf("in.gltf", "tri.bin")).find("outside the model's folder"), std::string::npos);

  const auto obj = [&](const std::string& name, const std::string& mtllib) {
    const fs::path p = dir / "inside" / name;
    std::ofstream(p) << "mtllib " << mtllib << "\no wall_o\nv 0 0 0\nv 1 0 0\nv 0 0 1\nusemtl concrete\nf 1 2 3\n";
    return p.string();
  };
  const std::string out_obj = obj("out.obj", "../outside.mtl");
  EXPECT_NE(ErrorOf(out_obj).find("outside.mtl: outside the model's folder"), std::string::npos) << ErrorOf(out_obj);
  const BuildingModel ok = BuildingModel::Load(obj("in.obj", "local.mtl"));
  EXPECT_GE(ok.FindComponent("wall_o"), 0);
}

TEST(BuildingModel, ReadsIfcWallsAndSlabsAsComponents) {
  const BuildingModel m = BuildingModel::Load(test::SourcePath("tests/data/two_walls_slab.ifc"));
  ASSERT_EQ(m.components().size(), 3u);
  EXPECT_EQ(m.components()[m.ComponentIndex("Wall A")].kind, ComponentKind::kWall);
  EXPECT_EQ(m.components()[m.ComponentIndex("Wall B")].kind, ComponentKind::kWall);
  EXPECT_EQ(m.components()[m.ComponentIndex("Ground slab")].kind, ComponentKind::kFloor);
  // Placements are applied: wall B stands at x = 7..7.25 m, y = 0.5..4.5 m.
  const auto b = m.ComponentBounds(m.ComponentIndex("Wall B"));
  EXPECT_NEAR(b.min().x(), 7.0, 1e-6);
  EXPECT_NEAR(b.max().y(), 4.5, 1e-6);
  EXPECT_NEAR(m.ComponentBounds(m.ComponentIndex("Ground slab")).max().z(), 0.0, 1e-6);
}

TEST(BuildingModel, BrokenFilesGiveErrorsNamingTheFile) {
  std::string e = ErrorOf("/no/such/model.obj");
  EXPECT_NE(e.find("/no/such/model.obj"), std::string::npos) << e;
  const std::string garbage = WriteTemp("garbage.obj", "this is not an obj file\n\x01\x02\n");
  e = ErrorOf(garbage);
  EXPECT_NE(e.find("garbage.obj"), std::string::npos) << e;
  const std::string nan = WriteTemp("nan.obj", "o wall_n\nv 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  e = ErrorOf(nan);
  EXPECT_NE(e.find("nan.obj"), std::string::npos) << e;
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
  const std::string flat = WriteTemp("flat.obj", "o wall_f\nv 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  e = ErrorOf(flat);
  EXPECT_NE(e.find("degenerate"), std::string::npos) << e;
  const std::string mm = WriteTemp("millimetres.obj", "o wall_m\nv 0 0 0\nv 24000 0 0\nv 0 16000 0\nf 1 2 3\n");
  e = ErrorOf(mm);
  EXPECT_NE(e.find("millimetres"), std::string::npos) << e;
}

TEST(BuildingModel, TransformOneComponentOnly) {
  BuildingModel m = BuildingModel::Load(test::SourcePath("scenes/hall/hall.obj"));
  const int c = m.ComponentIndex("wall_east");
  const auto before_other = m.ComponentBounds(m.ComponentIndex("wall_south"));
  const auto before = m.ComponentBounds(c);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.02, 0, 0;
  m.TransformComponent(c, T);
  EXPECT_NEAR(m.ComponentBounds(c).min().x(), before.min().x() + 0.02, 1e-12);
  EXPECT_TRUE(m.ComponentBounds(m.ComponentIndex("wall_south")).isApprox(before_other));
}

TEST(BuildingModel, ComponentNameOfStripsDuplicateSuffixes) {
  EXPECT_EQ(BuildingModel::ComponentNameOf("wall_west.001"), "wall_west");
  EXPECT_EQ(BuildingModel::ComponentNameOf("wall_west"), "wall_west");
  EXPECT_EQ(BuildingModel::ComponentNameOf("v1.2b"), "v1.2b");
}

// The shipped two-storey house (scenes/house, IFC 2x3 in millimetres): one
// component per product, named by its decoded Name, with its GlobalId, entity,
// kind from entity and predefined type, storey and (doors) host wall.
TEST(BuildingModel, IfcHouseComponentsAreProductsWithNamesKindsAndStoreys) {
  const BuildingModel m = BuildingModel::Load(test::SourcePath("scenes/house/house.ifc"));
  ASSERT_EQ(m.storeys().size(), 2u);
  EXPECT_EQ(m.storeys()[0].name, "Erdgeschoss");
  EXPECT_NEAR(m.storeys()[0].elevation_m, 0.0, 1e-9);
  EXPECT_EQ(m.storeys()[1].name, "Obergeschoss");
  EXPECT_NEAR(m.storeys()[1].elevation_m, 3.0, 1e-6);
  auto comp = [&](const std::string& name) -> const Component& { return m.components()[m.ComponentIndex(name)]; };
  EXPECT_EQ(comp("Tür Küche").kind, ComponentKind::kDoor);            // UTF-8 intact, not "TrKche"
  EXPECT_EQ(comp("Tür Küche").entity, "IfcDoor");
  EXPECT_EQ(comp("Tür Küche").global_id.size(), 22u);
  EXPECT_EQ(comp("Tür Küche").host_wall, "Innenwand Küche");
  EXPECT_NEAR(comp("Tür Küche").overall_width_m, 1.6, 1e-9);
  EXPECT_EQ(comp("Fenster Küche").kind, ComponentKind::kWindow);      // a mapped item, resolved to its product
  EXPECT_EQ(comp("Dachplatte").kind, ComponentKind::kRoof);           // IfcSlab .ROOF. in an IfcRoof
  EXPECT_EQ(comp("Geschossdecke").kind, ComponentKind::kFloor);
  EXPECT_EQ(comp("Treppenlauf").kind, ComponentKind::kStair);
  EXPECT_EQ(comp("Geländer").kind, ComponentKind::kRailing);
  EXPECT_EQ(comp("Esstisch").kind, ComponentKind::kFurniture);
  EXPECT_EQ(comp("Gipskartondecke").kind, ComponentKind::kCeiling);   // IfcCovering .CEILING.
  EXPECT_EQ(comp("Duschwand").kind, ComponentKind::kPlate);
  EXPECT_EQ(m.storeys()[comp("Treppenlauf").storey].name, "Erdgeschoss");   // inherited from its IfcStair
  EXPECT_EQ(m.storeys()[comp("Dachplatte").storey].name, "Obergeschoss");
  // Two products share a Name on different storeys: the second keeps it with its GlobalId.
  int south_walls = 0;
  for (const auto& c : m.components()) {
    EXPECT_FALSE(c.global_id.empty()) << c.name;
    EXPECT_NE(c.name, "IfcMappedItem");
    EXPECT_GE(c.storey, 0) << c.name;
    south_walls += c.name.rfind("Außenwand Süd", 0) == 0;
    EXPECT_EQ(m.FindComponent(c.global_id), m.FindComponent(c.name)) << c.name;   // found by GlobalId too
  }
  EXPECT_EQ(south_walls, 2);
  EXPECT_TRUE(m.warnings().empty()) << m.warnings().front();
  // The band of the ground floor leaves out the upper slab, the upper storey and the roof.
  const std::vector<bool> band = m.ComponentsInBand(-0.3, 2.2);
  EXPECT_TRUE(band[m.ComponentIndex("Bodenplatte")]);
  EXPECT_TRUE(band[m.ComponentIndex("Treppenlauf")]);
  EXPECT_FALSE(band[m.ComponentIndex("Geschossdecke")]);
  EXPECT_FALSE(band[m.ComponentIndex("Dachplatte")]);
  EXPECT_FALSE(band[m.ComponentIndex("Gipskartondecke")]);
}

TEST(BuildingModel, IfcProductsWithoutGeometryAreWarnedAbout) {
  // The reader's test house: its door has no representation assimp reads.
  const BuildingModel m = BuildingModel::Load(test::SourcePath("tests/data/ifc/house_mm.ifc"));
  std::string all;
  for (const auto& w : m.warnings()) all += w + "\n";
  EXPECT_NE(all.find("IfcDoor 'Haustür'"), std::string::npos) << all;
  EXPECT_NE(all.find("has no geometry"), std::string::npos) << all;
  EXPECT_NEAR(m.Bounds().sizes().x(), 8.0, 1e-3) << "millimetres are scaled to metres";
}

TEST(BuildingModel, MeshesWithoutStoreysGetOnePerFloorLevel) {
  const BuildingModel m = BuildingModel::Load(test::SourcePath("scenes/hall/hall.obj"));
  ASSERT_EQ(m.storeys().size(), 1u);
  EXPECT_NEAR(m.storeys()[0].elevation_m, 0.0, 1e-6);
  for (const auto& c : m.components()) EXPECT_EQ(c.storey, 0) << c.name;
}

}  // namespace
}  // namespace waco::common
