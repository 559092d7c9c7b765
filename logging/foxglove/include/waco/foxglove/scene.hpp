#pragma once
// foxglove.SceneUpdate (docs.foxglove.dev message schemas) as JSON: entities
// of cubes, line strips and triangle lists, and the building model drawn as one
// entity of triangles per component, coloured by its kind, for the 3D panel.
//
// Frames and units: an entity's primitives are in its frame_id ("map" for the
// building and the navigation map), metres; colours r, g, b, a in 0..1.
// Times: robot-clock seconds. Pure functions: any thread.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "waco/common/building_model.hpp"
#include "waco/common/geometry.hpp"
#include "waco/foxglove/json_schema.hpp"

namespace waco::foxglove {

// The header of a foxglove.SceneEntity; its primitive arrays start empty.
struct SceneEntity {
  double t_s = 0.0;
  std::string frame_id;
  std::string id;                                 // replaces an earlier entity of this id on the topic
  bool frame_locked = false;
  std::map<std::string, std::string> metadata;    // becomes KeyValuePair[]
};
// The entity with empty arrows, cubes, spheres, cylinders, lines, triangles,
// texts and models, and a zero lifetime (it stays until replaced).
Json EntityJson(const SceneEntity& e);
// The same written in place, each array of `primitives` ("cubes", ...) by its
// function (large entities: the map's cubes, the dots).
using PrimitiveWriters = std::map<std::string, std::function<void(JsonWriter&)>>;
void WriteEntity(JsonWriter& w, const SceneEntity& e, const PrimitiveWriters& primitives);

Json ColorJson(double r, double g, double b, double a);
void WriteColor(JsonWriter& w, const double (&rgba)[4]);
// foxglove.CubePrimitive (and SpherePrimitive, the same fields): centre pose,
// full edge lengths or diameters (m).
void WriteSized(JsonWriter& w, const common::Rigidd& pose, const Eigen::Vector3d& size_m, const double (&rgba)[4]);
// foxglove.LinePrimitive of type LINE_STRIP through `points` (m), `thickness_m` wide.
Json LineStripJson(const std::vector<Eigen::Vector3d>& points, double thickness_m, const Json& color);
// foxglove.TriangleListPrimitive with shared vertices and indices (three per triangle).
Json TrianglesJson(const std::vector<Eigen::Vector3d>& points, const std::vector<std::uint32_t>& indices,
                   const Json& color);

// {deletions: [], entities}; `delete_all` first deletes every entity on the topic.
std::string EncodeSceneUpdate(const std::vector<Json>& entities, double t_s = 0.0, bool delete_all = false);
// A SceneUpdate of one entity (no deletions), written in place.
std::string EncodeSceneUpdate(const SceneEntity& e, const PrimitiveWriters& primitives);
std::string SceneUpdateSchema();

// The building drawn per component: an entity "<component name>" (frame "map")
// with the component's triangles, coloured by kind (floors grey, walls light,
// doors and windows tinted; transparency lets the robot show through), with
// metadata kind and component. Components without triangles are left out.
struct BuildingSceneParams {
  double alpha = 0.6;   // opacity of walls and everything but floors
  void Validate() const;
};
std::string EncodeBuilding(double t_s, const common::BuildingModel& model, const BuildingSceneParams& params);

}  // namespace waco::foxglove
