#include "waco/runner/scenario.hpp"

#include "waco/common/posix_io.hpp"
#include "waco/common/thread_priority.hpp"
#include "waco/mcap/writer.hpp"

#include <optional>
#include <sstream>
#include <set>
#include <tuple>

#include <arpa/inet.h>

#include <Eigen/Geometry>
#include <cmath>
#include <initializer_list>

#include "waco/common/base_geometry.hpp"
#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"
#include "waco/common/io.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/fine_localization/calibration.hpp"
#include "waco/sim/drives.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::runner {

using common::ConfigContext;

void RecordParams::Validate() const {
  if (lidar_every_n_scans < 0) throw std::invalid_argument("lidar_every_n_scans must be >= 0");
  if (thread_nice < 0 || thread_nice > common::kNiceMax)
    throw std::invalid_argument("thread_nice = " + std::to_string(thread_nice) + ": must be 0.." +
                                std::to_string(common::kNiceMax));
  if (mcap_zstd_level < mcap::kZstdMinLevel || mcap_zstd_level > mcap::kZstdMaxLevel)
    throw std::invalid_argument("mcap_zstd_level = " + std::to_string(mcap_zstd_level) + ": must be " +
                                std::to_string(mcap::kZstdMinLevel) + ".." + std::to_string(mcap::kZstdMaxLevel));
  common::RequirePositive(ground_truth_rate_hz, "ground_truth_rate_hz");
  if (!(flush_every_s >= 0.01 && flush_every_s <= 60.0))
    throw std::invalid_argument("flush_every_s must be within 0.01..60 s");
}

void RenderParams::Validate() const {
  if (width < 64 || height < 64 || width > 4096 || height > 4096)
    throw std::invalid_argument("width/height must be within 64..4096 pixels");
}

// A rough start guess is off by at most this much (m): beyond it the
// estimator's first scan matches another wall, not a worse guess.
constexpr double kMaxGuessErrorM = 5.0;

void PoseError::Validate() const {
  if (std::hypot(x_m, y_m) > kMaxGuessErrorM)
    throw std::invalid_argument("(x_m, y_m) = (" + common::NumberText(x_m) + ", " + common::NumberText(y_m) +
                                ") m: a start guess's error must be within " + common::NumberText(kMaxGuessErrorM) +
                                " m");
  common::RequireInRange(yaw_rad, -M_PI, M_PI, "yaw_rad");
}

void MetricsParams::Validate() const {
  common::RequireNonNegative(estimator_settle_s, "estimator_settle_s");
  common::RequireNonNegative(recovery_time_s, "recovery_time_s");
  for (const auto* windows : {&standstill_windows_s, &dropout_windows_s})
    for (const auto& w : *windows)
      if (!(w[0] >= 0.0 && w[0] < w[1]))
        throw std::invalid_argument(std::string(windows == &dropout_windows_s ? "dropout" : "standstill") +
                                    "_windows_s: [" + common::NumberText(w[0]) + ", " + common::NumberText(w[1]) +
                                    "] s: a window must be [from, to] with 0 <= from < to");
}

void InitialPoseParams::Validate() const {
  if (position_error_m.norm() > 0.5) throw std::invalid_argument("position_error_m above 0.5 m: not a LiDAR-grade guess");
}

std::string ApplyLocationDefaults(const std::map<std::string, sim::ReferencePoint>& reference_points,
                                  task_interface::TaskSpec& t, bool position_given) {
  if (t.location.empty()) return "";
  const auto it = reference_points.find(t.location);
  if (it == reference_points.end()) {
    std::string names;
    for (const auto& kv : reference_points) names += " " + kv.first;
    return "no reference point '" + t.location + "' in the site; known:" + names;
  }
  const sim::ReferencePoint& rp = it->second;
  if (t.component.empty()) t.component = rp.component;
  if (!position_given) t.position_m = rp.point_m;
  if (t.lateral_reference.empty()) t.lateral_reference = rp.lateral_reference;
  return "";
}

namespace {
// The robot's root link: the simulator's free joint and every frame of the
// stack hang from it.
constexpr const char* kBaseLink = "base_link";

// The shipped robot model (waco.urdf), read once; a tree rooted anywhere but
// the base (a joint's parent and child swapped) is refused by name.
const common::RobotModel& ShippedRobot() {
  static const common::RobotModel robot = [] {
    common::RobotModel r = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
    const std::string& root = r.links()[r.root_link()].name;
    if (root != kBaseLink)
      throw std::runtime_error(common::DefaultUrdfPath() + ": the tree's root link is '" + root + "', not '" +
                               kBaseLink + "': a joint's parent and child are swapped or a link is detached");
    return r;
  }();
  return robot;
}
}  // namespace

// The task interface on the as-planned model with the robot's sensor head.
task_interface::TaskInterface MakeTaskInterface(const common::BuildingModel& model) {
  const common::RobotModel& robot = ShippedRobot();
  std::array<Eigen::Matrix3d, 3> R_flange_lds;
  for (int k = 0; k < 3; ++k) R_flange_lds[k] = robot.FixedTransform("flange", "lds_" + std::to_string(k)).R;
  return task_interface::TaskInterface(model, R_flange_lds);
}

void ExperimentLoop::Validate() const {
  if (runs < 0 || runs > 10000) throw std::invalid_argument("runs must be in [0, 10000], got " + std::to_string(runs));
  if (runs > 0 && locations.empty()) throw std::invalid_argument("locations must name at least one reference point");
  common::RequirePositive(leave_distance_m[0], "leave_distance_m[0]");
  if (leave_distance_m[1] < leave_distance_m[0]) throw std::invalid_argument("leave_distance_m must be [min, max]");
  common::RequirePositive(leave_clearance_m, "leave_clearance_m");
  common::RequireInRange(leave_tolerance_m, 0.01, 3.0, "leave_tolerance_m");
}

void RandomGoals::Validate() const {
  if (count < 0 || count > 1000) throw std::invalid_argument("count must be in [0, 1000], got " + std::to_string(count));
  common::RequirePositive(min_distance_m, "min_distance_m");
  common::RequirePositive(min_clearance_m, "min_clearance_m");
}

void OperatorCommand::Validate() const {
  if (!(t_s >= 0.0)) throw std::invalid_argument("t_s must be >= 0");
  if (!command) throw std::invalid_argument("command must be given: one of " + common::EnumChoices<OperatorCommandType>());
}

void StationJob::Validate() const {
  if (!type) throw std::invalid_argument("type must be given: one of " + common::EnumChoices<StationJobType>());
  if (*type != StationJobType::kStow && location.empty()) throw std::invalid_argument("location must name a reference point");
  if (rows < 1 || cols < 1 || rows * cols > 100) throw std::invalid_argument("rows x cols must be 1..100 dots");
  common::RequireInRange(spacing_m, 0.005, 0.5, "spacing_m");
}

void Station::Validate() const {
  if (name.empty()) throw std::invalid_argument("name must be set");
  if (location.empty()) throw std::invalid_argument("location must name a reference point");
  common::RequireInRange(base_distance_m, 0.45, 1.5, "base_distance_m");
  common::RequirePositive(duration_s, "duration_s");
  if (jobs.empty()) throw std::invalid_argument("a station needs at least one job");
}

namespace {

// One step of an override's key: a mapping key, then list indices
// ("weights[2]" is key "weights", indices {2}).
struct KeyStep {
  std::string key;
  std::vector<std::size_t> indices;
};

// Splits "a.b[2].c" into steps; `fail` throws naming the override.
template <class Fail>
std::vector<KeyStep> ParseOverrideKey(const std::string& dotted, const Fail& fail) {
  std::vector<KeyStep> steps;
  std::stringstream ss(dotted);
  for (std::string k; std::getline(ss, k, '.');) {
    KeyStep step;
    const std::size_t open = k.find('[');
    step.key = k.substr(0, open);
    if (step.key.empty()) fail("an empty key");
    for (std::size_t at = open; at != std::string::npos; at = k.find('[', at)) {
      const std::size_t close = k.find(']', at);
      const std::string digits = close == std::string::npos ? "" : k.substr(at + 1, close - at - 1);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos ||
          (close + 1 < k.size() && k[close + 1] != '['))
        fail("'" + k + "': a list index is written key[N] with N a decimal number");
      step.indices.push_back(static_cast<std::size_t>(std::stoull(digits)));
      at = close + 1;
    }
    steps.push_back(std::move(step));
  }
  if (dotted.empty() || dotted.back() == '.') fail("an empty key");
  return steps;
}

// Applies one "a.b.c=value" or "a.b[2]=value" (value in YAML syntax) to the
// scenario's tree, creating missing mappings (a list index needs the list in
// the file); throws ConfigError naming the override.
void ApplyOverride(YAML::Node root, const std::string& path, const std::string& assignment) {
  const auto fail = [&](const std::string& why) {
    throw common::ConfigError(path + ": override '" + assignment + "': " + why);
  };
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) fail("expected dotted.key=value");
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    fail(std::string("the value is not YAML: ") + e.what());
  }
  const std::vector<KeyStep> steps = ParseOverrideKey(assignment.substr(0, eq), fail);
  YAML::Node node = root;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const KeyStep& step = steps[i];
    const bool last = i + 1 == steps.size();
    if (last && step.indices.empty()) {
      node[step.key] = value;
      return;
    }
    if (node[step.key] && !node[step.key].IsMap() && step.indices.empty()) fail("'" + step.key + "' is not a mapping");
    node.reset(node[step.key]);
    for (std::size_t j = 0; j < step.indices.size(); ++j) {
      const std::size_t index = step.indices[j];
      if (!node.IsSequence() || index >= node.size())
        fail("'" + step.key + "' is not a list with an item " + std::to_string(index) + " in the file (" +
             std::to_string(node.IsSequence() ? node.size() : 0) + " items); give the whole list in the scenario");
      if (last && j + 1 == step.indices.size()) {
        node[index] = value;
        return;
      }
      node.reset(node[index]);
    }
    if (!last && !node.IsMap() && node.IsDefined() && !node.IsNull()) fail("'" + step.key + "[...]' is not a mapping");
  }
}

}  // namespace

namespace {

// The top-level fields; returns the site file as written. The stack and the
// tasks are read on their own (ReadStack, ReadTasks).
std::string ReadTopLevel(const YAML::Node& root, const ConfigContext& ctx, Scenario& s) {
  std::string site;
  common::FieldReader r(root, ctx);
  r("name", s.name);
  r("description", s.description);
  r("seed", s.seed);
  r("duration_s", s.duration_s);
  r("site", site);
  r("start", s.start);
  r("as_built", s.as_built);
  r("sim", s.sim);
  RequireDriverActions(root["driver"], ctx.Child("driver"));
  r("driver", s.driver);
  r("record", s.record);
  r("profile", s.profile);
  r("render", s.render);
  r("metrics", s.metrics);
  r("stations", s.stations);
  r("goals", s.mission.goals);
  r("random_goals", s.mission.random_goals);
  r("experiment", s.mission.experiment);
  r("operator", s.mission.operator_commands);
  r("stop_when_done", s.mission.stop_when_done);
  r("hardware", s.hardware);
  r("storey", s.storey);
  r("doors", s.doors);
  if (root["operator_link"]) {
    OperatorLinkParams link;
    r("operator_link", link);
    s.operator_link = link;
  }
  r.Known("operator_link");
  r.Known("stack");
  r.Known("tasks");
  r.Known("task_file");
  r.RejectUnknownKeys();
  return site;
}

// `stack:`; the estimator's section holds the start pose error besides the
// estimator's own parameters. Paths relative to the scenario file `path`.
void ReadStack(const YAML::Node& stack, const ConfigContext& sc, const std::string& path, StackConfig& out) {
  common::FieldReader sr(stack, sc);
  sr.Known("estimator");
  sr("station", out.station);
  sr("localization", out.localization);
  sr("manager", out.manager);
  sr("mpc", out.mpc);
  sr("control", out.control);
  sr("initial_pose", out.initial_pose);
  sr("calibration_file", out.calibration_file);
  sr("storey_band", out.storey_band);
  sr.RejectUnknownKeys();
  if (!out.calibration_file.empty()) out.calibration_file = common::ResolvePath(path, out.calibration_file);
  if (const YAML::Node est = stack["estimator"]) {
    out.estimator = true;
    const ConfigContext ec = sc.Child("estimator");
    // initial_pose_error is read, then taken out of the scenario's own tree (a
    // copy of the section would lose every line number) before the estimator's
    // parameters are read from what is left.
    YAML::Node params = est;
    if (params.IsMap() && params["initial_pose_error"]) {
      common::LoadParams(params["initial_pose_error"], ec.Child("initial_pose_error"), out.initial_pose_error);
      params.remove("initial_pose_error");
    }
    out.estimator_params = estimation::LoadEstimatorNodeParams(params, ec);
  }
  // The run reads the head calibration: so does validation (and names it).
  if (!out.calibration_file.empty()) {
    try {
      (void)fine_localization::LoadHeadCalibration(out.calibration_file);
    } catch (const std::runtime_error& e) {
      common::ThrowConfigError(sc.Child("calibration_file"), stack["calibration_file"],
                               std::string("cannot load the head calibration: ") + e.what());
    }
  }
}

// `tasks:` or `task_file:`; returns the task file's section (kept for the
// location defaults and error locations), none for inline tasks.
std::optional<common::YamlSection> ReadTasks(const YAML::Node& root, const ConfigContext& ctx, const std::string& path,
                                             Scenario& s) {
  if (root["tasks"] && root["task_file"])
    common::ThrowConfigError(ctx.Child("task_file"), root["task_file"], "give either 'tasks' or 'task_file', not both");
  if (root["tasks"]) s.mission.tasks = task_interface::LoadTaskList(root["tasks"], ctx.Child("tasks"));
  std::optional<common::YamlSection> task_file;
  if (!root["task_file"]) return task_file;
  std::string tf;
  common::FieldReader(root, ctx)("task_file", tf);
  try {
    task_file.emplace(common::LoadYamlSection(common::ResolvePath(path, tf), "tasks"));
    s.mission.tasks = task_interface::LoadTaskList(task_file->node, task_file->ctx);
  } catch (const common::ConfigError& e) {
    common::ThrowConfigError(ctx.Child("task_file"), root["task_file"], std::string("cannot load tasks: ") + e.what());
  }
  return task_file;
}

// The required fields, then the site (relative to the scenario file `path`).
void LoadSiteOf(const YAML::Node& root, const ConfigContext& ctx, const std::string& path, const std::string& site,
                Scenario& s) {
  if (s.name.empty()) common::ThrowConfigError(ctx.Child("name"), root["name"], "the scenario needs a name");
  if (!(s.duration_s > 0) || s.duration_s > 24 * 3600)
    common::ThrowConfigError(ctx.Child("duration_s"), root["duration_s"],
                             "must be in (0, 86400] s, got " + std::to_string(s.duration_s));
  if (site.empty()) common::ThrowConfigError(ctx.Child("site"), root["site"], "the scenario must name a site file");
  s.site_file = common::ResolvePath(path, site);
  try {
    s.site = sim::LoadSite(s.site_file);
  } catch (const common::ConfigError& e) {
    common::ThrowConfigError(ctx.Child("site"), root["site"], std::string("cannot load site: ") + e.what());
  } catch (const std::runtime_error& e) {
    common::ThrowConfigError(ctx.Child("site"), root["site"], std::string("cannot load site: ") + e.what());
  }
}

// The storey the robot works on: the named one, else the lowest whose floor is
// under the start pose; the stack's model is what reaches into its band.
void ResolveStorey(const YAML::Node& root, const ConfigContext& ctx, Scenario& s) {
  const common::BuildingModel& m = s.site.model;
  s.working_storey = -1;
  if (!s.storey.empty()) {
    s.working_storey = m.StoreyIndex(s.storey);
    if (s.working_storey < 0) {
      std::string known;
      for (const auto& st : m.storeys()) known += " '" + st.name + "'";
      common::ThrowConfigError(ctx.Child("storey"), root["storey"],
                               "no storey '" + s.storey + "' in " + s.site.mesh_path + "; storeys:" +
                                   (known.empty() ? " none" : known));
    }
  }
  for (std::size_t st = 0; s.working_storey < 0 && st < m.storeys().size(); ++st)
    for (std::size_t c = 0; c < m.components().size(); ++c) {
      const common::Component& comp = m.components()[c];
      if (comp.kind != common::ComponentKind::kFloor || comp.storey != static_cast<int>(st)) continue;
      const Eigen::AlignedBox3d b = m.ComponentBounds(static_cast<int>(c));
      if (s.start.x_m >= b.min().x() && s.start.x_m <= b.max().x() && s.start.y_m >= b.min().y() &&
          s.start.y_m <= b.max().y()) {
        s.working_storey = static_cast<int>(st);
        break;
      }
    }
  s.stack_model = m;
  if (s.working_storey < 0) return;
  const double floor_z = m.storeys()[s.working_storey].elevation_m;
  // The robot starts on this storey's floor (a one-storey site keeps the
  // simulator's default: the first floor below 1 m).
  if (m.storeys().size() > 1) {
    s.start.floor_search_z_m = floor_z + 1.0;
    s.start_floor_z_m = floor_z;
  }
  const std::vector<bool> keep = m.ComponentsInBand(floor_z - s.stack.storey_band.below_m,
                                                    floor_z + s.stack.storey_band.above_m);
  if (std::find(keep.begin(), keep.end(), false) != keep.end()) s.stack_model = m.Subset(keep);
}

// Open doors leave the as-built world (sim::DoorState): the site's states with
// the scenario's `doors` over them.
void ApplyDoors(const YAML::Node& root, const ConfigContext& ctx, Scenario& s) {
  std::vector<std::string> open;
  try {
    open = sim::OpenDoors(s.site, s.doors);
  } catch (const std::invalid_argument& e) {
    common::ThrowConfigError(ctx.Child("doors"), root["doors"], e.what());
  }
  for (const std::string& door : open) {
    bool deviated = false;
    for (const auto& d : s.as_built.components) deviated = deviated || d.component == door;
    if (deviated) continue;
    sim::ComponentDeviation removed;
    removed.component = door;
    removed.removed = true;
    s.as_built.components.push_back(removed);
  }
}

// As-built deviations must name components that exist, and materials of the
// site's library.
void CheckAsBuilt(const YAML::Node& root, const ConfigContext& ctx, const Scenario& s) {
  const YAML::Node ab = root["as_built"];
  const ConfigContext abc = ctx.Child("as_built");
  for (std::size_t i = 0; i < s.as_built.components.size(); ++i) {
    const auto& c = s.as_built.components[i].component;
    if (s.site.model.FindComponent(c) >= 0) continue;
    std::string known;
    for (const auto& comp : s.site.model.components()) known += " " + comp.name;
    common::ThrowConfigError(abc.Child("components").Index(i).Child("component"), ab["components"][i]["component"],
                             "no component '" + c + "' in " + s.site.mesh_path + "; components:" + known);
  }
  auto check_material = [&](const std::string& mat, const ConfigContext& c, const YAML::Node& n) {
    if (mat.empty() || s.site.materials.count(mat)) return;
    std::string known;
    for (const auto& kv : s.site.materials) known += " " + kv.first;
    common::ThrowConfigError(c, n, "unknown material '" + mat + "'; known:" + known);
  };
  for (std::size_t i = 0; i < s.as_built.components.size(); ++i)
    check_material(s.as_built.components[i].material, abc.Child("components").Index(i).Child("material"),
                   ab["components"][i]["material"]);
  for (std::size_t i = 0; i < s.as_built.objects.size(); ++i)
    check_material(s.as_built.objects[i].material, abc.Child("objects").Index(i).Child("material"),
                   ab["objects"][i]["material"]);
  for (std::size_t i = 0; i < s.as_built.dynamic_obstacles.size(); ++i)
    check_material(s.as_built.dynamic_obstacles[i].material, abc.Child("dynamic_obstacles").Index(i).Child("material"),
                   ab["dynamic_obstacles"][i]["material"]);
}

// The node at root[k0][k1]...: an undefined node (no line) where a key is
// missing, where yaml-cpp's chained operator[] would throw.
YAML::Node NodeAt(const YAML::Node& root, std::initializer_list<const char*> keys) {
  YAML::Node n = root;   // a handle; reset() rebinds it and never changes the tree
  for (const char* k : keys) {
    if (!n.IsDefined() || !n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& map = n;
    const YAML::Node next = map[k];
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    n.reset(next);
  }
  return n;
}

// Item `i` of the list `key` under `parent`, or an undefined node when the file
// has none there: the loader adds a component of its own for each open door.
YAML::Node ListItemNode(const YAML::Node& parent, const char* key, std::size_t i) {
  const YAML::Node list = NodeAt(parent, {key});
  if (!list.IsDefined() || !list.IsSequence() || i >= list.size()) return YAML::Node(YAML::NodeType::Undefined);
  return list[i];
}

// The site's model bounds in (x, y), grown by `margin_m` on every side.
Eigen::AlignedBox2d SiteArea(const Scenario& s, double margin_m) {
  const Eigen::AlignedBox3d b = s.site.model.Bounds();
  const Eigen::Vector2d grow(margin_m, margin_m);
  return Eigen::AlignedBox2d(b.min().head<2>() - grow, b.max().head<2>() + grow);
}

// Throws unless (x, y) lies in `area`, naming it and the site.
void RequireInArea(double x_m, double y_m, const Eigen::AlignedBox2d& area, const Scenario& s,
                   const ConfigContext& ctx, const YAML::Node& node) {
  if (area.contains(Eigen::Vector2d(x_m, y_m))) return;
  common::ThrowConfigError(ctx, node,
                           "(" + common::NumberText(x_m) + ", " + common::NumberText(y_m) + ") lies outside x in [" +
                               common::NumberText(area.min().x()) + ", " + common::NumberText(area.max().x()) +
                               "] m, y in [" + common::NumberText(area.min().y()) + ", " +
                               common::NumberText(area.max().y()) + "] m (the site " + s.site.mesh_path + ")");
}

// As-built deviations are small next to the site, and what they add stands near
// it: an offset or an object as large as the site itself, or one more than the
// site's size away from it, is a typo (1e12 instead of 1e-2).
void CheckAsBuiltExtent(const YAML::Node& root, const ConfigContext& ctx, const Scenario& s) {
  const YAML::Node ab = NodeAt(root, {"as_built"});
  const ConfigContext abc = ctx.Child("as_built");
  const double site_m = s.site.model.Bounds().diagonal().norm();
  const Eigen::AlignedBox2d near_site = SiteArea(s, site_m);
  const auto too_large = [&](double size_m, const ConfigContext& c, const YAML::Node& n, const std::string& what) {
    if (size_m <= site_m) return;
    common::ThrowConfigError(c, n, what + " of " + common::NumberText(size_m) + " m is larger than the site itself (" +
                                       common::NumberText(site_m) + " m across its model " + s.site.mesh_path + ")");
  };
  for (std::size_t i = 0; i < s.as_built.components.size(); ++i)
    too_large(s.as_built.components[i].offset_m.norm(), abc.Child("components").Index(i).Child("offset_m"),
              NodeAt(ListItemNode(ab, "components", i), {"offset_m"}), "an offset");
  for (std::size_t i = 0; i < s.as_built.objects.size(); ++i) {
    const sim::StaticObject& o = s.as_built.objects[i];
    const ConfigContext c = abc.Child("objects").Index(i);
    const YAML::Node n = ListItemNode(ab, "objects", i);
    too_large(std::max({o.size_m.maxCoeff(), 2.0 * o.radius_m, o.length_m}), c, n, "an object");
    RequireInArea(o.position_m.x(), o.position_m.y(), near_site, s, c.Child("position_m"), NodeAt(n, {"position_m"}));
  }
  for (std::size_t i = 0; i < s.as_built.dynamic_obstacles.size(); ++i)
    for (std::size_t k = 0; k < s.as_built.dynamic_obstacles[i].path.size(); ++k) {
      const auto& wp = s.as_built.dynamic_obstacles[i].path[k];
      RequireInArea(wp.x_m, wp.y_m, near_site, s, abc.Child("dynamic_obstacles").Index(i).Child("path").Index(k),
                    ListItemNode(ListItemNode(ab, "dynamic_obstacles", i), "path", k));
    }
}

// Headings in any turn are wrapped into (-pi, pi]; beyond this magnitude a
// double's spacing exceeds 1e-9 rad (4e6 rad: 4.7e-10), so what the wrap gives
// is rounding noise, not the heading written (yaw_deg: 1e308).
constexpr double kMaxHeadingRad = 4.0e6;

// A pose's (x, y) over the site and its heading within kMaxHeadingRad; `node`
// is the pose's mapping (its yaw given as yaw_rad or yaw_deg).
void CheckPose(double x_m, double y_m, double yaw_rad, const YAML::Node& node, const ConfigContext& ctx,
               const Scenario& s) {
  RequireInArea(x_m, y_m, SiteArea(s, 0.0), s, ctx, node);
  if (std::abs(yaw_rad) <= kMaxHeadingRad) return;
  const bool in_deg = node && node.IsMap() && node["yaw_deg"];
  const char* key = in_deg ? "yaw_deg" : "yaw_rad";
  const YAML::Node yaw = node && node.IsMap() ? node[key] : node;
  const std::string text = yaw && yaw.IsScalar() ? yaw.Scalar() : common::NumberText(yaw_rad);   // as written
  common::ThrowConfigError(ctx.Child(key), yaw,
                           std::string(key) + " = " + text + ": beyond " + common::NumberText(kMaxHeadingRad) +
                               " rad a heading cannot be wrapped to within 1e-9 rad (double precision)");
}

// An arm posture within the URDF's joint limits.
void CheckArmPosture(const std::vector<double>& q_rad, const hal::HardwareInfo& info, const ConfigContext& ctx,
                     const YAML::Node& node) {
  for (std::size_t j = 0; j < q_rad.size() && j < static_cast<std::size_t>(hal::kNumArmJoints); ++j)
    if (!(q_rad[j] >= info.arm_position_lower_rad[j] && q_rad[j] <= info.arm_position_upper_rad[j]))
      common::ThrowConfigError(ctx, node,
                               "joint " + info.arm_joint_names[j] + " = " + common::NumberText(q_rad[j]) + " rad (" +
                                   common::NumberText(q_rad[j] * 180.0 / M_PI) + " deg) is outside its limits [" +
                                   common::NumberText(info.arm_position_lower_rad[j]) + ", " +
                                   common::NumberText(info.arm_position_upper_rad[j]) + "] rad (" +
                                   common::DefaultUrdfPath() + ")");
}

// The scripted driver's steps within the robot's limits: wheel speeds within the
// motor controller's (drives.yaml), arm targets within the joints' (waco.urdf),
// laser triggers at most one per physics step; the start posture and the MPC's
// base limits likewise; ground truth sampled at most once per physics step.
void CheckDriverLimits(const YAML::Node& root, const ConfigContext& ctx, const Scenario& s) {
  const common::RobotModel& robot = ShippedRobot();
  const hal::HardwareInfo info = sim::WacoHardwareInfo(robot, sim::LoadDriveParams(sim::DefaultDrivesPath()), s.sim);
  const common::BaseGeometry base = common::BaseGeometryFromModel(robot);
  const double physics_hz = 1.0 / s.sim.physics.timestep_s;
  const YAML::Node start = root["start"];
  CheckArmPosture(std::vector<double>(s.start.arm_q_rad.begin(), s.start.arm_q_rad.end()), info,
                  ctx.Child("start").Child("arm_q_rad"), start ? start : root);
  for (std::size_t i = 0; i < s.driver.size(); ++i) {
    const DriverStep& d = s.driver[i];
    const ConfigContext c = ctx.Child("driver").Index(i);
    const YAML::Node n = ListItemNode(root, "driver", i);
    double wheel_radps = 0.0;
    for (const double w : base.WheelVelocities(d.v_mps, d.omega_radps))
      wheel_radps = std::max(wheel_radps, std::abs(w));
    if (wheel_radps > info.wheel_velocity_limit_radps)
      common::ThrowConfigError(c, n,
                               "v_mps = " + common::NumberText(d.v_mps) + ", omega_radps = " +
                                   common::NumberText(d.omega_radps) + " turn a wheel at " +
                                   common::NumberText(wheel_radps) + " rad/s, above the limit " +
                                   common::NumberText(info.wheel_velocity_limit_radps) + " rad/s (at most " +
                                   common::NumberText(info.wheel_velocity_limit_radps * base.wheel_radius_m) +
                                   " m/s straight; " + sim::DefaultDrivesPath() + ")");
    if (d.action == DriverAction::kArm) CheckArmPosture(d.q_rad, info, c.Child("q_rad"), n);
    if ((d.action == DriverAction::kTouch || d.action == DriverAction::kLds) && d.trigger_hz > physics_hz)
      common::ThrowConfigError(c.Child("trigger_hz"), NodeAt(n, {"trigger_hz"}),
                               common::NumberText(d.trigger_hz) + " Hz is above the physics rate " +
                                   common::NumberText(physics_hz) + " Hz (1 / sim.physics.timestep_s)");
  }
  // The MPC's base limits within what the wheels can do.
  const double v_max_mps = info.wheel_velocity_limit_radps * base.wheel_radius_m;
  const double yaw_max_radps = 2.0 * v_max_mps / base.track_m;
  const YAML::Node limits = NodeAt(root, {"stack", "mpc", "limits"});
  const ConfigContext lc = ctx.Child("stack").Child("mpc").Child("limits");
  for (const auto& [key, value, limit] : {std::tuple<const char*, double, double>{
                                              "base_speed_max_mps", s.stack.mpc.limits.base_speed_max_mps, v_max_mps},
                                          {"base_yaw_rate_max_radps", s.stack.mpc.limits.base_yaw_rate_max_radps,
                                           yaw_max_radps}})
    if (value > limit)
      common::ThrowConfigError(lc.Child(key), NodeAt(limits, {key}),
                               common::NumberText(value) + " is above what the wheels allow, " +
                                   common::NumberText(limit) + " (" + sim::DefaultDrivesPath() +
                                   " wheels.max_velocity_radps with the URDF's wheel radius and track)");
  if (s.record.ground_truth_rate_hz > physics_hz)
    common::ThrowConfigError(ctx.Child("record").Child("ground_truth_rate_hz"),
                             NodeAt(root, {"record", "ground_truth_rate_hz"}),
                             common::NumberText(s.record.ground_truth_rate_hz) + " Hz is above the physics rate " +
                                 common::NumberText(physics_hz) + " Hz (1 / sim.physics.timestep_s)");
}

// Stations and their jobs must name reference points of the site.
void CheckStationLocations(const YAML::Node& root, const ConfigContext& ctx, const Scenario& s) {
  auto known = [&](const std::string& loc, const ConfigContext& cc, const YAML::Node& n) {
    if (s.site.reference_points.count(loc)) return;
    std::string names;
    for (const auto& kv : s.site.reference_points) names += " " + kv.first;
    common::ThrowConfigError(cc, n, "no reference point '" + loc + "' in " + s.site_file + "; known:" + names);
  };
  for (std::size_t i = 0; i < s.stations.size(); ++i) {
    const ConfigContext c = ctx.Child("stations").Index(i);
    known(s.stations[i].location, c.Child("location"), root["stations"][i]["location"]);
    for (std::size_t j = 0; j < s.stations[i].jobs.size(); ++j)
      if (!s.stations[i].jobs[j].location.empty())
        known(s.stations[i].jobs[j].location, c.Child("jobs").Index(j).Child("location"),
              root["stations"][i]["jobs"][j]["location"]);
  }
}

// Tasks at a site location take its component, point and lateral reference
// unless they give their own; every task must resolve on the model; the
// experiment's locations must exist.
void ResolveTasks(const YAML::Node& root, const ConfigContext& ctx, const std::optional<common::YamlSection>& task_file,
                  Scenario& s) {
  auto known_location = [&](const std::string& loc, const ConfigContext& cc, const YAML::Node& n) {
    task_interface::TaskSpec probe;
    probe.location = loc;
    const std::string error = ApplyLocationDefaults(s.site.reference_points, probe, false);
    if (!error.empty()) common::ThrowConfigError(cc, n, error + " (" + s.site_file + ")");
  };
  // The tasks' own nodes (inline or in the task file): whether a task gives its
  // own position_m, and where to point an error.
  const YAML::Node task_nodes = task_file ? task_file->node : root["tasks"];
  const ConfigContext task_ctx = task_file ? task_file->ctx : ctx.Child("tasks");
  for (std::size_t i = 0; i < s.mission.tasks.size(); ++i) {
    auto& t = s.mission.tasks[i];
    const ConfigContext c = task_ctx.Index(i);
    const YAML::Node n = task_nodes ? task_nodes[i] : YAML::Node();
    if (!t.location.empty()) {
      known_location(t.location, c.Child("location"), n ? n["location"] : n);
      ApplyLocationDefaults(s.site.reference_points, t, n && n["position_m"]);
    }
    const task_interface::Resolution res = MakeTaskInterface(s.stack_model).Resolve(t);
    if (!res.task) common::ThrowConfigError(c, n, res.reason);
  }
  for (std::size_t i = 0; i < s.mission.experiment.locations.size(); ++i)
    known_location(s.mission.experiment.locations[i], ctx.Child("experiment").Child("locations").Index(i),
                   root["experiment"]["locations"][i]);
}

}  // namespace

void StoreyBand::Validate() const {
  if (!(below_m >= 0.0 && below_m <= 10.0)) throw std::invalid_argument("below_m must be in [0, 10] m");
  if (!(above_m > 0.0 && above_m <= 10.0)) throw std::invalid_argument("above_m must be in (0, 10] m");
}

void HardwareEndpoints::Validate() const {
  for (const auto& [name, text] : {std::pair<const char*, const std::string*>{"lidar_udp", &lidar_udp},
                                   {"arm_state_udp", &arm_state_udp},
                                   {"arm_cmd_udp", &arm_cmd_udp}})
    (void)common::Endpoint::Parse(*text, name);
  if (!truth_tcp.empty()) (void)common::Endpoint::Parse(truth_tcp, "truth_tcp");
  for (const auto& [name, baud] : {std::pair<const char*, int>{"imu_baud", imu_baud},
                                   {"base_baud", base_baud},
                                   {"laser_baud", laser_baud}})
    if (baud != 9600 && baud != 19200 && baud != 38400 && baud != 57600 && baud != 115200 && baud != 230400 &&
        baud != 460800 && baud != 921600)
      throw std::invalid_argument(std::string(name) + " = " + std::to_string(baud) + ": not a serial baud rate");
  in_addr source{};
  if (!lidar_source.empty() && inet_pton(AF_INET, lidar_source.c_str(), &source) != 1)
    throw std::invalid_argument("lidar_source = '" + lidar_source + "': not an IPv4 address (\"\" accepts any sender)");
  for (const auto& [name, path] : {std::pair<const char*, const std::string*>{"imu_device", &imu_device},
                                   {"base_device", &base_device},
                                   {"laser_device", &laser_device}})
    if (path->empty()) throw std::invalid_argument(std::string(name) + " is empty");
}

Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = common::LoadYamlFile(path);
  const ConfigContext ctx{path, ""};
  if (root.IsMap())
    for (const auto& o : overrides) ApplyOverride(root, path, o);
  if (!root.IsMap()) common::ThrowConfigError(ctx, root, "a scenario file must be a mapping");
  Scenario s;
  s.file = path;
  s.overrides = overrides;
  const std::string site = ReadTopLevel(root, ctx, s);
  if (const YAML::Node stack = root["stack"]) ReadStack(stack, ctx.Child("stack"), path, s.stack);
  const std::optional<common::YamlSection> task_file = ReadTasks(root, ctx, path, s);
  LoadSiteOf(root, ctx, path, site, s);
  common::ValidateAt(s.sim, root["sim"], ctx.Child("sim"));
  ResolveStorey(root, ctx, s);
  CheckAsBuilt(root, ctx, s);
  CheckAsBuiltExtent(root, ctx, s);   // before the doors add their removals: only what the file gives
  ApplyDoors(root, ctx, s);
  CheckStationLocations(root, ctx, s);
  ResolveTasks(root, ctx, task_file, s);
  CheckDriverLimits(root, ctx, s);
  CheckPose(s.start.x_m, s.start.y_m, s.start.yaw_rad, NodeAt(root, {"start"}), ctx.Child("start"), s);
  for (std::size_t i = 0; i < s.mission.goals.size(); ++i)
    CheckPose(s.mission.goals[i].x_m, s.mission.goals[i].y_m, s.mission.goals[i].yaw_rad,
              ListItemNode(root, "goals", i),
              ctx.Child("goals").Index(i), s);
  // Headings in any turn (yaw_deg: 540) are kept in (-pi, pi].
  s.start.yaw_rad = common::WrapHeading(s.start.yaw_rad);
  for (NavigationGoal& g : s.mission.goals) g.yaw_rad = common::WrapHeading(g.yaw_rad);
  return s;
}

}  // namespace waco::runner
