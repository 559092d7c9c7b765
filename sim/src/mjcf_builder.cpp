#include "waco/sim/mjcf_builder.hpp"

#include <cctype>
#include <functional>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "waco/common/config.hpp"

namespace waco::sim {

using common::JointType;
using common::Shape;

void PhysicsParams::Validate() const {
  common::RequireInRange(timestep_s, 1e-4, 0.002, "timestep_s");
  constexpr int kMaxOffscreenPixels = 8192;   // an 8192 x 8192 RGBA buffer is 256 MiB
  if (offscreen_width < 16 || offscreen_height < 16 || offscreen_width > kMaxOffscreenPixels ||
      offscreen_height > kMaxOffscreenPixels)
    throw std::invalid_argument("offscreen_width/height = " + std::to_string(offscreen_width) + " x " +
                                std::to_string(offscreen_height) + ": must be within 16.." +
                                std::to_string(kMaxOffscreenPixels) + " pixels");
  common::RequirePositive(contact_timeconst_s, "contact_timeconst_s");
  common::RequirePositive(contact_dampratio, "contact_dampratio");
  if (friction_cone != "elliptic" && friction_cone != "pyramidal")
    throw std::invalid_argument("friction_cone = '" + friction_cone + "': must be 'elliptic' or 'pyramidal'");
  common::RequirePositive(impratio, "impratio");
  common::RequireInRange(clearance_probe_m, 0.0, 1.0, "clearance_probe_m");
  if (noslip_iterations < 0) throw std::invalid_argument("noslip_iterations must be >= 0");
  if (contact_timeconst_s < 2.0 * timestep_s)
    throw std::invalid_argument("contact_timeconst_s must be at least twice timestep_s for a stable contact");
}

std::string SanitizeName(const std::string& name) {
  std::string out;
  for (unsigned char c : name) out += (std::isalnum(c) || c == '_' || c == '-') ? static_cast<char>(c) : '_';
  if (out.empty()) out = "unnamed";
  return out;
}

namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(12) << (std::abs(v) < 1e-15 ? 0.0 : v);
  return s.str();
}
std::string Vec(const Eigen::Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }
std::string Quat(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z());
}
std::string Rgba(const Eigen::Vector4d& c) {
  return Num(c[0]) + " " + Num(c[1]) + " " + Num(c[2]) + " " + Num(c[3]);
}

std::string ShapeGeom(const Shape& s) {
  std::ostringstream g;
  g << "pos=\"" << Vec(s.T_link_shape.p) << "\" quat=\"" << Quat(s.T_link_shape.R) << "\" ";
  switch (s.type) {
    case Shape::Type::kBox: g << "type=\"box\" size=\"" << Vec(0.5 * s.box_size_m) << "\""; break;
    case Shape::Type::kCylinder:
      g << "type=\"cylinder\" size=\"" << Num(s.radius_m) << " " << Num(0.5 * s.length_m) << "\"";
      break;
    case Shape::Type::kSphere: g << "type=\"sphere\" size=\"" << Num(s.radius_m) << "\""; break;
    case Shape::Type::kMesh: return "";
  }
  return g.str();
}

Eigen::Vector4d MaterialColor(const std::string& name, const Material& m) {
  if (name == "brick") return {0.62, 0.32, 0.24, 1};
  if (name == "glass") return {0.55, 0.75, 0.9, 0.35};
  if (name == "metal") return {0.75, 0.76, 0.78, 1};
  if (name == "wood") return {0.72, 0.55, 0.35, 1};
  if (name == "fabric") return {0.2, 0.35, 0.75, 1};
  if (name == "cardboard") return {0.78, 0.62, 0.38, 1};
  if (name == "plaster") return {0.92, 0.92, 0.9, 1};
  const double g = 0.55 + 0.3 * m.reflectivity;
  return {g, g, g * 0.97, 1};
}

}  // namespace

MjcfModel BuildMjcf(const common::RobotModel& robot, const sim::DriveParams& drives, const AsBuiltWorld& world,
                    const PhysicsParams& physics) {
  physics.Validate();
  MjcfModel out;
  std::ostringstream x;
  x << "<mujoco model=\"waco_twin\">\n";
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  x << "  <option timestep=\"" << Num(physics.timestep_s)
    << "\" integrator=\"Euler\" cone=\"" << physics.friction_cone << "\" impratio=\"" << Num(physics.impratio)
    << "\" noslip_iterations=\"" << physics.noslip_iterations << "\" gravity=\"0 0 -9.81\" collision=\"predefined\"/>\n";
  x << "  <size njmax=\"600\" nconmax=\"400\"/>\n";
  x << "  <visual>\n"
    << "    <global offwidth=\"" << physics.offscreen_width << "\" offheight=\"" << physics.offscreen_height
    << "\" fovy=\"45\"/>\n"
    << "    <quality shadowsize=\"4096\" offsamples=\"4\"/>\n"
    << "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.5 0.5 0.5\" specular=\"0.05 0.05 0.05\"/>\n"
    << "    <map znear=\"0.01\" zfar=\"300\" shadowclip=\"30\"/>\n"
    << "  </visual>\n";
  x << "  <default>\n"
    << "    <default class=\"world\"><geom contype=\"1\" conaffinity=\"2\" condim=\"3\" friction=\"0.8 0.005 0.0001\"/></default>\n"
    << "    <default class=\"floor\"><geom contype=\"4\" conaffinity=\"8\" condim=\"3\" friction=\"0.8 0.005 0.0001\"/></default>\n"
    << "    <default class=\"robot_col\"><geom contype=\"2\" conaffinity=\"1\" condim=\"3\" group=\"3\" rgba=\"0.9 0.2 0.2 0.3\"/></default>\n"
    << "    <default class=\"robot_vis\"><geom contype=\"0\" conaffinity=\"0\" group=\"1\"/></default>\n"
    << "  </default>\n";
  x << "  <asset>\n"
    << "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.78 0.84 0.92\" rgb2=\"0.97 0.97 0.98\" width=\"256\" height=\"256\"/>\n"
    << "    <texture name=\"floor_grid\" type=\"2d\" builtin=\"checker\" rgb1=\"0.70 0.68 0.64\" rgb2=\"0.66 0.64 0.60\" width=\"512\" height=\"512\"/>\n"
    << "    <material name=\"m_floor\" texture=\"floor_grid\" texrepeat=\"1 1\" texuniform=\"true\"/>\n";
  for (std::size_t i = 0; i < world.material_names().size(); ++i)
    x << "    <material name=\"m_" << SanitizeName(world.material_names()[i]) << "\" rgba=\""
      << Rgba(MaterialColor(world.material_names()[i], world.material(static_cast<int>(i)))) << "\"/>\n";
  for (std::size_t k = 0; k < world.pieces().size(); ++k) {
    const CollisionPiece& p = world.pieces()[k];
    if (p.is_box || p.is_cylinder) continue;
    x << "    <mesh name=\"piece_" << k << "\" vertex=\"";
    for (const auto& v : p.vertices) x << Vec(v) << " ";
    x << "\" face=\"";
    for (const auto& f : p.faces) x << f[0] << " " << f[1] << " " << f[2] << " ";
    x << "\"/>\n";
  }
  x << "  </asset>\n";

  x << "  <worldbody>\n";
  x << "    <light name=\"sun\" directional=\"true\" pos=\"0 0 30\" dir=\"-0.35 -0.25 -1\" diffuse=\"0.55 0.55 0.55\" specular=\"0.1 0.1 0.1\" castshadow=\"false\"/>\n";
  // World pieces. Long boxes are cut into tiles so that MuJoCo's bounding-sphere
  // test rejects far pieces (a 24 m wall would reach the narrow phase with every
  // robot geom at every step). MuJoCo 2.2 has no midphase: with collision
  // "predefined" only the explicit robot-world pairs below are tested, instead of
  // every geom of every body (visual geoms included) against every world geom.
  constexpr double kMaxFloorTile = 4.0;
  constexpr double kMaxSolidTile = 4.0;
  // name, is floor, is a box (MuJoCo 2.2 computes distances within a margin
  // only for its analytic pairs, box/sphere against box: the convex (MPR) path
  // reports bogus distances there, which would turn the clearance probe into
  // phantom contacts).
  struct WorldGeom {
    std::string name;
    bool floor;
    bool box;
  };
  std::vector<WorldGeom> world_geoms;
  std::set<std::string> used;
  for (std::size_t k = 0; k < world.pieces().size(); ++k) {
    const CollisionPiece& p = world.pieces()[k];
    std::string name = "w_" + SanitizeName(p.component);
    for (int n = 1; used.count(name); ++n) name = "w_" + SanitizeName(p.component) + "_" + std::to_string(n);
    used.insert(name);
    const std::string mat = p.kind == common::ComponentKind::kFloor && world.material_names()[p.material] == "concrete"
                                ? "m_floor"
                                : "m_" + SanitizeName(world.material_names()[p.material]);
    const char* cls = p.kind == common::ComponentKind::kFloor ? "floor" : "world";
    if (!p.is_box) {
      x << "    <geom name=\"" << name << "\" class=\"" << cls << "\" material=\"" << mat << "\" pos=\""
        << Vec(p.T_world_piece.translation()) << "\" quat=\"" << Quat(p.T_world_piece.linear()) << "\" ";
      out.world_geom_piece[name] = static_cast<int>(k);
      if (p.is_cylinder) x << "type=\"cylinder\" size=\"" << Num(p.half_size_m.x()) << " " << Num(p.half_size_m.z()) << "\"";
      else x << "type=\"mesh\" mesh=\"piece_" << k << "\"";
      x << "/>\n";
      world_geoms.push_back({name, p.kind == common::ComponentKind::kFloor, false});
      continue;
    }
    Eigen::Vector3i n;
    const double max_tile = p.kind == common::ComponentKind::kFloor ? kMaxFloorTile : kMaxSolidTile;
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(2.0 * p.half_size_m[a] / max_tile)));
    const Eigen::Vector3d tile_half = p.half_size_m.cwiseQuotient(n.cast<double>());
    int tile = 0;
    for (int i = 0; i < n.x(); ++i)
      for (int j = 0; j < n.y(); ++j)
        for (int l = 0; l < n.z(); ++l, ++tile) {
          const Eigen::Vector3d c_local(-p.half_size_m.x() + (2 * i + 1) * tile_half.x(),
                                        -p.half_size_m.y() + (2 * j + 1) * tile_half.y(),
                                        -p.half_size_m.z() + (2 * l + 1) * tile_half.z());
          const std::string tname = n.prod() == 1 ? name : name + "_t" + std::to_string(tile);
          out.world_geom_piece[tname] = static_cast<int>(k);
          world_geoms.push_back({tname, p.kind == common::ComponentKind::kFloor, true});
          x << "    <geom name=\"" << tname << "\" class=\"" << cls << "\" material=\"" << mat << "\" pos=\""
            << Vec(p.T_world_piece * c_local) << "\" quat=\"" << Quat(p.T_world_piece.linear())
            << "\" type=\"box\" size=\"" << Vec(tile_half) << "\"/>\n";
        }
  }

  // Robot: bodies follow the URDF tree.
  struct RobotGeom {
    std::string name;
    bool wheel;
    bool probe_safe;   // box or sphere: an analytic pair with a world box
  };
  std::vector<RobotGeom> robot_geoms;
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  std::function<void(int, int)> emit = [&](int li, int depth) {
    const common::Link& L = links[li];
    const std::string ind(static_cast<std::size_t>(4 + 2 * depth), ' ');
    const int pj = L.parent_joint;
    if (pj < 0) {
      x << ind << "<body name=\"" << L.name << "\" pos=\"0 0 0\">\n";
      x << ind << "  <freejoint name=\"base_free\"/>\n";
    } else {
      const common::Joint& J = joints[pj];
      x << ind << "<body name=\"" << L.name << "\" pos=\"" << Vec(J.T_parent_child.p) << "\" quat=\""
        << Quat(J.T_parent_child.R) << "\">\n";
      if (J.Movable()) {
        x << ind << "  <joint name=\"" << J.name << "\" type=\""
          << (J.type == JointType::kPrismatic ? "slide" : "hinge") << "\" axis=\"" << Vec(J.axis) << "\"";
        if (J.Limited()) x << " limited=\"true\" range=\"" << Num(J.lower) << " " << Num(J.upper) << "\"";
        double damping = J.damping, friction = J.friction, armature = 0.0;
        if (J.name.rfind("wheel_", 0) == 0) armature = drives.wheels.reflected_inertia_kgm2;
        if (J.name.size() == 2 && J.name[0] == 'j' && J.name[1] >= '1' && J.name[1] <= '6') {
          const int a = J.name[1] - '1';
          armature = drives.arm.reflected_inertia_kgm2[a];
          damping += drives.arm.joint_damping_Nms_per_rad[a];
          friction += drives.arm.joint_friction_Nm[a];
        }
        if (J.name == "marker_spring") {
          x << " stiffness=\"" << Num(drives.marker.spring_stiffness_N_per_m) << "\" springref=\"0\"";
          damping += drives.marker.spring_damping_Ns_per_m;
        }
        if (damping > 0) x << " damping=\"" << Num(damping) << "\"";
        if (friction > 0) x << " frictionloss=\"" << Num(friction) << "\"";
        if (armature > 0) x << " armature=\"" << Num(armature) << "\"";
        x << "/>\n";
      }
    }
    if (L.mass_kg > 0) {
      const Eigen::Matrix3d& I = L.inertia_com;
      x << ind << "  <inertial pos=\"" << Vec(L.com_m) << "\" mass=\"" << Num(L.mass_kg) << "\" fullinertia=\""
        << Num(I(0, 0)) << " " << Num(I(1, 1)) << " " << Num(I(2, 2)) << " " << Num(I(0, 1)) << " " << Num(I(0, 2))
        << " " << Num(I(1, 2)) << "\"/>\n";
    }
    for (const Shape& s : L.visuals) {
      const std::string g = ShapeGeom(s);
      if (!g.empty()) x << ind << "  <geom class=\"robot_vis\" " << g << " rgba=\"" << Rgba(s.rgba) << "\"/>\n";
    }
    const bool is_wheel = L.name.rfind("wheel_", 0) == 0;
    for (const Shape& s : L.collisions) {
      const std::string g = ShapeGeom(s);
      if (g.empty()) continue;
      const std::string gname = "col_" + L.name + "_" + std::to_string(&s - L.collisions.data());
      robot_geoms.push_back(
          {gname, is_wheel, s.type == common::Shape::Type::kBox || s.type == common::Shape::Type::kSphere});
      x << ind << "  <geom class=\"robot_col\" " << g;
      // Only wheels touch the floor (contype/conaffinity bits: world 1/2, floor 4/8).
      if (is_wheel)
        x << " contype=\"10\" conaffinity=\"5\" friction=\"" << Num(drives.wheels.tyre_friction) << " 0.005 0.0001\" solref=\""
          << Num(physics.contact_timeconst_s) << " " << Num(physics.contact_dampratio) << "\"";
      x << " name=\"" << gname << "\"/>\n";
    }
    x << ind << "  <site name=\"" << L.name << "_site\" pos=\"0 0 0\" size=\"0.005\" group=\"4\"/>\n";
    for (int cj : L.child_joints) emit(joints[cj].child_link, depth + 1);
    x << ind << "</body>\n";
  };
  emit(robot.root_link(), 0);

  for (const auto& d : world.dynamic_obstacles()) {
    const Eigen::Vector3d pose = d.PoseAt(0.0);
    x << "    <body name=\"dyn_" << SanitizeName(d.name) << "\" mocap=\"true\" pos=\"" << Num(pose.x()) << " "
      << Num(pose.y()) << " " << Num(0.5 * d.size_m.z()) << "\">\n"
      << "      <geom name=\"dyn_" << SanitizeName(d.name) << "\" class=\"world\" type=\"box\" size=\"" << Vec(0.5 * d.size_m) << "\" material=\"m_"
      << SanitizeName(d.material) << "\"/>\n"
      << "    </body>\n";
    world_geoms.push_back({"dyn_" + SanitizeName(d.name), false, true});
  }
  x << "  </worldbody>\n";

  x << "  <contact>\n";
  // Wheel contacts: sliding friction in both tangent directions, no torsional
  // friction (a four-wheel skid-steer's turning resistance is the wheels' lateral
  // sliding) and rolling resistance (MuJoCo's rolling friction is a length: the
  // resisting torque per unit normal force), hence condim 6.
  const std::string tyre = Num(drives.wheels.tyre_friction);
  const std::string roll = Num(drives.wheels.tyre_rolling_friction_m);
  for (const RobotGeom& rg : robot_geoms)
    for (const WorldGeom& wg : world_geoms) {
      if (wg.floor && !rg.wheel) continue;   // only the wheels touch the floor
      x << "    <pair geom1=\"" << rg.name << "\" geom2=\"" << wg.name << "\" condim=\"" << (rg.wheel ? 6 : 3) << "\"";
      if (rg.wheel)
        x << " friction=\"" << tyre << " " << tyre << " 0 " << roll << " " << roll << "\" solref=\""
          << Num(physics.contact_timeconst_s) << " " << Num(physics.contact_dampratio) << "\" solimp=\""
          << Vec(physics.contact_solimp) << "\"";
      else {
        x << " friction=\"0.8 0.8 0.005 0.0001 0.0001\"";
        if (physics.clearance_probe_m > 0 && rg.probe_safe && wg.box)
          x << " margin=\"" << Num(physics.clearance_probe_m) << "\" gap=\"" << Num(physics.clearance_probe_m) << "\"";
      }
      x << "/>\n";
    }
  x << "  </contact>\n";

  x << "  <actuator>\n";
  for (const auto& J : joints) {
    if (!J.Movable()) continue;
    if (J.name.rfind("wheel_", 0) == 0) {
      // Torque motor; the velocity loop runs in the simulator's motor-controller emulation.
      x << "    <motor name=\"" << J.name << "\" joint=\"" << J.name << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\""
        << Num(-drives.wheels.max_torque_Nm) << " " << Num(drives.wheels.max_torque_Nm) << "\"/>\n";
    } else if (J.name != "marker_spring") {
      x << "    <motor name=\"" << J.name << "\" joint=\"" << J.name << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\""
        << Num(-J.effort_limit) << " " << Num(J.effort_limit) << "\"/>\n";
    }
  }
  x << "  </actuator>\n";
  x << "  <sensor>\n"
    << "    <gyro name=\"imu_gyro\" site=\"imu_site\"/>\n"
    << "    <accelerometer name=\"imu_accel\" site=\"imu_site\"/>\n"
    << "  </sensor>\n";
  x << "</mujoco>\n";
  out.xml = x.str();
  return out;
}

}  // namespace waco::sim
