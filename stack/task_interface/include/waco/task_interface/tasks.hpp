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
//       type: mark                 # mark | reach
//       component: wall_B          # the surface the task is on
//       position_m: [12.5, 16.0, 1.0]   # a point on (or within 5 cm of) its face
//       lateral_reference: wall_east    # optional: the wall HAL measures along the face
//       pattern: {rows: 3, cols: 3, spacing_m: 0.05}
//       tool: marker               # marker (the only tool)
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

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"
#include "waco/common/ray_caster.hpp"
#include "waco/fine_localization/hal_poses.hpp"

namespace waco::task_interface {

struct PatternSpec {
  int rows = 1;              // dot rows, 1..50 (vertical, row 0 on top)
  int cols = 1;              // dot columns, 1..50 (along the face, toward the lateral reference)
  double spacing_m = 0.05;   // m; between neighbouring dots, (0, 1]
  template <class V>
  void VisitFields(V& v) {
    v("rows", rows);
    v("cols", cols);
    v("spacing_m", spacing_m);
  }
  void Validate() const;
};

// What the manager does at the task point: mark the pattern's dots, or bring
// the tool to its pre-pose in front of the point and hold it.
enum class TaskType { kMark, kReach };
constexpr std::array<std::pair<TaskType, const char*>, 2> EnumValues(TaskType) {
  return {{{TaskType::kMark, "mark"}, {TaskType::kReach, "reach"}}};
}
// The tool on the arm; the marker is the only one.
enum class Tool { kMarker };
constexpr std::array<std::pair<Tool, const char*>, 1> EnumValues(Tool) { return {{{Tool::kMarker, "marker"}}}; }
// The spellings above (common/config.hpp reads the YAML fields with them).
inline const char* ToString(TaskType t) { return common::EnumName(t); }
inline const char* ToString(Tool t) { return common::EnumName(t); }
// Throw std::invalid_argument naming the value and the allowed names.
inline TaskType ParseTaskType(const std::string& name) { return common::ParseEnum<TaskType>(name, "task type"); }
inline Tool ParseTool(const std::string& name) { return common::ParseEnum<Tool>(name, "tool"); }

struct TaskSpec {
  std::string id;                     // unique within a task list
  TaskType type = TaskType::kMark;
  std::string component;              // the building component the task is on
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();   // m, building frame; on (or near) the component's face
  std::string lateral_reference;      // optional component HAL measures along the face; orients the columns
  PatternSpec pattern;
  Tool tool = Tool::kMarker;
  bool hal = true;                    // refine the base pose by HAL before the task
  std::string location;               // optional site reference point (its component, point and reference are
                                      // the defaults); the report's location label
  std::string group;                  // report label: summaries are per group and location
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
  void Validate() const;   // id and position; type and tool are checked when parsed
};

// Reads `tasks:` of a task file; throws common::ConfigError naming file, line,
// field and value for malformed entries (unknown keys, bad types, an unknown
// type or tool, duplicate ids).
std::vector<TaskSpec> LoadTaskFile(const std::string& path);
// The same from a YAML sequence (a scenario's `tasks:`).
std::vector<TaskSpec> LoadTaskList(const YAML::Node& node, const common::ConfigContext& ctx);

struct TaskInterfaceParams {
  double max_face_distance_m = 0.05;   // m; position_m this close to the component's face
  double max_face_tilt_rad = 0.35;     // rad; the face's normal within this of horizontal (wall tools)
  double approach_clearance_m = 0.30;  // m; the line from this far in front of a dot to the dot must be free
  double face_probe_m = 0.01;          // m; a dot is on the face if a ray from this far in front hits the component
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
  // Why the dot cannot be placed (off the face, hidden behind another
  // component, the caller's check); empty when it can. n: the face's outward normal.
  std::string CheckDot(const Dot& d, const std::string& component_name, int component, const Eigen::Vector3d& n,
                       const ToolPoseCheck& reach) const;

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
// Done, failed or skipped: the task has ended and leaves that state no more.
bool IsFinal(TaskState s);

}  // namespace waco::task_interface
