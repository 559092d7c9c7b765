#include "waco/task_interface/tasks.hpp"

#include <cmath>
#include <set>
#include <utility>
#include <sstream>
#include <stdexcept>

namespace waco::task_interface {

namespace {

std::string Fmt(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// The component's triangle nearest to p (-1 when it has none) and the nearest point on it.
struct Face {
  int triangle = -1;
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  double distance_m = 1e300;
};
Face NearestFace(const common::BuildingModel& model, int component, const Eigen::Vector3d& p) {
  Face best;
  const auto& V = model.vertices();
  for (int t : model.components()[component].triangles) {
    const Eigen::Vector3i& f = model.triangles()[t];
    const Eigen::Vector3d q = ClosestOnTriangle(p, V[f[0]], V[f[1]], V[f[2]]);
    const double d = (q - p).norm();
    if (d < best.distance_m) best = {t, q, d};
  }
  return best;
}

}  // namespace



void PatternSpec::Validate() const {
  if (rows < 1 || rows > 50) throw std::invalid_argument("rows must be in [1, 50], got " + std::to_string(rows));
  if (cols < 1 || cols > 50) throw std::invalid_argument("cols must be in [1, 50], got " + std::to_string(cols));
  if (!(spacing_m > 0.0) || spacing_m > 1.0)
    throw std::invalid_argument("spacing_m must be in (0, 1] m, got " + std::to_string(spacing_m));
}

void TaskSpec::Validate() const {
  if (id.empty()) throw std::invalid_argument("a task needs an id");
  if (!position_m.allFinite()) throw std::invalid_argument("position_m must be finite");
}

void TaskInterfaceParams::Validate() const {
  common::RequirePositive(max_face_distance_m, "max_face_distance_m");
  common::RequireInRange(max_face_tilt_rad, 0.0, M_PI / 2, "max_face_tilt_rad");
  common::RequirePositive(approach_clearance_m, "approach_clearance_m");
  common::RequirePositive(face_probe_m, "face_probe_m");
}

std::vector<TaskSpec> LoadTaskList(const YAML::Node& node, const common::ConfigContext& ctx) {
  if (!node || !node.IsSequence()) common::ThrowConfigError(ctx, node, "expected a list of tasks");
  std::vector<TaskSpec> out;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < node.size(); ++i) {
    TaskSpec t;
    common::LoadParams(node[i], ctx.Index(i), t);
    if (!ids.insert(t.id).second)
      common::ThrowConfigError(ctx.Index(i).Child("id"), node[i]["id"], "duplicate task id '" + t.id + "'");
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<TaskSpec> LoadTaskFile(const std::string& path) {
  const common::YamlSection sec = common::LoadYamlSection(path, "tasks");
  return LoadTaskList(sec.node, sec.ctx);
}

TaskInterface::TaskInterface(const common::BuildingModel& model, const std::array<Eigen::Matrix3d, 3>& R_flange_lds,
                             const TaskInterfaceParams& params)
    : model_(model), R_flange_lds_(R_flange_lds), params_(params),
      caster_(std::make_unique<common::RayCaster>(model)) {
  params_.Validate();
}

TaskInterface::~TaskInterface() = default;

Resolution TaskInterface::Resolve(const TaskSpec& spec, const ToolPoseCheck& reach) const {
  Resolution res;
  auto reject = [&](const std::string& why) {
    res.reason = "task '" + spec.id + "': " + why;
    return res;
  };
  try {
    spec.Validate();
    spec.pattern.Validate();
  } catch (const std::invalid_argument& e) {
    return reject(e.what());
  }
  if (spec.component.empty()) return reject("a task needs the component it is on (or a site location)");
  const int comp = model_.FindComponent(spec.component);
  if (comp < 0) return reject("no component '" + spec.component + "' in the building model");
  // The face: the component's triangle nearest to the given position.
  const Face face = NearestFace(model_, comp, spec.position_m);
  if (face.triangle < 0) return reject("component '" + spec.component + "' has no triangles");
  if (face.distance_m > params_.max_face_distance_m) {
    std::ostringstream m;
    m.precision(3);
    m << "position " << Fmt(spec.position_m) << " is " << face.distance_m << " m from the nearest face of '"
      << spec.component << "' (at most " << params_.max_face_distance_m << " m): off the wall";
    return reject(m.str());
  }
  Eigen::Vector3d n = model_.TriangleNormal(face.triangle);
  // Outward: toward the side the position was given on (a point exactly on the
  // face keeps the winding's normal).
  if ((spec.position_m - face.point_m).dot(n) < -1e-9) n = -n;
  if (std::abs(n.z()) > std::sin(params_.max_face_tilt_rad))
    return reject("the face of '" + spec.component + "' at " + Fmt(face.point_m) +
                  " is not a wall (normal " + Fmt(n) + "): the tools work on vertical surfaces");
  n.z() = 0.0;
  n.normalize();

  fine_localization::TaskGeometry g;
  g.point_m = face.point_m;
  g.wall_normal = n;
  Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(n).normalized();
  if (!spec.lateral_reference.empty()) {
    const int lc = model_.FindComponent(spec.lateral_reference);
    if (lc < 0) return reject("no lateral reference component '" + spec.lateral_reference + "'");
    if (along.dot(model_.ComponentCentroid(lc) - face.point_m) < 0) along = -along;
  }
  g.lateral_direction = along;

  ResolvedTask out;
  out.spec = spec;
  out.geometry = g;
  const Eigen::Matrix3d R_tool = fine_localization::HeadOrientation(g, R_flange_lds_);
  const double r0 = 0.5 * (spec.pattern.rows - 1), c0 = 0.5 * (spec.pattern.cols - 1);
  for (int r = 0; r < spec.pattern.rows; ++r)
    for (int c = 0; c < spec.pattern.cols; ++c) {
      Dot d;
      d.id = spec.id + "/" + std::to_string(r) + std::to_string(c);
      // Row 0 on top; columns toward the lateral reference.
      d.p_building_m = face.point_m + (c - c0) * spec.pattern.spacing_m * along +
                       (r0 - r) * spec.pattern.spacing_m * Eigen::Vector3d::UnitZ();
      d.T_building_tool.R = R_tool;
      d.T_building_tool.p = d.p_building_m;
      const std::string why = CheckDot(d, spec.component, comp, n, reach);
      if (!why.empty()) return reject(why);
      out.dots.push_back(d);
    }
  res.task = std::move(out);
  return res;
}

std::string TaskInterface::CheckDot(const Dot& d, const std::string& component_name, int component,
                                    const Eigen::Vector3d& n, const ToolPoseCheck& reach) const {
  // On the face: a ray from just in front of the dot hits this component.
  const auto hit = caster_->Cast(d.p_building_m + params_.face_probe_m * n, -n, 0.0, 3 * params_.face_probe_m);
  if (!hit || model_.triangle_component()[hit->triangle] != component)
    return "dot " + d.id + " at " + Fmt(d.p_building_m) + " is off the face of '" + component_name + "'";
  // Nothing in front of it: the tool approaches along the normal.
  const Eigen::Vector3d front = d.p_building_m + params_.approach_clearance_m * n;
  const auto block = caster_->Cast(front, -n, 0.0, params_.approach_clearance_m - params_.face_probe_m);
  if (block)
    return "dot " + d.id + " is hidden behind '" +
           model_.components()[model_.triangle_component()[block->triangle]].name + "' (" +
           std::to_string(block->range_m) + " m in front of the approach pose)";
  if (reach) {
    const std::string why = reach(d.T_building_tool);
    if (!why.empty()) return "dot " + d.id + ": " + why;
  }
  return "";
}

const char* ToString(TaskState s) {
  switch (s) {
    case TaskState::kPending: return "pending";
    case TaskState::kActive: return "active";
    case TaskState::kDone: return "done";
    case TaskState::kFailed: return "failed";
    case TaskState::kSkipped: return "skipped";
  }
  return "?";
}

bool IsFinal(TaskState s) { return s == TaskState::kDone || s == TaskState::kFailed || s == TaskState::kSkipped; }

bool CanTransition(TaskState from, TaskState to) {
  switch (from) {
    case TaskState::kPending: return to == TaskState::kActive || to == TaskState::kSkipped;
    case TaskState::kActive: return IsFinal(to);
    default: return false;
  }
}

}  // namespace waco::task_interface
