#pragma once
// MissionTrace (private to the runner): what a mission run records from ground
// truth while it runs, for its results and report: the true base path per task
// and every new base plan (every kPathPeriodS), the base's clearance to the
// as-built world, the truth when each task ends (base pose, true tool error),
// the true base position behind each HAL result, pictures (a map snapshot of
// the first failures, the robot at each location, the dot patterns at the end)
// and progress lines.

#include <chrono>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "waco/manager/manager.hpp"
#include "waco/planning/obstacle_grid.hpp"
#include "waco/runner/renders.hpp"
#include "waco/runner/run.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

class MissionTrace {
 public:
  // All references must outlive the trace; `estimate` is the manager's own
  // source (map snapshots are drawn at the estimated pose).
  MissionTrace(const Scenario& scenario, const RunOptions& options, const TruthView& sim,
               const manager::Manager& manager, manager::EstimateSource estimate);
  // After every physics step.
  void Tick();
  // After the run: a picture of the dots at each location that has any.
  void RenderDotPatterns();
  // The overview and the robot at the end (Renders::EndPictures).
  void RenderEnd();
  // paths, plans, site, images, render_wall_time_s (and render_errors).
  void WriteTo(nlohmann::json& results) const;

  // Task i's ground truth when it ended ({t_s, base_pose[, ee_error_m,
  // ee_error_deg]}), null while it has not.
  const nlohmann::json& truth_at_end(std::size_t i) const { return tasks_[i].truth_at_end; }
  // The true base position when task i's latest HAL result appeared.
  const std::optional<Eigen::Vector3d>& hal_truth(std::size_t i) const { return tasks_[i].hal_truth; }
  double base_clearance_m() const { return base_clearance_m_; }
  // {t_s, task, base_xy_m} of the smallest base clearance (null before the first sample).
  const nlohmann::json& base_clearance_at() const { return base_clearance_at_; }

 private:
  struct TaskTruth {
    bool ended = false;
    nlohmann::json truth_at_end;
    std::optional<Eigen::Vector3d> hal_estimate, hal_truth;
  };
  void SamplePath();
  void RecordPlan(const std::string& label);
  void TaskEnded(const manager::ManagedTask& task, TaskTruth& truth);
  void SnapshotMap(const manager::ManagedTask& task);
  void RenderTask(const manager::ManagedTask& task, const sim::GroundTruth& g);
  void LogProgress(const manager::ManagedTask& task) const;

  const Scenario& s_;
  const RunOptions& opt_;
  const TruthView& sim_;
  const manager::Manager& mgr_;
  manager::EstimateSource estimate_;
  planning::FootprintParams bare_footprint_;   // no margin: what the robot must not touch
  std::chrono::steady_clock::time_point wall0_;
  std::vector<TaskTruth> tasks_;
  std::size_t ended_ = 0;
  double next_path_t_ = 0.0;
  std::string path_label_;
  nlohmann::json paths_ = nlohmann::json::array(), plans_ = nlohmann::json::array();
  std::uint64_t plan_id_ = 0;
  double base_clearance_m_ = 1e9;
  nlohmann::json base_clearance_at_ = nullptr;
  Renders renders_;
  nlohmann::json images_ = nlohmann::json::array();
  std::set<std::string> rendered_locations_;
  int map_snapshots_ = 0;
};

}  // namespace waco::runner
