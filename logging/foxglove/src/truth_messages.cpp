#include "waco/foxglove/truth_messages.hpp"

#include "waco/foxglove/frames.hpp"
#include "waco/foxglove/scene.hpp"

namespace waco::foxglove {

namespace {
Json Numbers(const std::vector<double>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(NumberJson(x));
  return a;
}

constexpr std::size_t kArmJoints = 6;
constexpr std::size_t kGroundTruthBytes = 1024;   // a message's size, reserved up front
// The dots' colour: black ink.
constexpr double kDotRgba[4] = {0.05, 0.05, 0.05, 1.0};
}  // namespace

std::string EncodeGroundTruth(const TruthSample& g) {
  JsonWriter w(kGroundTruthBytes);
  w.BeginObject().Key("timestamp");
  WriteTime(w, g.t_s);
  w.Key("t_s").Number(g.t_s).Key("frame_id").String(kMapFrame).Key("base_pose");
  WritePose(w, g.T_building_base);
  w.Key("ee_pose");
  WritePose(w, g.T_building_ee);
  w.Key("base_velocity_mps");
  WriteVec3Array(w, g.v_building_base_mps);
  w.Key("base_angular_velocity_radps");
  WriteVec3Array(w, g.omega_building_base_radps);
  w.Key("arm_q_rad").BeginArray();
  for (double q : g.arm_q_rad) w.Number(q);
  w.EndArray().Key("marker_compression_m").Number(g.marker_compression_m).EndObject();
  return std::move(w.text());
}

std::string GroundTruthSchema() {
  return SchemaText(ObjectSchema(
      "waco.GroundTruth", "The simulator's ground truth (never visible to the stack)",
      {{"timestamp", TimeSchema("Time on the robot clock (as t_s)")},
       {"t_s", NumberSchema("Robot-clock time (s)")},
       {"frame_id", StringSchema("Frame of the poses: map (the building)")},
       {"base_pose", PoseSchema("True T_map_base_link (m)")},
       {"ee_pose", PoseSchema("True T_map_ee (m)")},
       {"base_velocity_mps", Vec3ArraySchema("True base velocity in map (m/s)")},
       {"base_angular_velocity_radps", Vec3ArraySchema("True base angular velocity in map (rad/s)")},
       {"arm_q_rad", FixedArraySchema(NumberSchema(""), kArmJoints, "True arm joint angles j1..j6 (rad)")},
       {"marker_compression_m", NumberSchema("The marker spring's compression (m)")}}));
}

std::string EncodeAsBuiltDeviations(double t_s, const std::vector<AsBuiltDeviation>& deviations,
                                    const std::vector<std::string>& objects) {
  Json list = Json::array();
  for (const auto& d : deviations)
    list.push_back({{"component", d.component},
                    {"offset_m", Vec3ArrayJson(d.offset_m)},
                    {"rotation_rad", Vec3ArrayJson(d.rotation_rad)},
                    {"pivot_m", Numbers(d.pivot_m)},
                    {"material", d.material},
                    {"removed", d.removed},
                    {"feather_m", NumberJson(d.feather_m)}});
  return MessageText(
      {{"timestamp", TimeJson(t_s)}, {"t_s", NumberJson(t_s)}, {"deviations", list}, {"objects", objects}});
}

std::string AsBuiltDeviationsSchema() {
  const Json deviation = ObjectSchema(
      "waco.AsBuiltDeviation", "One component of the as-built world off its model",
      {{"component", StringSchema("Component name in the as-planned model")},
       {"offset_m", Vec3ArraySchema("Translation (m, map)")},
       {"rotation_rad", Vec3ArraySchema("Roll, pitch, yaw about the pivot (rad)")},
       {"pivot_m", ArraySchema(NumberSchema(""), "Pivot [x, y, z] (m, map); empty: the component's centroid")},
       {"material", StringSchema("Material (empty: as planned)")},
       {"removed", BooleanSchema("Not built at all")},
       {"feather_m", NumberSchema("Fade width inside the edges (m; 0: rigid)")}});
  return SchemaText(ObjectSchema(
      "waco.AsBuiltDeviations", "How the as-built world differs from the as-planned model",
      {{"timestamp", TimeSchema("Time on the robot clock")},
       {"t_s", NumberSchema("Robot-clock time (s)")},
       {"deviations", ArraySchema(deviation, "The deviating components")},
       {"objects", ArraySchema(StringSchema(""), "Objects the model lacks (static objects, moving obstacles)")}}));
}

std::string EncodeDots(double t_s, const std::vector<Eigen::Vector3d>& dots, double diameter_m) {
  SceneEntity e;
  e.t_s = t_s;
  e.frame_id = kMapFrame;
  e.id = "dots";
  return EncodeSceneUpdate(e, {{"spheres", [&](JsonWriter& w) {
                                  for (const auto& p : dots)
                                    WriteSized(w, PlanarPose(p.x(), p.y(), 0.0, p.z()),
                                               Eigen::Vector3d::Constant(diameter_m), kDotRgba);
                                }}});
}

}  // namespace waco::foxglove
