#include "waco/emulator/truth_stream.hpp"

#include <stdexcept>

namespace waco::emulator {

using nlohmann::json;

namespace {

json Pose(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d p = T.translation();
  return json::array({p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()});
}

template <class A>
json Array(const A& a) {
  json j = json::array();
  for (double v : a) j.push_back(v);
  return j;
}

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

const json& Field(const json& j, const char* name) {
  const auto it = j.find(name);
  if (it == j.end()) throw std::invalid_argument(std::string("truth line: no field '") + name + "'");
  return *it;
}

double Number(const json& j, const char* name) {
  const json& f = Field(j, name);
  if (!f.is_number()) throw std::invalid_argument(std::string("truth line: '") + name + "' is not a number");
  return f.get<double>();
}

template <std::size_t N>
std::array<double, N> Numbers(const json& j, const char* name) {
  const json& f = Field(j, name);
  if (!f.is_array() || f.size() != N)
    throw std::invalid_argument(std::string("truth line: '") + name + "' is not " + std::to_string(N) + " numbers");
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i) {
    if (!f[i].is_number()) throw std::invalid_argument(std::string("truth line: '") + name + "' holds a non-number");
    a[i] = f[i].get<double>();
  }
  return a;
}

Eigen::Isometry3d PoseOf(const json& j, const char* name) {
  const auto a = Numbers<7>(j, name);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(a[3], a[4], a[5], a[6]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(a[0], a[1], a[2]);
  return T;
}

Eigen::Vector3d VecOf(const json& j, const char* name) {
  const auto a = Numbers<3>(j, name);
  return {a[0], a[1], a[2]};
}

std::string Text(const json& j, const char* name) {
  const json& f = Field(j, name);
  if (!f.is_string()) throw std::invalid_argument(std::string("truth line: '") + name + "' is not a string");
  return f.get<std::string>();
}

}  // namespace

std::string EncodeTruth(const sim::GroundTruth& g) {
  const json j = {{"type", "truth"},       {"t_s", g.t_s},
                  {"base", Pose(g.T_building_base)}, {"ee", Pose(g.T_building_ee)},
                  {"tip", Pose(g.T_building_marker_tip)}, {"lidar", Pose(g.T_building_lidar)},
                  {"v", Vec(g.v_building_base_mps)},      {"w", Vec(g.omega_building_base_radps)},
                  {"q", Array(g.arm_q_rad)},               {"dq", Array(g.arm_dq_radps)},
                  {"tau", Array(g.arm_tau_Nm)},            {"wheel_q", Array(g.wheel_angle_rad)},
                  {"wheel_dq", Array(g.wheel_velocity_radps)}, {"marker_m", g.marker_compression_m},
                  {"position_mode", g.arm_position_mode}};
  return j.dump() + "\n";
}

std::string EncodeDot(const sim::DotEvent& d) {
  return json({{"type", "dot"}, {"t_s", d.t_s}, {"p", Vec(d.p_building_m)}, {"component", d.component}}).dump() + "\n";
}

std::string EncodeContact(const sim::ContactEvent& c) {
  return json({{"type", "contact"}, {"t_s", c.t_s}, {"link", c.robot_link}, {"geom", c.world_geom},
               {"penetration_m", c.penetration_m}})
             .dump() +
         "\n";
}

std::string EncodeClearance(const std::string& body, double min_m) {
  return json({{"type", "clearance"}, {"body", body}, {"min_m", min_m}}).dump() + "\n";
}

std::string EncodeWarning(const std::string& text) { return json({{"type", "warning"}, {"text", text}}).dump() + "\n"; }

std::string EncodeEnd(double t_s, const std::string& reason) {
  return json({{"type", "end"}, {"t_s", t_s}, {"reason", reason}}).dump() + "\n";
}

TruthRecord DecodeTruthLine(const std::string& line) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("truth line: not JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("truth line: not a JSON object");
  TruthRecord r;
  const std::string type = Text(j, "type");
  if (type == "truth") {
    r.type = TruthRecord::Type::kTruth;
    sim::GroundTruth& g = r.truth;
    g.t_s = r.t_s = Number(j, "t_s");
    g.T_building_base = PoseOf(j, "base");
    g.T_building_ee = PoseOf(j, "ee");
    g.T_building_marker_tip = PoseOf(j, "tip");
    g.T_building_lidar = PoseOf(j, "lidar");
    g.v_building_base_mps = VecOf(j, "v");
    g.omega_building_base_radps = VecOf(j, "w");
    g.arm_q_rad = Numbers<6>(j, "q");
    g.arm_dq_radps = Numbers<6>(j, "dq");
    g.arm_tau_Nm = Numbers<6>(j, "tau");
    g.wheel_angle_rad = Numbers<4>(j, "wheel_q");
    g.wheel_velocity_radps = Numbers<4>(j, "wheel_dq");
    g.marker_compression_m = Number(j, "marker_m");
    const json& pm = Field(j, "position_mode");
    if (!pm.is_boolean()) throw std::invalid_argument("truth line: 'position_mode' is not a boolean");
    g.arm_position_mode = pm.get<bool>();
  } else if (type == "dot") {
    r.type = TruthRecord::Type::kDot;
    r.dot.t_s = r.t_s = Number(j, "t_s");
    r.dot.p_building_m = VecOf(j, "p");
    r.dot.component = Text(j, "component");
  } else if (type == "contact") {
    r.type = TruthRecord::Type::kContact;
    r.contact.t_s = r.t_s = Number(j, "t_s");
    r.contact.robot_link = Text(j, "link");
    r.contact.world_geom = Text(j, "geom");
    r.contact.penetration_m = Number(j, "penetration_m");
  } else if (type == "clearance") {
    r.type = TruthRecord::Type::kClearance;
    r.body = Text(j, "body");
    r.min_m = Number(j, "min_m");
  } else if (type == "warning") {
    r.type = TruthRecord::Type::kWarning;
    r.text = Text(j, "text");
  } else if (type == "end") {
    r.type = TruthRecord::Type::kEnd;
    r.t_s = Number(j, "t_s");
    r.text = Text(j, "reason");
  } else {
    throw std::invalid_argument("truth line: unknown type '" + type + "'");
  }
  return r;
}

}  // namespace waco::emulator
