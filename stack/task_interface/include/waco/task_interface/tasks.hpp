#pragma once
// Building tasks (paper Sec. III, the building task interface): a task lives in
// the building model. It names a component (a wall), a position on that
// component's face, a pattern (the paper's 3x3 grid at 50 mm), the tool and the
// task type; the interface turns it into end-effector poses in the building
// frame, validates it and keeps its status.
//
// Task file (YAML):
//
//   tasks:
//     - id: B_grid
//       type: mark                 # mark | drill | reach
//       component: wall_B          # the surface the task is on
//       position_m: [12.5, 16.0, 1.0]   # a point on (or within 5 cm of) its face
//       lateral_reference: wall_east    # optional: the wall HAL measures along the face
//       pattern: {rows: 3, cols: 3, spacing_m: 0.05}
//       tool: marker               # marker | drill
//
// Resolution: the face is the component's triangle nearest to position_m; the
// point is projected onto it; the pattern's columns run horizontally along the
// face, its rows vertically, centred on the point. Each dot gets a tool pose:
// tool axis (z) into the surface, the sensor head's roll from HeadOrientation
// (one beam along the face toward the lateral reference, one down).
//
// Rejected with a reason (never thrown inside a run): an unknown component; a
// point farther than `max_face_distance_m` from the component; a face that is
// not vertical enough for the wall tools; a dot off the face (outside the
// component's triangle set); a dot hidden behind another component (an obstacle
// between the tool's approach pose and the dot); a dot the robot cannot reach
// from any base pose (the caller's reach check) or whose base pose would be
// inside an obstacle (the caller's pose check).
//
// Frames: building (z up, metres); the tool frame is the model's `ee`.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"
#include "waco/common/ray_caster.hpp"
#include "waco/fine_localization/hal_poses.hpp"

namespace waco::task_interface {

struct PatternSpec {
  int rows = 1;
  int cols = 1;
  double spacing_m = 0.05;
  template <class V>
  void VisitFields(V& v) {
    v("rows", rows);
    v("cols", cols);
    v("spacing_m", spacing_m);
  }
  void Validate() const;
};

struct TaskSpec {
  std::string id;
  std::string type = "mark";        // mark | drill | reach
  std::string component;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  std::string lateral_reference;    // optional component name
  PatternSpec pattern;
  std::string tool = "marker";      // marker | drill
  bool hal = true;                  // refine the base pose by HAL before the task
  // Labels for the report: the site location the task is at (a reference point
  // name, whose component, point and lateral reference are the defaults) and a
  // group (summaries are per group and location).
  std::string location;
  std::string group;
  template <class V>
  void VisitFields(V& v) {
    v("id", id);
    v("location", location);
    v("group", group);
    v("type", type);
    v("component", component);
    v("position_m", position_m);
    v("lateral_reference", lateral_reference);
    v("pattern", pattern);
    v("tool", tool);
    v("hal", hal);
  }
  void Validate() const;
};

// Reads `tasks:` of a task file; throws common::ConfigError naming file, line,
// field and value for malformed entries (unknown keys, bad types, duplicate ids).
std::vector<TaskSpec> LoadTaskFile(const std::string& path);
// The same from a YAML sequence (a scenario's `tasks:`).
std::vector<TaskSpec> LoadTaskList(const YAML::Node& node, const common::ConfigContext& ctx);

struct TaskInterfaceParams {
  double max_face_distance_m = 0.05;   // position_m this close to the component's face
  double max_face_tilt_rad = 0.35;     // the face's normal within this of horizontal (wall tools)
  double approach_clearance_m = 0.30;  // the line from this far in front of a dot to the dot must be free
  double face_probe_m = 0.01;          // a dot is on the face if a ray from this far in front hits the component
  template <class V>
  void VisitFields(V& v) {
    v("max_face_distance_m", max_face_distance_m);
    v("max_face_tilt_rad", max_face_tilt_rad);
    v("approach_clearance_m", approach_clearance_m);
    v("face_probe_m", face_probe_m);
  }
  void Validate() const;
};

struct Dot {
  std::string id;                   // task id / row col
  Eigen::Vector3d p_building_m = Eigen::Vector3d::Zero();   // on the face
  common::Rigidd T_building_tool;   // tool tip at the dot, z into the surface
};

struct ResolvedTask {
  TaskSpec spec;
  fine_localization::TaskGeometry geometry;   // the centre point, outward normal, lateral direction
  std::vector<Dot> dots;
};

struct Resolution {
  std::optional<ResolvedTask> task;
  std::string reason;               // why it was rejected (empty when resolved)
};

// Optional checks the interface cannot make alone: whether the arm can reach a
// tool pose from some base pose (the manager's rest-state solve) and whether
// that base pose is free. Return an empty string when fine, else the reason.
using ToolPoseCheck = std::function<std::string(const common::Rigidd& T_building_tool)>;

class TaskInterface {
 public:
  // R_flange_lds: the sensor beams in the flange frame (the tool's roll).
  TaskInterface(const common::BuildingModel& model, const std::array<Eigen::Matrix3d, 3>& R_flange_lds,
                const TaskInterfaceParams& params = {});
  ~TaskInterface();

  Resolution Resolve(const TaskSpec& spec, const ToolPoseCheck& reach = {}) const;

 private:
  const common::BuildingModel& model_;
  std::array<Eigen::Matrix3d, 3> R_flange_lds_;
  TaskInterfaceParams params_;
  std::unique_ptr<common::RayCaster> caster_;
};

// Task status with its allowed transitions: pending -> active -> done | failed;
// pending | active -> skipped. Anything else throws std::logic_error.
enum class TaskState { kPending, kActive, kDone, kFailed, kSkipped };
const char* ToString(TaskState s);
bool CanTransition(TaskState from, TaskState to);

}  // namespace waco::task_interface
