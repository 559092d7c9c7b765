#include "waco/foxglove/scene.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "waco/foxglove/frames.hpp"

namespace waco::foxglove {

namespace {
// Foxglove's LineType and SceneEntityDeletionType values.
constexpr int kLineStrip = 0;
constexpr int kDeleteAll = 1;

// The primitive arrays of a foxglove.SceneEntity, in the schema's order.
constexpr const char* kPrimitiveArrays[] = {"arrows", "cubes", "spheres", "cylinders",
                                            "lines", "triangles", "texts", "models"};

struct Rgb {
  double r, g, b;
};

// How each kind of component is drawn.
Rgb KindColor(common::ComponentKind k) {
  using K = common::ComponentKind;
  switch (k) {
    case K::kFloor: return {0.55, 0.55, 0.55};
    case K::kWall: return {0.85, 0.82, 0.75};
    case K::kColumn: return {0.75, 0.72, 0.65};
    case K::kDoor: return {0.6, 0.4, 0.2};
    case K::kWindow: return {0.5, 0.7, 0.9};
    case K::kCeiling:
    case K::kRoof: return {0.7, 0.7, 0.75};
    case K::kStair:
    case K::kRailing: return {0.6, 0.6, 0.5};
    default: return {0.7, 0.7, 0.7};
  }
}
}  // namespace

void WriteEntity(JsonWriter& w, const SceneEntity& e, const PrimitiveWriters& primitives) {
  w.BeginObject().Key("timestamp");
  WriteTime(w, e.t_s);
  w.Key("frame_id").String(e.frame_id).Key("id").String(e.id);
  w.Key("lifetime").BeginObject().Key("sec").Int(0).Key("nsec").Int(0).EndObject();
  w.Key("frame_locked").Bool(e.frame_locked).Key("metadata").BeginArray();
  for (const auto& [k, v] : e.metadata) w.BeginObject().Key("key").String(k).Key("value").String(v).EndObject();
  w.EndArray();
  for (const char* a : kPrimitiveArrays) {
    w.Key(a).BeginArray();
    if (const auto it = primitives.find(a); it != primitives.end()) it->second(w);
    w.EndArray();
  }
  w.EndObject();
}

Json EntityJson(const SceneEntity& e) {
  JsonWriter w;
  WriteEntity(w, e, {});
  return Json::parse(w.text());
}

Json ColorJson(double r, double g, double b, double a) {
  return {{"r", NumberJson(r)}, {"g", NumberJson(g)}, {"b", NumberJson(b)}, {"a", NumberJson(a)}};
}

void WriteColor(JsonWriter& w, const double (&rgba)[4]) {
  w.BeginObject().Key("r").Number(rgba[0]).Key("g").Number(rgba[1]).Key("b").Number(rgba[2]);
  w.Key("a").Number(rgba[3]).EndObject();
}

void WriteSized(JsonWriter& w, const common::Rigidd& pose, const Eigen::Vector3d& size_m, const double (&rgba)[4]) {
  w.BeginObject().Key("pose");
  WritePose(w, pose);
  w.Key("size");
  WriteVector3(w, size_m);
  w.Key("color");
  WriteColor(w, rgba);
  w.EndObject();
}

Json LineStripJson(const std::vector<Eigen::Vector3d>& points, double thickness_m, const Json& color) {
  Json pts = Json::array();
  for (const auto& p : points) pts.push_back(Vector3Json(p));
  return {{"type", kLineStrip},          {"pose", PoseJson(common::Rigidd())},
          {"thickness", thickness_m},    {"scale_invariant", false},
          {"points", pts},               {"color", color},
          {"colors", Json::array()},     {"indices", Json::array()}};
}

Json TrianglesJson(const std::vector<Eigen::Vector3d>& points, const std::vector<std::uint32_t>& indices,
                   const Json& color) {
  Json pts = Json::array();
  for (const auto& p : points) pts.push_back(Vector3Json(p));
  return {{"pose", PoseJson(common::Rigidd())},
          {"points", pts},
          {"color", color},
          {"colors", Json::array()},
          {"indices", indices}};
}

std::string EncodeSceneUpdate(const std::vector<Json>& entities, double t_s, bool delete_all) {
  Json deletions = Json::array();
  if (delete_all) deletions.push_back({{"timestamp", TimeJson(t_s)}, {"type", kDeleteAll}, {"id", ""}});
  return MessageText({{"deletions", deletions}, {"entities", entities}});
}

std::string EncodeSceneUpdate(const SceneEntity& e, const PrimitiveWriters& primitives) {
  JsonWriter w;
  w.BeginObject().Key("deletions").BeginArray().EndArray().Key("entities").BeginArray();
  WriteEntity(w, e, primitives);
  w.EndArray().EndObject();
  return std::move(w.text());
}

namespace {
Json ColorSchema(std::string_view description) {
  return ObjectSchema("foxglove.Color", description,
                      {{"r", NumberSchema("Red, 0..1")}, {"g", NumberSchema("Green, 0..1")},
                       {"b", NumberSchema("Blue, 0..1")}, {"a", NumberSchema("Alpha, 0..1")}});
}

Json SizedSchema(std::string_view title, std::string_view what) {
  return ObjectSchema(title, what,
                      {{"pose", PoseSchema("Centre and orientation")},
                       {"size", Vector3Schema("Size along each axis (m)")},
                       {"color", ColorSchema("Colour")}});
}

Json LineSchema() {
  const Json u32 = IntegerSchema("", 0, std::numeric_limits<std::uint32_t>::max());
  return ObjectSchema(
      "foxglove.LinePrimitive", "Points connected by lines",
      {{"type", IntegerSchema("0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST", 0, 2)},
       {"pose", PoseSchema("Origin of the points")},
       {"thickness", NumberSchema("Line width (m, or pixels when scale_invariant)")},
       {"scale_invariant", BooleanSchema("thickness in pixels")},
       {"points", ArraySchema(Vector3Schema("A point (m)"), "Points along the line")},
       {"color", ColorSchema("Colour of the whole line")},
       {"colors", ArraySchema(ColorSchema("Per-point colour"), "Per-point colours (empty: color)")},
       {"indices", ArraySchema(u32, "Indices into points (empty: all, in order)")}});
}

Json TrianglesSchema() {
  const Json u32 = IntegerSchema("", 0, std::numeric_limits<std::uint32_t>::max());
  return ObjectSchema("foxglove.TriangleListPrimitive", "A set of triangles",
                      {{"pose", PoseSchema("Origin of the triangles")},
                       {"points", ArraySchema(Vector3Schema("A vertex (m)"), "Vertices")},
                       {"color", ColorSchema("Colour of the whole shape")},
                       {"colors", ArraySchema(ColorSchema("Per-vertex colour"), "Per-vertex colours (empty: color)")},
                       {"indices", ArraySchema(u32, "Three per triangle, into points")}});
}

Json EntitySchema() {
  const Json unused = Json{{"type", "object"}, {"description", "Not written by waco"}};
  Json meta = ObjectSchema("foxglove.KeyValuePair", "A key with its value",
                           {{"key", StringSchema("Key")}, {"value", StringSchema("Value")}});
  Json lifetime = TimeSchema("Lifetime after timestamp (zero: until replaced or deleted)");
  lifetime["title"] = "duration";
  return ObjectSchema(
      "foxglove.SceneEntity", "A visual element in a 3D scene",
      {{"timestamp", TimeSchema("Timestamp of the entity")},
       {"frame_id", StringSchema("Frame of reference")},
       {"id", StringSchema("Identifier; replaces an earlier entity of the same id on the topic")},
       {"lifetime", lifetime},
       {"frame_locked", BooleanSchema("Follow frame_id as it moves")},
       {"metadata", ArraySchema(meta, "Additional metadata")},
       {"arrows", ArraySchema(unused, "Arrow primitives")},
       {"cubes", ArraySchema(SizedSchema("foxglove.CubePrimitive", "A cube"), "Cube primitives")},
       {"spheres", ArraySchema(SizedSchema("foxglove.SpherePrimitive", "A sphere"), "Sphere primitives")},
       {"cylinders", ArraySchema(unused, "Cylinder primitives")},
       {"lines", ArraySchema(LineSchema(), "Line primitives")},
       {"triangles", ArraySchema(TrianglesSchema(), "Triangle list primitives")},
       {"texts", ArraySchema(unused, "Text primitives")},
       {"models", ArraySchema(unused, "Model primitives")}});
}
}  // namespace

std::string SceneUpdateSchema() {
  Json deletion = ObjectSchema("foxglove.SceneEntityDeletion", "Deletes entities",
                               {{"timestamp", TimeSchema("Applies to entities at or before this time")},
                                {"type", IntegerSchema("0 MATCHING_ID, 1 ALL", 0, 1)},
                                {"id", StringSchema("The entity to delete (type MATCHING_ID)")}});
  return SchemaText(ObjectSchema("foxglove.SceneUpdate", "An update to the entities displayed in a 3D scene",
                                 {{"deletions", ArraySchema(deletion, "Scene entities to delete")},
                                  {"entities", ArraySchema(EntitySchema(), "Scene entities to add or replace")}}));
}

void BuildingSceneParams::Validate() const {
  if (!(alpha >= 0.0 && alpha <= 1.0))
    throw std::invalid_argument("BuildingSceneParams.alpha = " + std::to_string(alpha) + ": must be within 0..1");
}

namespace {
// One component's triangles with their own vertex list (shared vertices once).
Json ComponentTriangles(const common::BuildingModel& model, const common::Component& c, const Json& color) {
  std::unordered_map<int, std::uint32_t> local;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint32_t> indices;
  for (int t : c.triangles)
    for (int k = 0; k < 3; ++k) {
      const int v = model.triangles()[t][k];
      auto [it, added] = local.try_emplace(v, static_cast<std::uint32_t>(points.size()));
      if (added) points.push_back(model.vertices()[v]);
      indices.push_back(it->second);
    }
  return TrianglesJson(points, indices, color);
}
}  // namespace

std::string EncodeBuilding(double t_s, const common::BuildingModel& model, const BuildingSceneParams& params) {
  params.Validate();
  std::vector<Json> entities;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < model.components().size(); ++i) {
    const common::Component& c = model.components()[i];
    if (c.triangles.empty()) continue;
    SceneEntity e;
    e.t_s = t_s;
    e.frame_id = kMapFrame;
    e.id = common::Label(c);
    if (!ids.insert(e.id).second) e.id += "#" + std::to_string(i);   // ids must be unique on a topic
    e.metadata = {{"component", c.name}, {"kind", common::ToString(c.kind)}};
    const Rgb rgb = KindColor(c.kind);
    const double a = c.kind == common::ComponentKind::kFloor ? 1.0 : params.alpha;
    Json entity = EntityJson(e);
    entity["triangles"].push_back(ComponentTriangles(model, c, ColorJson(rgb.r, rgb.g, rgb.b, a)));
    entities.push_back(std::move(entity));
  }
  return EncodeSceneUpdate(entities, t_s, true);
}

}  // namespace waco::foxglove
