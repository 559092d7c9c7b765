#pragma once
// BuildingModel: the as-planned building as a triangle mesh in the building frame
// (metres, z up) with named components (floor, walls, columns, openings).
//
// Loaded with assimp from OBJ, STL, PLY, glTF or IFC 2x3. A component is a named
// node of the file (an OBJ `o`/`g` object, a glTF node, an IFC element); nodes of
// the same name are merged, and a numeric suffix as Blender gives duplicates
// ("wall_west.001") is stripped, so one component may be several objects. Each
// object (assimp mesh) is a separate piece. The stack reads this model (map, ray-tracing, tasks);
// the simulator derives the as-built world from it by applying deviations.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace waco::common {

namespace ifc {
struct Metadata;
}

enum class ComponentKind {
  kFloor, kWall, kColumn, kOpening, kCeiling, kOther,
  kDoor, kWindow, kRoof, kStair, kRailing, kFurniture, kCovering, kSpace, kBeam, kPlate
};
const char* ToString(ComponentKind kind);
// Parses ToString's names ("floor", "door", ...); false if unknown.
bool ParseComponentKind(const std::string& text, ComponentKind& kind);
// Guesses the kind from a component name (case-insensitive prefixes): floor*,
// slab* -> floor; wall* -> wall; column* -> column; door* -> door; window*,
// glass* -> window; opening* -> opening; ceiling* -> ceiling; roof* -> roof;
// stair* -> stair; railing* -> railing.
ComponentKind GuessComponentKind(const std::string& name);
// The kind of an IFC product from its entity (IfcWallStandardCase) and
// predefined type (ROOF, LANDING, CEILING, ...; empty when none).
ComponentKind IfcComponentKind(const std::string& entity, const std::string& predefined_type);

struct Component {
  std::string name;                           // UTF-8
  ComponentKind kind = ComponentKind::kOther;
  std::vector<int> triangles;   // indices into BuildingModel::triangles()
  // IFC products: their GlobalId and entity (IfcDoor); empty for other formats.
  std::string global_id;
  std::string entity;
  std::string predefined_type;
  int storey = -1;              // index into BuildingModel::storeys(); -1 none
  // Doors and windows: the product's overall width (m); NaN when not given.
  double overall_width_m = std::numeric_limits<double>::quiet_NaN();
  // Doors: the wall the door's opening is cut into (component name); empty if unknown.
  std::string host_wall;
};
// "name" or, for IFC products, "name (GlobalId)": how messages name a component.
std::string Label(const Component& c);

// A storey: an IfcBuildingStorey, or for meshes without storeys one level per
// group of floor tops (docs/scenes.md).
struct Storey {
  std::string name;
  std::string global_id;        // IFC only
  double elevation_m = 0.0;     // its floor's top (building frame, m)
};

// Which axis of the file points up. IFC is z-up, but assimp's IFC importer hands
// it over y-up; glTF is y-up by specification. kAuto: y-up for .ifc/.gltf/.glb,
// z-up for everything else.
enum class UpAxis { kAuto, kY, kZ };

class BuildingModel {
 public:
  BuildingModel() = default;
  // Throws std::runtime_error naming the file for unreadable, empty or broken meshes
  // (NaN vertices, out-of-range indices, all-degenerate triangles). The result is
  // always in the building frame: z up, metres.
  static BuildingModel Load(const std::string& path, UpAxis up = UpAxis::kAuto);

  // Builds a model from raw triangles (tests, generated worlds).
  void AddComponent(const std::string& name, ComponentKind kind, const std::vector<Eigen::Vector3d>& vertices,
                    const std::vector<Eigen::Vector3i>& triangles);

  const std::string& source() const { return source_; }
  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  const std::vector<Eigen::Vector3i>& triangles() const { return triangles_; }
  const std::vector<int>& triangle_component() const { return triangle_component_; }
  const std::vector<Component>& components() const { return components_; }
  std::vector<Component>& mutable_components() { return components_; }
  const std::vector<Storey>& storeys() const { return storeys_; }   // by elevation, lowest first
  int StoreyIndex(const std::string& name_or_global_id) const;      // -1 if absent
  // What loading noticed and did not refuse (IFC products without geometry,
  // products in no storey), one sentence each.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Components whose bounding box reaches into [z_lo_m, z_hi_m] (building z).
  std::vector<bool> ComponentsInBand(double z_lo_m, double z_hi_m) const;
  // Meshes without storeys: one storey per level of floor-component tops
  // (levels within 0.5 m merged), each component on the highest storey whose
  // floor is at most 0.3 m above its lowest point (a floor: its top). Load
  // calls it for every format but IFC; call it after AddComponent.
  void DeriveStoreys();

  // By name, or by IFC GlobalId; -1 if absent.
  int FindComponent(const std::string& name) const;
  int ComponentIndex(const std::string& name) const;     // throws, listing the known names

  Eigen::Vector3d TriangleNormal(int t) const;           // unit, by vertex winding
  double TriangleArea(int t) const;
  Eigen::AlignedBox3d Bounds() const;
  Eigen::AlignedBox3d ComponentBounds(int component) const;
  double TotalArea() const;

  // Applies T (rigid) to the vertices of one component only. Shared vertices are
  // duplicated first so that other components do not move.
  void TransformComponent(int component, const Eigen::Isometry3d& T);
  // A copy without the components whose `keep[c]` is false (pieces preserved).
  BuildingModel Subset(const std::vector<bool>& keep) const;
  // Centroid of a component's vertices (area-weighted).
  Eigen::Vector3d ComponentCentroid(int component) const;

  // Pieces of a component: per source object (each AddComponent call), split into
  // parts connected through shared vertex indices. Triangle lists.
  std::vector<std::vector<int>> ConnectedPieces(int component) const;

  // Component name of a file node: strips a ".NNN" duplicate suffix.
  static std::string ComponentNameOf(const std::string& node_name);

  // Throws std::runtime_error (prefixed with `what`) if the mesh is broken.
  void Validate(const std::string& what) const;

 private:
  std::string source_;
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<int> triangle_component_;
  std::vector<int> triangle_object_;   // which AddComponent call added the triangle
  int num_objects_ = 0;
  std::vector<Component> components_;
  std::vector<Storey> storeys_;
  std::vector<std::string> warnings_;
  void AttachIfcStoreys(const ifc::Metadata& meta, const std::map<std::string, double>& storey_node_z);
  void AssignStoreysByHeight(bool only_unassigned);
};

}  // namespace waco::common
