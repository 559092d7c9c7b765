#pragma once
// RobotModel: the robot's kinematic tree, inertias and geometry parsed from URDF
// (urdfdom). The URDF in robot_models/waco/ is the single source of truth; the
// simulator's MuJoCo model is generated from this same structure.
//
// Frames: every link has a frame; a joint's origin is T_parent_child at zero joint
// position; a revolute joint rotates the child about `axis` (child frame), a
// prismatic one translates along it. Units: m, kg, kg m^2, rad, N m.

#include <limits>
#include <string>
#include <vector>

#include "waco/common/geometry.hpp"

namespace waco::common {

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

struct Shape {
  enum class Type { kBox, kCylinder, kSphere, kMesh };
  Type type = Type::kBox;
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();   // full edge lengths
  double radius_m = 0.0;                                   // cylinder, sphere
  double length_m = 0.0;                                   // cylinder, along z
  std::string mesh_file;                                   // mesh: the URDF's filename
  Rigidd T_link_shape;
  Eigen::Vector4d rgba{0.6, 0.6, 0.6, 1.0};                // visual colour, 0..1
};

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Rigidd T_parent_child;   // at zero joint position
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit, in the child frame
  // URDF <limit> and <dynamics>; rad or m (revolute / prismatic), per second, N m or N.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity();
  double effort_limit = std::numeric_limits<double>::infinity();
  double damping = 0.0;    // N m s/rad (N s/m)
  double friction = 0.0;   // N m (N)
  bool Movable() const { return type != JointType::kFixed; }
  bool Limited() const { return type == JointType::kRevolute || type == JointType::kPrismatic; }
};

struct Link {
  std::string name;
  int parent_joint = -1;
  std::vector<int> child_joints;
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();               // in link frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();        // about com, link axes
  std::vector<Shape> visuals;
  std::vector<Shape> collisions;
};

class KinematicChain;

// The shipped URDF (common::DataPath("robot_models/waco/waco.urdf")).
std::string DefaultUrdfPath();

class RobotModel {
 public:
  // Throws std::runtime_error naming the file on parse errors.
  static RobotModel LoadUrdf(const std::string& path);
  static RobotModel ParseUrdf(const std::string& xml, const std::string& source_name);

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  int root_link() const { return root_link_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  // -1 when absent.
  int FindLink(const std::string& name) const;
  int FindJoint(const std::string& name) const;
  // Throw std::out_of_range naming the missing frame.
  int LinkIndex(const std::string& name) const;
  int JointIndex(const std::string& name) const;

  // Pose of every link in the root frame; `joint_positions` is indexed like
  // joints() (entries of fixed joints are ignored).
  std::vector<Rigidd> LinkPoses(const std::vector<double>& joint_positions) const;
  // Pose of `link` relative to `ancestor` at zero for every joint in between;
  // throws if `ancestor` is not an ancestor of `link`.
  Rigidd FixedTransform(const std::string& ancestor, const std::string& link) const;

  // Movable joints from `from_link` down to `to_link` (a descendant).
  KinematicChain Chain(const std::string& from_link, const std::string& to_link) const;
  double TotalMass() const;

 private:
  std::string name_, source_;
  int root_link_ = -1;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
};

// A serial chain of joints between two links, evaluated for any scalar type.
class KinematicChain {
 public:
  struct Segment {
    Rigidd T_prev_joint;   // from the previous moving frame to this joint's frame at q = 0
    JointType type = JointType::kRevolute;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    int joint_index = -1;  // index into RobotModel::joints()
  };

  int NumJoints() const { return static_cast<int>(segments_.size()); }
  const std::vector<Segment>& segments() const { return segments_; }
  const Rigidd& T_last_tip() const { return T_last_tip_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  const std::vector<double>& velocity_limit() const { return velocity_limit_; }
  const std::vector<double>& effort_limit() const { return effort_limit_; }

  // Pose of the tip link in the chain's root link frame.
  template <class T>
  Rigid<T> Pose(const T* q) const {
    Rigid<T> T_acc = Rigid<T>::Identity();
    for (std::size_t i = 0; i < segments_.size(); ++i) T_acc = T_acc * SegmentTransform(i, q[i]);
    return T_acc * T_last_tip_.template cast<T>();
  }
  // Frame of each moving link (after joint i), then the tip: NumJoints() + 1 poses.
  template <class T>
  void Frames(const T* q, std::vector<Rigid<T>>& out) const {
    out.resize(segments_.size() + 1);
    Rigid<T> T_acc = Rigid<T>::Identity();
    for (std::size_t i = 0; i < segments_.size(); ++i) {
      T_acc = T_acc * SegmentTransform(i, q[i]);
      out[i] = T_acc;
    }
    out.back() = T_acc * T_last_tip_.template cast<T>();
  }
  template <class T>
  Rigid<T> SegmentTransform(std::size_t i, const T& q) const {
    const Segment& s = segments_[i];
    Rigid<T> motion;
    if (s.type == JointType::kPrismatic) {
      motion.p = s.axis.cast<T>() * q;
    } else {
      motion.R = AxisAngle<T>(s.axis, q);
    }
    return s.T_prev_joint.template cast<T>() * motion;
  }

 private:
  friend class RobotModel;
  std::vector<Segment> segments_;
  Rigidd T_last_tip_;
  std::vector<std::string> joint_names_;
  std::vector<double> lower_, upper_, velocity_limit_, effort_limit_;
};

}  // namespace waco::common
