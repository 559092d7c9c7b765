#include "waco/foxglove/frames.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>


namespace waco::foxglove {

using nlohmann::json;

json Vector3Json(const Eigen::Vector3d& v) {
  return {{"x", NumberJson(v.x())}, {"y", NumberJson(v.y())}, {"z", NumberJson(v.z())}};
}

namespace {
Eigen::Quaterniond Normalized(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();   // one of the two equal quaternions, the same every time
  return q;
}
}  // namespace

json QuaternionJson(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q = Normalized(R);
  return {{"x", NumberJson(q.x())}, {"y", NumberJson(q.y())}, {"z", NumberJson(q.z())}, {"w", NumberJson(q.w())}};
}

json PoseJson(const common::Rigidd& T) {
  return {{"position", Vector3Json(T.p)}, {"orientation", QuaternionJson(T.R)}};
}

void WriteTime(JsonWriter& w, double t_s) {
  const Json t = TimeJson(t_s);
  w.BeginObject().Key("sec").UInt(t["sec"].get<std::uint64_t>()).Key("nsec").UInt(t["nsec"].get<std::uint64_t>());
  w.EndObject();
}

void WriteVector3(JsonWriter& w, const Eigen::Vector3d& v) {
  w.BeginObject().Key("x").Number(v.x()).Key("y").Number(v.y()).Key("z").Number(v.z()).EndObject();
}

void WriteQuaternion(JsonWriter& w, const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q = Normalized(R);
  w.BeginObject().Key("x").Number(q.x()).Key("y").Number(q.y()).Key("z").Number(q.z()).Key("w").Number(q.w());
  w.EndObject();
}

void WritePose(JsonWriter& w, const common::Rigidd& T) {
  w.BeginObject().Key("position");
  WriteVector3(w, T.p);
  w.Key("orientation");
  WriteQuaternion(w, T.R);
  w.EndObject();
}

json Vec3ArrayJson(const Eigen::Vector3d& v) {
  return json::array({NumberJson(v.x()), NumberJson(v.y()), NumberJson(v.z())});
}

void WriteVec3Array(JsonWriter& w, const Eigen::Vector3d& v) {
  w.BeginArray().Number(v.x()).Number(v.y()).Number(v.z()).EndArray();
}

common::Rigidd PlanarPose(double x_m, double y_m, double yaw_rad, double z_m) {
  common::Rigidd T;
  T.R = common::RotZ(yaw_rad);
  T.p << x_m, y_m, z_m;
  return T;
}

namespace {
// The size a message of a few poses starts with (bytes), so most never reallocate.
constexpr std::size_t kPoseMessageBytes = 256;

void WriteFrameTransform(JsonWriter& w, const FrameTransform& f) {
  w.BeginObject().Key("timestamp");
  WriteTime(w, f.t_s);
  w.Key("parent_frame_id").String(f.parent).Key("child_frame_id").String(f.child).Key("translation");
  WriteVector3(w, f.T_parent_child.p);
  w.Key("rotation");
  WriteQuaternion(w, f.T_parent_child.R);
  w.EndObject();
}
}  // namespace

std::string EncodeFrameTransform(const FrameTransform& f) {
  JsonWriter w(kPoseMessageBytes);
  WriteFrameTransform(w, f);
  return std::move(w.text());
}

std::string EncodeFrameTransforms(const std::vector<FrameTransform>& fs) {
  JsonWriter w(kPoseMessageBytes * (fs.size() + 1));
  w.BeginObject().Key("transforms").BeginArray();
  for (const auto& f : fs) WriteFrameTransform(w, f);
  w.EndArray().EndObject();
  return std::move(w.text());
}

std::string EncodePoseInFrame(double t_s, const std::string& frame_id, const common::Rigidd& T_frame_pose) {
  JsonWriter w(kPoseMessageBytes);
  w.BeginObject().Key("timestamp");
  WriteTime(w, t_s);
  w.Key("frame_id").String(frame_id).Key("pose");
  WritePose(w, T_frame_pose);
  w.EndObject();
  return std::move(w.text());
}

std::string EncodePosesInFrame(double t_s, const std::string& frame_id, const std::vector<common::Rigidd>& poses) {
  JsonWriter w(kPoseMessageBytes * (poses.size() + 1));
  w.BeginObject().Key("timestamp");
  WriteTime(w, t_s);
  w.Key("frame_id").String(frame_id).Key("poses").BeginArray();
  for (const auto& T : poses) WritePose(w, T);
  w.EndArray().EndObject();
  return std::move(w.text());
}

namespace {

// The transform of joint j from the link poses (root frame) of one joint vector.
FrameTransform OfJoint(const common::RobotModel& robot, const common::Joint& j,
                       const std::vector<common::Rigidd>& poses, double t_s, const std::string& prefix) {
  return {t_s, prefix + robot.links()[j.parent_link].name, prefix + robot.links()[j.child_link].name,
          poses[j.parent_link].Inverse() * poses[j.child_link]};
}

}  // namespace

std::vector<FrameTransform> FixedFrames(const common::RobotModel& robot, double t_s, const std::string& prefix) {
  const std::vector<common::Rigidd> poses = robot.LinkPoses(std::vector<double>(robot.joints().size(), 0.0));
  std::vector<FrameTransform> out;
  for (const auto& j : robot.joints())
    if (!j.Movable()) out.push_back(OfJoint(robot, j, poses, t_s, prefix));
  return out;
}

std::vector<FrameTransform> JointFrames(const common::RobotModel& robot, const std::vector<std::string>& joints,
                                        const std::vector<double>& q, double t_s, const std::string& prefix) {
  if (q.size() != joints.size())
    throw std::invalid_argument("JointFrames: " + std::to_string(q.size()) + " positions for " +
                                std::to_string(joints.size()) + " joints");
  std::vector<double> all(robot.joints().size(), 0.0);
  std::vector<int> index;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    index.push_back(robot.JointIndex(joints[i]));
    all[index.back()] = q[i];
  }
  const std::vector<common::Rigidd> poses = robot.LinkPoses(all);
  std::vector<FrameTransform> out;
  for (int j : index) out.push_back(OfJoint(robot, robot.joints()[j], poses, t_s, prefix));
  return out;
}

Json Vector3Schema(std::string_view description) {
  return ObjectSchema("foxglove.Vector3", description,
                      {{"x", NumberSchema("x")}, {"y", NumberSchema("y")}, {"z", NumberSchema("z")}});
}

Json QuaternionSchema(std::string_view description) {
  return ObjectSchema("foxglove.Quaternion", description,
                      {{"x", NumberSchema("x")}, {"y", NumberSchema("y")}, {"z", NumberSchema("z")},
                       {"w", NumberSchema("w")}});
}

Json PoseSchema(std::string_view description) {
  return ObjectSchema("foxglove.Pose", description,
                      {{"position", Vector3Schema("Point denoting position in 3D space (m)")},
                       {"orientation", QuaternionSchema("Quaternion denoting orientation in 3D space")}});
}

Json Vec3ArraySchema(std::string_view description) { return FixedArraySchema(NumberSchema(""), 3, description); }

namespace {
json FrameTransformSchemaJson() {
  return ObjectSchema("foxglove.FrameTransform", "A transform between two reference frames in 3D space",
                      {{"timestamp", TimeSchema("Timestamp of the transform")},
                       {"parent_frame_id", StringSchema("Name of the parent frame")},
                       {"child_frame_id", StringSchema("Name of the child frame")},
                       {"translation", Vector3Schema("Translation of the child frame's origin in the parent (m)")},
                       {"rotation", QuaternionSchema("Rotation of the child frame in the parent")}});
}
}  // namespace

std::string FrameTransformSchema() { return SchemaText(FrameTransformSchemaJson()); }

std::string FrameTransformsSchema() {
  return SchemaText(ObjectSchema("foxglove.FrameTransforms", "An array of FrameTransform messages",
                                 {{"transforms", ArraySchema(FrameTransformSchemaJson(), "Array of transforms")}}));
}

std::string PoseInFrameSchema() {
  return SchemaText(
      ObjectSchema("foxglove.PoseInFrame", "A timestamped pose for an object or reference frame in 3D space",
                   {{"timestamp", TimeSchema("Timestamp of the pose")},
                    {"frame_id", StringSchema("Frame of reference for the pose position and orientation")},
                    {"pose", PoseSchema("Pose in 3D space")}}));
}

std::string PosesInFrameSchema() {
  return SchemaText(
      ObjectSchema("foxglove.PosesInFrame", "An array of timestamped poses for an object or reference frame",
                   {{"timestamp", TimeSchema("Timestamp of the poses")},
                    {"frame_id", StringSchema("Frame of reference for the pose positions and orientations")},
                    {"poses", ArraySchema(PoseSchema("A pose"), "Poses in 3D space")}}));
}

}  // namespace waco::foxglove
