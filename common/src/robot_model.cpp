#include "waco/common/robot_model.hpp"

#include "waco/common/data_path.hpp"
#include "waco/common/io.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <map>
#include <stdexcept>

namespace waco::common {

std::string DefaultUrdfPath() { return DataPath("robot_models/waco/waco.urdf"); }


namespace {

Rigidd ToRigid(const urdf::Pose& pose) {
  Rigidd T;
  T.p = {pose.position.x, pose.position.y, pose.position.z};
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  T.R = q.normalized().toRotationMatrix();
  return T;
}

bool ToShape(const urdf::GeometrySharedPtr& g, const urdf::Pose& origin, Shape& out) {
  if (!g) return false;
  out.T_link_shape = ToRigid(origin);
  switch (g->type) {
    case urdf::Geometry::BOX: {
      auto b = std::static_pointer_cast<urdf::Box>(g);
      out.type = Shape::Type::kBox;
      out.box_size_m = {b->dim.x, b->dim.y, b->dim.z};
      return true;
    }
    case urdf::Geometry::CYLINDER: {
      auto c = std::static_pointer_cast<urdf::Cylinder>(g);
      out.type = Shape::Type::kCylinder;
      out.radius_m = c->radius;
      out.length_m = c->length;
      return true;
    }
    case urdf::Geometry::SPHERE: {
      auto s = std::static_pointer_cast<urdf::Sphere>(g);
      out.type = Shape::Type::kSphere;
      out.radius_m = s->radius;
      return true;
    }
    case urdf::Geometry::MESH: {
      auto m = std::static_pointer_cast<urdf::Mesh>(g);
      out.type = Shape::Type::kMesh;
      out.mesh_file = m->filename;
      return true;
    }
  }
  return false;
}

// Links in a deterministic (depth-first from the root) order.
std::vector<urdf::LinkConstSharedPtr> LinksDepthFirst(const urdf::LinkConstSharedPtr& root) {
  std::vector<urdf::LinkConstSharedPtr> stack{root};
  std::vector<urdf::LinkConstSharedPtr> ordered;
  while (!stack.empty()) {
    auto l = stack.back();
    stack.pop_back();
    ordered.push_back(l);
    // Push children in reverse so that they pop in file order.
    for (auto it = l->child_links.rbegin(); it != l->child_links.rend(); ++it) stack.push_back(*it);
  }
  return ordered;
}

// A link with its inertia (about the COM, link axes) and shapes; no joints yet.
Link ToLink(const urdf::Link& l) {
  Link link;
  link.name = l.name;
  if (l.inertial) {
    link.mass_kg = l.inertial->mass;
    Rigidd T_link_com = ToRigid(l.inertial->origin);
    link.com_m = T_link_com.p;
    Eigen::Matrix3d I;
    I << l.inertial->ixx, l.inertial->ixy, l.inertial->ixz, l.inertial->ixy, l.inertial->iyy,
        l.inertial->iyz, l.inertial->ixz, l.inertial->iyz, l.inertial->izz;
    link.inertia_com = T_link_com.R * I * T_link_com.R.transpose();
  }
  for (const auto& v : l.visual_array) {
    Shape s;
    if (!v || !ToShape(v->geometry, v->origin, s)) continue;
    if (v->material) s.rgba = {v->material->color.r, v->material->color.g, v->material->color.b, v->material->color.a};
    link.visuals.push_back(s);
  }
  for (const auto& c : l.collision_array) {
    Shape s;
    if (c && ToShape(c->geometry, c->origin, s)) link.collisions.push_back(s);
  }
  return link;
}

JointType ToJointType(const urdf::Joint& uj, const std::string& source_name) {
  switch (uj.type) {
    case urdf::Joint::REVOLUTE: return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS: return JointType::kContinuous;
    case urdf::Joint::PRISMATIC: return JointType::kPrismatic;
    case urdf::Joint::FIXED: return JointType::kFixed;
    default:
      throw std::runtime_error(source_name + ": joint '" + uj.name +
                               "' has a type this model does not support (planar/floating)");
  }
}

// A joint with its links resolved through `link_index`; checks axis and limits.
Joint ToJoint(const urdf::Joint& uj, const std::map<std::string, int>& link_index, const std::string& source_name) {
  Joint j;
  j.name = uj.name;
  j.parent_link = link_index.at(uj.parent_link_name);
  j.child_link = link_index.at(uj.child_link_name);
  j.T_parent_child = ToRigid(uj.parent_to_joint_origin_transform);
  j.axis = Eigen::Vector3d(uj.axis.x, uj.axis.y, uj.axis.z);
  j.type = ToJointType(uj, source_name);
  if (j.Movable()) {
    if (j.axis.norm() < 1e-9) throw std::runtime_error(source_name + ": joint '" + j.name + "' has a zero axis");
    j.axis.normalize();
  }
  if (uj.limits) {
    if (j.Limited()) {
      j.lower = uj.limits->lower;
      j.upper = uj.limits->upper;
      if (!(j.lower <= j.upper))
        throw std::runtime_error(source_name + ": joint '" + j.name + "' has lower limit > upper limit");
    }
    if (uj.limits->velocity > 0) j.velocity_limit = uj.limits->velocity;
    if (uj.limits->effort > 0) j.effort_limit = uj.limits->effort;
  }
  if (uj.dynamics) {
    j.damping = uj.dynamics->damping;
    j.friction = uj.dynamics->friction;
  }
  return j;
}

}  // namespace

RobotModel RobotModel::LoadUrdf(const std::string& path) {
  return ParseUrdf(ReadInputFile(path, kMaxConfigFileBytes), path);
}

RobotModel RobotModel::ParseUrdf(const std::string& xml, const std::string& source_name) {
  urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(xml);
  if (!urdf_model) throw std::runtime_error(source_name + ": not a valid URDF (urdfdom could not parse it)");
  RobotModel model;
  model.name_ = urdf_model->getName();
  model.source_ = source_name;

  const std::vector<urdf::LinkConstSharedPtr> ordered = LinksDepthFirst(urdf_model->getRoot());
  std::map<std::string, int> link_index;
  for (const auto& l : ordered) {
    Link link = ToLink(*l);
    link_index[link.name] = static_cast<int>(model.links_.size());
    model.links_.push_back(link);
  }
  model.root_link_ = 0;
  for (const auto& l : ordered) {
    if (!l->parent_joint) continue;
    const Joint j = ToJoint(*l->parent_joint, link_index, source_name);
    const int ji = static_cast<int>(model.joints_.size());
    model.links_[j.child_link].parent_joint = ji;
    model.links_[j.parent_link].child_joints.push_back(ji);
    model.joints_.push_back(j);
  }
  return model;
}

int RobotModel::FindLink(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::FindJoint(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::LinkIndex(const std::string& name) const {
  int i = FindLink(name);
  if (i < 0) throw std::out_of_range(source_ + ": robot model has no link/frame named '" + name + "'");
  return i;
}

int RobotModel::JointIndex(const std::string& name) const {
  int i = FindJoint(name);
  if (i < 0) throw std::out_of_range(source_ + ": robot model has no joint named '" + name + "'");
  return i;
}

std::vector<Rigidd> RobotModel::LinkPoses(const std::vector<double>& q) const {
  if (q.size() != joints_.size())
    throw std::invalid_argument("LinkPoses: expected " + std::to_string(joints_.size()) + " joint positions, got " +
                                std::to_string(q.size()));
  std::vector<Rigidd> poses(links_.size());
  // Links are stored parent-before-child (depth-first), so one pass suffices.
  for (std::size_t li = 0; li < links_.size(); ++li) {
    const int pj = links_[li].parent_joint;
    if (pj < 0) continue;
    const Joint& j = joints_[pj];
    Rigidd motion;
    if (j.type == JointType::kPrismatic) motion.p = j.axis * q[pj];
    else if (j.Movable()) motion.R = AxisAngle<double>(j.axis, q[pj]);
    poses[li] = poses[j.parent_link] * j.T_parent_child * motion;
  }
  return poses;
}

Rigidd RobotModel::FixedTransform(const std::string& ancestor, const std::string& link) const {
  const int a = LinkIndex(ancestor);
  int l = LinkIndex(link);
  Rigidd T;
  while (l != a) {
    const int pj = links_[l].parent_joint;
    if (pj < 0) throw std::invalid_argument("'" + ancestor + "' is not an ancestor of '" + link + "'");
    T = joints_[pj].T_parent_child * T;
    l = joints_[pj].parent_link;
  }
  return T;
}

KinematicChain RobotModel::Chain(const std::string& from_link, const std::string& to_link) const {
  const int a = LinkIndex(from_link);
  int l = LinkIndex(to_link);
  std::vector<int> path;  // joints from tip up to root
  while (l != a) {
    const int pj = links_[l].parent_joint;
    if (pj < 0) throw std::invalid_argument("'" + from_link + "' is not an ancestor of '" + to_link + "'");
    path.push_back(pj);
    l = joints_[pj].parent_link;
  }
  std::reverse(path.begin(), path.end());
  KinematicChain chain;
  Rigidd pending;  // accumulated fixed transforms since the last moving joint
  for (int ji : path) {
    const Joint& j = joints_[ji];
    if (!j.Movable()) {
      pending = pending * j.T_parent_child;
      continue;
    }
    KinematicChain::Segment s;
    s.T_prev_joint = pending * j.T_parent_child;
    s.type = j.type;
    s.axis = j.axis;
    s.joint_index = ji;
    chain.segments_.push_back(s);
    chain.joint_names_.push_back(j.name);
    chain.lower_.push_back(j.lower);
    chain.upper_.push_back(j.upper);
    chain.velocity_limit_.push_back(j.velocity_limit);
    chain.effort_limit_.push_back(j.effort_limit);
    pending = Rigidd();
  }
  chain.T_last_tip_ = pending;
  return chain;
}

double RobotModel::TotalMass() const {
  double m = 0.0;
  for (const auto& l : links_) m += l.mass_kg;
  return m;
}

}  // namespace waco::common
