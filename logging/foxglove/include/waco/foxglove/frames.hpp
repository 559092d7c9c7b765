#pragma once
// Foxglove's geometry as JSON (message encoding "json", docs.foxglove.dev
// message schemas): Timestamp {sec, nsec}, Vector3 {x, y, z}, Quaternion
// {x, y, z, w}, Pose {position, orientation}, and the frame messages
// foxglove.FrameTransform, foxglove.FrameTransforms, foxglove.PoseInFrame and
// foxglove.PosesInFrame, with the robot's frame tree from its URDF.
//
// Frames (docs/logs.md): "map" is the building frame (the stack localizes
// against the building model, so its map is the building's); the robot's frames
// carry their URDF link names (base_link, imu, lidar, arm_base, arm_link_1..6,
// flange, ee, lds_0..2, ...); ground truth's carry the prefix "truth/".
// Units: m, rad; times: robot-clock seconds (0 at the robot's Activate), which
// the messages carry as Foxglove timestamps. Pure functions, no state: any thread.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "waco/common/geometry.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/foxglove/json_schema.hpp"

namespace waco::foxglove {

// The building frame, as Foxglove's 3D panel shows it.
inline constexpr const char* kMapFrame = "map";
// Ground truth's frames: this prefix before the URDF link name.
inline constexpr const char* kTruthPrefix = "truth/";

// Foxglove's geometry as JSON values (the scene and low-rate messages) and
// written in place (JsonWriter: the high-rate messages). Quaternions are
// normalized with w >= 0. (Foxglove's {sec, nsec}: TimeJson, json_schema.hpp.)
nlohmann::json Vector3Json(const Eigen::Vector3d& v);
nlohmann::json QuaternionJson(const Eigen::Matrix3d& R);
nlohmann::json PoseJson(const common::Rigidd& T);
void WriteTime(JsonWriter& w, double t_s);
void WriteVector3(JsonWriter& w, const Eigen::Vector3d& v);
void WriteQuaternion(JsonWriter& w, const Eigen::Matrix3d& R);
void WritePose(JsonWriter& w, const common::Rigidd& T);
// A vector as a JSON array [x, y, z] (waco messages; Foxglove's use Vector3).
nlohmann::json Vec3ArrayJson(const Eigen::Vector3d& v);
void WriteVec3Array(JsonWriter& w, const Eigen::Vector3d& v);
// A pose in the horizontal plane (x, y, yaw about z) at height z_m.
common::Rigidd PlanarPose(double x_m, double y_m, double yaw_rad, double z_m = 0.0);

// One transform: child's pose in parent (T_parent_child).
struct FrameTransform {
  double t_s = 0.0;
  std::string parent, child;
  common::Rigidd T_parent_child;
};
std::string EncodeFrameTransform(const FrameTransform& f);
// foxglove.FrameTransforms: {transforms: [FrameTransform...]}.
std::string EncodeFrameTransforms(const std::vector<FrameTransform>& fs);

// foxglove.PoseInFrame / foxglove.PosesInFrame.
std::string EncodePoseInFrame(double t_s, const std::string& frame_id, const common::Rigidd& T_frame_pose);
std::string EncodePosesInFrame(double t_s, const std::string& frame_id, const std::vector<common::Rigidd>& poses);

// The robot's kinematic tree as transforms (parent link -> child link of each
// joint, URDF names, prefixed by `prefix`): the fixed joints alone (they never
// change: recorded once), and the movable joints of `joints` at positions
// `q` (indexed like `joints`, radians or metres).
std::vector<FrameTransform> FixedFrames(const common::RobotModel& robot, double t_s, const std::string& prefix = "");
std::vector<FrameTransform> JointFrames(const common::RobotModel& robot, const std::vector<std::string>& joints,
                                        const std::vector<double>& q, double t_s, const std::string& prefix = "");

// The JSON Schemas (encoding "jsonschema") of the messages above, by Foxglove's
// names, and of their parts (for the schemas of other messages).
Json Vector3Schema(std::string_view description);
Json QuaternionSchema(std::string_view description);
Json PoseSchema(std::string_view description);
Json Vec3ArraySchema(std::string_view description);
std::string FrameTransformSchema();
std::string FrameTransformsSchema();
std::string PoseInFrameSchema();
std::string PosesInFrameSchema();

}  // namespace waco::foxglove
