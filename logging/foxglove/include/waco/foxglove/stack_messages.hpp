#pragma once
// The stack's outputs as messages of a run's log (docs/logs.md, "The stack's
// topics"): pure encoders from the stack's own types to JSON text (message
// encoding "json") and the JSON Schema of each (schema encoding "jsonschema").
//
//   waco.Estimate      the estimator's base estimate: pose, velocities, the full
//                      6x6 covariance ([position, rotation], m^2, rad^2, row
//                      major) and its health
//   waco.IcpResult     one sweep's ICP as the estimator handled it: status,
//                      iterations, points, inliers, rms residual, the pose and
//                      its correction of the prediction, whether it was fused
//   waco.HalResult     one fine localization (HAL) at a station
//   waco.TaskEvent     a task changed state (or the manager logged an event)
//   foxglove.Log       the same events, readable in Foxglove's Log panel
//   foxglove.SceneUpdate   the navigation map's obstacle cells (cubes)
//   foxglove.PosesInFrame  base plans and the MPC's planned trajectory
//
// Frames: poses are in "map" (the building frame, frames.hpp); SI units,
// robot-clock seconds (t_s; Foxglove's `timestamp` is the same time). Doubles
// that are not finite follow json_schema.hpp. Pure functions: any thread.

#include <cstdint>
#include <string>
#include <vector>

#include "waco/estimation/estimator_node.hpp"
#include "waco/fine_localization/hal.hpp"
#include "waco/foxglove/json_schema.hpp"
#include "waco/planning/motion.hpp"
#include "waco/planning/obstacle_grid.hpp"

namespace waco::foxglove {

// --- the estimate ------------------------------------------------------------
std::string EncodeEstimate(const estimation::BaseEstimate& e);
std::string EstimateSchema();

// --- ICP ---------------------------------------------------------------------
std::string EncodeIcpResult(const estimation::IcpReport& r);
std::string IcpResultSchema();

// --- HAL ---------------------------------------------------------------------
// `task`: the task (or station) it was run for; `t_s`: when its result appeared.
std::string EncodeHalResult(double t_s, const std::string& task, const fine_localization::HalResult& h);
std::string HalResultSchema();

// --- tasks and manager events ------------------------------------------------
struct TaskEvent {
  double t_s = 0.0;
  std::string task;      // id; empty for a manager event without a task
  std::string type;      // navigate | reach | mark; empty for a manager event
  std::string status;    // pending | active | done | failed | skipped; "event" for a manager event
  std::string reason;    // why it failed or was skipped; the event's text
  std::string location, group;
};
std::string EncodeTaskEvent(const TaskEvent& e);
std::string TaskEventSchema();

// foxglove.Log levels (Foxglove's LogLevel values).
enum class LogLevel : int { kUnknown = 0, kDebug = 1, kInfo = 2, kWarning = 3, kError = 4, kFatal = 5 };
// `name`: who logged it (e.g. "manager", "estimator").
std::string EncodeLog(double t_s, LogLevel level, const std::string& name, const std::string& message);
std::string LogSchema();
// A task event as a log line: failed tasks are warnings, the rest info.
std::string EncodeTaskEventLog(const TaskEvent& e);

// --- the navigation map ------------------------------------------------------
// How the obstacle grid is drawn: each row's runs of obstacle cells become one
// cube each (a wall is a few cubes, not hundreds), this tall, standing on z = 0.
struct MapSceneParams {
  double cell_height_m = 0.10;   // m; a flat layer: the planner's grid has no height
  double rgba[4] = {0.85, 0.15, 0.15, 0.8};
  void Validate() const;
};
// A foxglove.SceneUpdate replacing the entity "occupancy" (frame "map"). Also
// returns the number of cubes through `cubes` when given.
std::string EncodeObstacleGrid(double t_s, const planning::ObstacleGrid& grid, const MapSceneParams& params,
                               std::size_t* cubes = nullptr);

// --- plans -------------------------------------------------------------------
// A foxglove.PosesInFrame (frame "map") of planar poses (x, y, yaw at z = z_m);
// full poses: EncodePosesInFrame (frames.hpp).
std::string EncodePlanarPath(double t_s, const std::vector<planning::Pose2>& poses, double z_m = 0.0);

}  // namespace waco::foxglove
