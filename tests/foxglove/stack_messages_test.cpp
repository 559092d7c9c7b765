// The encoders of the stack's outputs, ground truth, the scene and the robot's
// frames (waco/foxglove/frames.hpp, scene.hpp, stack_messages.hpp,
// truth_messages.hpp): Foxglove's field names, values that can be checked by
// hand, and every message conforming to the schema written beside it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "waco/common/robot_model.hpp"
#include "waco/foxglove/frames.hpp"
#include "waco/foxglove/scene.hpp"
#include "waco/foxglove/stack_messages.hpp"
#include "waco/foxglove/truth_messages.hpp"

namespace waco::foxglove {
namespace {

// A small JSON Schema check of the subset our schemas use (type, properties,
// required, items, minItems/maxItems, enum, oneOf, minimum/maximum): returns
// the path of the first violation, empty when `v` conforms. Every object's
// properties must be in the schema too, so a misspelt field fails.
std::string Violation(const Json& schema, const Json& v, const std::string& at = "$") {
  if (schema.contains("oneOf")) {
    for (const Json& alt : schema["oneOf"])
      if (Violation(alt, v, at).empty()) return "";
    return at + ": matches no oneOf alternative: " + v.dump().substr(0, 80);
  }
  if (schema.contains("enum")) {
    for (const Json& e : schema["enum"])
      if (e == v) return "";
    return at + ": not one of " + schema["enum"].dump();
  }
  if (!schema.contains("type")) return "";
  const std::string type = schema["type"];
  if (type == "object") {
    if (!v.is_object()) return at + ": not an object";
    for (const Json& r : schema.value("required", Json::array()))
      if (!v.contains(r.get<std::string>())) return at + ": misses " + r.get<std::string>();
    for (const auto& [k, item] : v.items()) {
      if (!schema["properties"].contains(k)) return at + "." + k + ": not in the schema";
      if (auto bad = Violation(schema["properties"][k], item, at + "." + k); !bad.empty()) return bad;
    }
    return "";
  }
  if (type == "array") {
    if (!v.is_array()) return at + ": not an array";
    if (schema.contains("minItems") && v.size() < schema["minItems"].get<std::size_t>()) return at + ": too short";
    if (schema.contains("maxItems") && v.size() > schema["maxItems"].get<std::size_t>()) return at + ": too long";
    for (std::size_t i = 0; i < v.size(); ++i)
      if (auto bad = Violation(schema["items"], v[i], at + "[" + std::to_string(i) + "]"); !bad.empty()) return bad;
    return "";
  }
  if (type == "number") return v.is_number() ? "" : at + ": not a number";
  if (type == "integer") {
    if (!v.is_number_integer()) return at + ": not an integer";
    if (schema.contains("minimum") && v.get<double>() < schema["minimum"].get<double>()) return at + ": below minimum";
    if (schema.contains("maximum") && v.get<double>() > schema["maximum"].get<double>()) return at + ": above maximum";
    return "";
  }
  if (type == "string") return v.is_string() ? "" : at + ": not a string";
  if (type == "boolean") return v.is_boolean() ? "" : at + ": not a boolean";
  return at + ": unknown type " + type;
}

// The message parses, and conforms to the schema, whose title is `name`.
Json Conforming(const std::string& message, const std::string& schema_text, const std::string& name) {
  const Json schema = Json::parse(schema_text);
  EXPECT_EQ(schema.value("title", ""), name);
  const Json m = Json::parse(message);
  EXPECT_EQ(Violation(schema, m), "") << name << ": " << message.substr(0, 300);
  return m;
}

common::Rigidd Pose(double x, double y, double z, double yaw) {
  common::Rigidd T;
  T.R = common::RotZ(yaw);
  T.p << x, y, z;
  return T;
}

common::Rigidd FromJson(const Json& pose) {
  const Json& p = pose["position"];
  const Json& q = pose["orientation"];
  common::Rigidd T;
  T.R = Eigen::Quaterniond(q["w"].get<double>(), q["x"].get<double>(), q["y"].get<double>(), q["z"].get<double>())
            .toRotationMatrix();
  T.p << p["x"].get<double>(), p["y"].get<double>(), p["z"].get<double>();
  return T;
}

const common::RobotModel& Waco() {
  static const common::RobotModel robot = common::RobotModel::LoadUrdf(WACO_SOURCE_DIR "/robot_models/waco/waco.urdf");
  return robot;
}

TEST(FoxgloveFrames, FrameTransformHasFoxglovesFieldsAndConforms) {
  const FrameTransform f{12.25, "map", "base_link", Pose(1.0, -2.0, 0.1, 0.5)};
  const Json m = Conforming(EncodeFrameTransform(f), FrameTransformSchema(), "foxglove.FrameTransform");
  EXPECT_EQ(m["timestamp"]["sec"], 12);
  EXPECT_EQ(m["timestamp"]["nsec"], 250000000);
  EXPECT_EQ(m["parent_frame_id"], "map");
  EXPECT_EQ(m["child_frame_id"], "base_link");
  EXPECT_DOUBLE_EQ(m["translation"]["y"].get<double>(), -2.0);
  // A yaw of 0.5 rad: (0, 0, sin 0.25, cos 0.25).
  EXPECT_NEAR(m["rotation"]["z"].get<double>(), std::sin(0.25), 1e-15);
  EXPECT_NEAR(m["rotation"]["w"].get<double>(), std::cos(0.25), 1e-15);
}

TEST(FoxgloveFrames, QuaternionsAreUnitWithNonNegativeW) {
  for (double yaw : {0.0, 3.0, -3.1, M_PI}) {
    const Json q = QuaternionJson(common::RotZ(yaw));
    const double n = std::hypot(std::hypot(q["x"].get<double>(), q["y"].get<double>()),
                                std::hypot(q["z"].get<double>(), q["w"].get<double>()));
    EXPECT_NEAR(n, 1.0, 1e-12) << yaw;
    EXPECT_GE(q["w"].get<double>(), 0.0) << yaw;
  }
}

// Chaining the recorded fixed transforms from base_link gives the URDF's own
// fixed transforms (what Foxglove will compute from /tf_static).
TEST(FoxgloveFrames, FixedFramesChainToTheUrdfsTransforms) {
  std::map<std::string, FrameTransform> by_child;
  for (const auto& f : FixedFrames(Waco(), 0.0)) by_child[f.child] = f;
  ASSERT_TRUE(by_child.count("lidar"));
  ASSERT_TRUE(by_child.count("imu"));
  EXPECT_EQ(by_child["lidar"].parent, "mast");
  for (const char* child : {"lidar", "imu"}) {
    common::Rigidd T;
    for (std::string c = child; c != "base_link"; c = by_child.at(c).parent) T = by_child.at(c).T_parent_child * T;
    const common::Rigidd want = Waco().FixedTransform("base_link", child);
    EXPECT_LT((T.p - want.p).norm(), 1e-12) << child;
    EXPECT_LT((T.R - want.R).norm(), 1e-12) << child;
  }
  // A movable joint is never a fixed frame.
  for (const auto& [child, f] : by_child) EXPECT_NE(child, "arm_link_1");
}

// The arm's joint transforms at some q, chained with the fixed ones from
// arm_base to ee, give the kinematic chain's own end-effector pose.
TEST(FoxgloveFrames, JointFramesAtQReproduceTheChainsPose) {
  const common::KinematicChain chain = Waco().Chain("arm_base", "ee");
  const std::vector<double> q = {0.3, 2.9, 1.1, -0.7, 2.0, 0.4};
  std::map<std::string, FrameTransform> by_child;
  for (const auto& f : FixedFrames(Waco(), 0.0, "r/")) by_child[f.child] = f;
  for (const auto& f : JointFrames(Waco(), chain.joint_names(), q, 1.0, "r/")) by_child[f.child] = f;
  common::Rigidd T;
  for (std::string c = "r/ee"; c != "r/arm_base"; c = by_child.at(c).parent) T = by_child.at(c).T_parent_child * T;
  const common::Rigidd want = chain.Pose(q.data());
  EXPECT_LT((T.p - want.p).norm(), 1e-12);
  EXPECT_LT((T.R - want.R).norm(), 1e-12);
  EXPECT_THROW(JointFrames(Waco(), chain.joint_names(), {0.0}, 0.0), std::invalid_argument);
}

TEST(FoxgloveFrames, PosesInFrameConform) {
  const Json one = Conforming(EncodePoseInFrame(1.0, "map", Pose(1, 2, 3, 0)), PoseInFrameSchema(),
                              "foxglove.PoseInFrame");
  EXPECT_EQ(one["frame_id"], "map");
  EXPECT_DOUBLE_EQ(one["pose"]["position"]["z"].get<double>(), 3.0);
  const Json many = Conforming(EncodePlanarPath(2.0, {{0, 0, 0}, {1, 0, M_PI / 2}}), PosesInFrameSchema(),
                               "foxglove.PosesInFrame");
  ASSERT_EQ(many["poses"].size(), 2u);
  EXPECT_NEAR(FromJson(many["poses"][1]).R(1, 0), 1.0, 1e-12);   // x axis along +y
}

estimation::BaseEstimate AnEstimate() {
  estimation::BaseEstimate e;
  e.t_s = 3.5;
  e.T_building_base = Pose(4.0, 5.0, 0.0, 1.0);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) e.covariance(r, c) = r == c ? 1e-4 * (r + 1) : 1e-6 * (10 * r + c);
  e.health = estimation::EstimatorHealth::kDegraded;
  e.health_reason = "no LiDAR pose for 1.2 s";
  return e;
}

TEST(StackMessages, EstimateCarriesTheFullCovarianceRowMajorAndItsHealth) {
  const estimation::BaseEstimate e = AnEstimate();
  const Json m = Conforming(EncodeEstimate(e), EstimateSchema(), "waco.Estimate");
  ASSERT_EQ(m["covariance"].size(), 36u);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) EXPECT_EQ(m["covariance"][6 * r + c].get<double>(), e.covariance(r, c));
  EXPECT_DOUBLE_EQ(m["sigma_position_m"][1].get<double>(), std::sqrt(2e-4));
  EXPECT_DOUBLE_EQ(m["yaw_rad"].get<double>(), 1.0);
  EXPECT_EQ(m["health"], "degraded");
  EXPECT_EQ(m["health_reason"], "no LiDAR pose for 1.2 s");
  EXPECT_EQ(m["t_s"].get<double>(), 3.5);
}

TEST(StackMessages, IcpCorrectionIsTheResultInThePrediction) {
  estimation::IcpReport r;
  r.t_s = 10.02;
  r.t_scan_s = 9.9;
  r.T_building_lidar_guess = Pose(1.0, 1.0, 1.0, 0.2);
  r.result.T_building_lidar = r.T_building_lidar_guess * Pose(0.03, -0.01, 0.0, 0.004);
  r.result.status = localization::IcpStatus::kMaxIterations;
  r.result.points = 400;
  r.result.inliers = 300;
  r.result.iterations = 30;
  r.applied = false;
  const Json m = Conforming(EncodeIcpResult(r), IcpResultSchema(), "waco.IcpResult");
  EXPECT_NEAR(m["correction_translation_m"][0].get<double>(), 0.03, 1e-12);
  EXPECT_NEAR(m["correction_translation_m"][1].get<double>(), -0.01, 1e-12);
  EXPECT_NEAR(m["correction_rotation_rad"].get<double>(), 0.004, 1e-12);
  EXPECT_DOUBLE_EQ(m["fitness"].get<double>(), 0.75);
  EXPECT_EQ(m["status"], "max_iterations");
  EXPECT_FALSE(m["converged"].get<bool>());
  EXPECT_TRUE(m["usable"].get<bool>());
  EXPECT_FALSE(m["applied"].get<bool>());
}

TEST(StackMessages, HalResultConforms) {
  fine_localization::HalResult h;
  h.status = fine_localization::HalStatus::kConverged;
  h.T_building_base = Pose(2.0, 3.0, 0.0, 0.0);
  h.correction_m = {0.001, -0.002, 0.0};
  h.beams.resize(18);
  h.used_prior = true;
  const Json m = Conforming(EncodeHalResult(50.0, "mark_A", h), HalResultSchema(), "waco.HalResult");
  EXPECT_EQ(m["task"], "mark_A");
  EXPECT_EQ(m["beams"], 18);
  EXPECT_EQ(m["covariance"].size(), 9u);
  EXPECT_DOUBLE_EQ(m["correction_m"][1].get<double>(), -0.002);
}

TEST(StackMessages, TaskEventsAndTheirLogLines) {
  const TaskEvent failed{7.0, "goal_2", "navigate", "failed", "no path for 10.0 s", "", ""};
  const Json e = Conforming(EncodeTaskEvent(failed), TaskEventSchema(), "waco.TaskEvent");
  EXPECT_EQ(e["status"], "failed");
  const Json log = Conforming(EncodeTaskEventLog(failed), LogSchema(), "foxglove.Log");
  EXPECT_EQ(log["level"], 3);   // WARNING
  EXPECT_EQ(log["name"], "manager");
  EXPECT_EQ(log["message"], "task goal_2 (navigate): failed: no path for 10.0 s");
  const TaskEvent event{8.0, "", "", "event", "paused by the operator", "", ""};
  EXPECT_EQ(Json::parse(EncodeTaskEventLog(event))["level"], 2);   // INFO
  EXPECT_EQ(Json::parse(EncodeTaskEventLog(event))["message"], "paused by the operator");
}

// Each row's runs of obstacle cells are one cube: three in a row and one apart
// give two cubes, covering exactly those cells.
TEST(StackMessages, ObstacleGridRunsBecomeCubes) {
  const int nx = 8, ny = 3;
  std::vector<std::uint8_t> cells(nx * ny, 0);
  for (int ix : {1, 2, 3, 5}) cells[ix] = 1;          // row 0
  cells[2 * nx + 7] = 1;                              // row 2, the last cell
  const planning::ObstacleGrid grid(0.1, Eigen::Vector2d(-1.0, 2.0), nx, ny, cells);
  std::size_t cubes = 0;
  const Json m = Conforming(EncodeObstacleGrid(4.0, grid, {}, &cubes), SceneUpdateSchema(), "foxglove.SceneUpdate");
  ASSERT_EQ(cubes, 3u);
  const Json& c = m["entities"][0]["cubes"];
  EXPECT_EQ(m["entities"][0]["id"], "occupancy");
  EXPECT_NEAR(c[0]["pose"]["position"]["x"].get<double>(), -1.0 + 0.25, 1e-12);   // cells 1..3: x in [-0.9, -0.6]
  EXPECT_NEAR(c[0]["size"]["x"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(c[0]["pose"]["position"]["y"].get<double>(), 2.05, 1e-12);
  EXPECT_NEAR(c[1]["size"]["x"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(c[2]["pose"]["position"]["x"].get<double>(), -1.0 + 0.75, 1e-12);
  EXPECT_NEAR(c[2]["pose"]["position"]["y"].get<double>(), 2.25, 1e-12);
  MapSceneParams bad;
  bad.cell_height_m = 0.0;
  EXPECT_THROW(EncodeObstacleGrid(0.0, grid, bad), std::invalid_argument);
}

TEST(Scene, BuildingIsOneTriangleEntityPerComponentWithUniqueIds) {
  common::BuildingModel model;
  const std::vector<Eigen::Vector3d> quad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  model.AddComponent("floor", common::ComponentKind::kFloor, quad, {{0, 1, 2}, {0, 2, 3}});
  model.AddComponent("wall", common::ComponentKind::kWall, quad, {{0, 1, 2}});
  model.AddComponent("wall_b", common::ComponentKind::kWall, quad, {{0, 2, 3}});
  model.mutable_components()[2].name = "wall";   // two components of one name (an IFC file may have them)
  const Json m = Conforming(EncodeBuilding(0.0, model, {}), SceneUpdateSchema(), "foxglove.SceneUpdate");
  ASSERT_EQ(m["deletions"].size(), 1u);
  EXPECT_EQ(m["deletions"][0]["type"], 1);   // ALL: the scene replaces whatever was there
  ASSERT_EQ(m["entities"].size(), 3u);
  std::set<std::string> ids;
  for (const Json& e : m["entities"]) ids.insert(e["id"].get<std::string>());
  EXPECT_EQ(ids.size(), 3u);
  const Json& floor = m["entities"][0]["triangles"][0];
  EXPECT_EQ(floor["points"].size(), 4u);    // shared vertices once
  EXPECT_EQ(floor["indices"].size(), 6u);   // three per triangle
  EXPECT_EQ(floor["color"]["a"], 1.0);
  EXPECT_EQ(m["entities"][0]["frame_id"], "map");
  BuildingSceneParams bad;
  bad.alpha = 2.0;
  EXPECT_THROW(EncodeBuilding(0.0, model, bad), std::invalid_argument);
}

TEST(Scene, LineStripConforms) {
  SceneEntity e;
  e.id = "path";
  e.frame_id = "map";
  Json entity = EntityJson(e);
  entity["lines"].push_back(LineStripJson({{0, 0, 0}, {1, 1, 0}}, 0.02, ColorJson(0, 1, 0, 1)));
  const Json m = Conforming(EncodeSceneUpdate({entity}), SceneUpdateSchema(), "foxglove.SceneUpdate");
  EXPECT_EQ(m["entities"][0]["lines"][0]["type"], 0);   // LINE_STRIP
}

TEST(TruthMessages, GroundTruthAndAsBuiltConform) {
  TruthSample g;
  g.t_s = 1.5;
  g.T_building_base = Pose(1, 2, 0, 0.1);
  g.T_building_ee = Pose(1.5, 2, 1, 0.1);
  g.arm_q_rad = {1, 2, 3, 4, 5, 6};
  const Json m = Conforming(EncodeGroundTruth(g), GroundTruthSchema(), "waco.GroundTruth");
  EXPECT_DOUBLE_EQ(m["ee_pose"]["position"]["z"].get<double>(), 1.0);
  AsBuiltDeviation d;
  d.component = "w_wall_A";
  d.offset_m = {0.004, 0, 0};
  const Json a = Conforming(EncodeAsBuiltDeviations(0.0, {d}, {"pallet"}), AsBuiltDeviationsSchema(),
                            "waco.AsBuiltDeviations");
  EXPECT_EQ(a["deviations"][0]["component"], "w_wall_A");
  EXPECT_EQ(a["objects"][0], "pallet");
  const Json dots = Conforming(EncodeDots(9.0, {{1, 2, 1}, {1, 2.05, 1}}, 0.01), SceneUpdateSchema(),
                               "foxglove.SceneUpdate");
  EXPECT_EQ(dots["entities"][0]["spheres"].size(), 2u);
}

}  // namespace
}  // namespace waco::foxglove
