#pragma once
// Mission results (private to the runner): what a mission run writes into
// results.json from the manager's records, the simulator's ground truth and the
// run's trace (see docs/logs.md and docs/tasks_and_manager.md for the fields).

#include <string>

#include <nlohmann/json.hpp>

#include "mission_trace.hpp"
#include "motion_metrics.hpp"
#include "waco/manager/manager.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

// What the task list came to.
struct TaskTally {
  int goals = 0, goals_reached = 0;   // navigate tasks, and those done
  int failed = 0;                     // tasks that failed
  int dots_missing = 0;               // commanded dots with no dot on the wall
  nlohmann::json last_reach;          // truth at the end of the last reach task with a tool goal (null: none)
};

// task_status, tasks (every mark with its dot), stray_dots, tasks_rejected and
// the per-location summaries.
TaskTally WriteTaskResults(const Scenario& scenario, const manager::Manager& manager, const TruthView& sim,
                           const MissionTrace& trace, const nlohmann::json& rejected, nlohmann::json& results);

// navigation, mpc (motion metrics included), limits, events, contacts, sim_time_s,
// mujoco_warnings, manager_mode.
void WriteMotionResults(const manager::Manager& manager, const TruthView& sim, const MissionTrace& trace,
                        const GroundTruthRecorder& ground_truth, const MotionMetrics& motion, const TaskTally& tally,
                        nlohmann::json& results);

// The run's overall status: `run_status` when the run ended abnormally, else
// collision, incomplete, tasks_failed, dots_missing or ok, first match first.
std::string MissionStatus(const std::string& run_status, const TruthView& sim, const manager::Manager& manager,
                          const TaskTally& tally, const nlohmann::json& rejected);

}  // namespace waco::runner
