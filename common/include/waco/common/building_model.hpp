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
#include <string>
#include <vector>

namespace waco::common {

enum class ComponentKind { kFloor, kWall, kColumn, kOpening, kCeiling, kOther };
const char* ToString(ComponentKind kind);
// Guesses the kind from a component name: "floor*", "slab*", "IfcSlab" -> floor;
// "wall*", "IfcWall*" -> wall; "column*", "IfcColumn" -> column; "window*",
// "door*", "opening*", "IfcWindow", "IfcDoor" -> opening; "ceiling*", "roof*" -> ceiling.
ComponentKind GuessComponentKind(const std::string& name);

struct Component {
  std::string name;
  ComponentKind kind = ComponentKind::kOther;
  std::vector<int> triangles;   // indices into BuildingModel::triangles()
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

  int FindComponent(const std::string& name) const;      // -1 if absent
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
};

}  // namespace waco::common
