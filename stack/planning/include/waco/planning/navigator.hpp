#pragma once
// Navigator: base navigation as the paper describes it (Sec. III-D.1). It owns
// the occupancy map, the planner and the current base trajectory:
//
//   SetGoal      plans from the current pose to the goal region and time-
//                parameterizes the path (the base reference for the MPC);
//   OnScan       inserts every Nth de-skewed sweep into the map (the update-
//                rate policy), clears the robot's own footprint in it, then
//                OnMapUpdated;
//   OnMapUpdated checks the rest of the trajectory (from the sample nearest the
//                current pose on) against the updated map and, when a sample
//                collides, re-plans from the current pose. When no path exists
//                the trajectory is dropped and the status says so (the
//                manager decides what to do); re-planning is retried on later
//                map updates at most every `blocked_retry_period_s`, since a
//                person in the way walks on. A path through an obstacle is
//                never kept.
//
// Pipelined map updates (`pipeline_map_updates`): the insertion of a sweep
// (the map's expensive part; with the sweep's de-skewing when OnScan is
// given a PointSource) runs on the process's background worker
// (concurrency::BackgroundWorker, shared with the estimator's ICP) while the caller
// goes on with its control cycle, and OnScan first completes the previous
// sweep's insertion and checks the trajectory against it: the check and a
// re-plan come one sweep (0.1 s) later, the result is the same on every
// machine (the join points are fixed in robot time, not by how fast the
// worker is). Every call that reads the map (SetGoal, OnMapUpdated, map())
// completes a pending insertion first. The navigator is still used from one
// thread; the worker touches only the map.
//
// Planning runs synchronously inside these calls (up to the planner's time
// limit; the first solution typically within tens of ms). The navigator does
// not command the base: a follower (PathFollower, or the MPC) tracks
// trajectory(), and restarts when trajectory_id() changes. A new trajectory
// starts at rest at the pose of the re-plan, so a moving base brakes into it.
// Obstacles are not predicted: while a cart rolls across the path, each sweep
// that shows it on the newest path triggers another re-plan, and its trace
// stays in the map for a while after it passed (docs/navigation.md).
//
// Frame: building; times on the robot clock.

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/planning/door_passage.hpp"
#include "waco/planning/occupancy_map.hpp"
#include "waco/planning/planner.hpp"
#include "waco/planning/trajectory.hpp"

namespace waco::planning {

struct NavigatorParams {
  OccupancyMapParams map;
  PlannerParams planner;
  int map_update_every_n_scans = 1;   // insert every Nth sweep (1: every sweep, 10 Hz; costs: docs/navigation.md)
  double sample_period_s = 0.05;      // sample spacing of the base trajectory (s)
  double blocked_retry_period_s = 1.0;   // re-planning retry period while kNoPath or kInvalidStart (s)
  // After each insertion, voxels inside the bare base at the current pose are
  // set free (OccupancyMap::ClearFootprint): the robot is standing there.
  bool clear_own_footprint = true;
  bool pipeline_map_updates = false;   // insert on the background worker, report at the next sweep (header comment)
  // A goal farther than this outside the map's known extent (m) is refused at
  // once (kInvalidGoal, no_path_reason says why) instead of being planned for.
  double max_goal_beyond_map_m = 20.0;
  template <class V>
  void VisitFields(V& v) {
    v("map", map);
    v("planner", planner);
    v("map_update_every_n_scans", map_update_every_n_scans);
    v("sample_period_s", sample_period_s);
    v("blocked_retry_period_s", blocked_retry_period_s);
    v("clear_own_footprint", clear_own_footprint);
    v("pipeline_map_updates", pipeline_map_updates);
    v("max_goal_beyond_map_m", max_goal_beyond_map_m);
  }
  void Validate() const;
};

enum class NavStatus {
  kIdle,           // no goal
  kFollowing,      // a valid trajectory to the goal
  kArrived,        // the pose and the rest of the trajectory are in the goal region
  kNoPath,         // the planner found none (walled in, or the time limit)
  kInvalidStart,   // the current pose collides in the map
  kInvalidGoal,    // no valid pose in the goal region
};
const char* ToString(NavStatus s);

struct NavUpdate {
  bool map_updated = false;
  ScanInsertStats scan;             // when map_updated
  int footprint_cleared = 0;        // voxels inside the bare base set free after the insertion
  long collision_index = -1;        // first colliding sample found, -1: none
  bool replanned = false;
  std::optional<PlanResult> plan;   // when the planner ran
  NavStatus status = NavStatus::kIdle;
};

class Navigator {
 public:
  // Seeds the map from `model` when given (not kept).
  Navigator(const NavigatorParams& params, const common::BuildingModel* model);
  ~Navigator();
  Navigator(const Navigator&) = delete;
  Navigator& operator=(const Navigator&) = delete;

  NavStatus SetGoal(const GoalRegion& goal, const Pose2& T_building_base, double t_s);
  void ClearGoal();

  NavUpdate OnScan(const common::Rigidd& T_building_lidar, const std::vector<Eigen::Vector3f>& points_lidar,
                   const Pose2& T_building_base, double t_s);
  // The same with the sweep's points made by `points_lidar` (de-skewing, a
  // self filter): called only for a sweep that is inserted, and pipelined on
  // the worker with the insertion, so it must own what it reads.
  using PointSource = std::function<std::vector<Eigen::Vector3f>()>;
  NavUpdate OnScan(const common::Rigidd& T_building_lidar, PointSource points_lidar, const Pose2& T_building_base,
                   double t_s);
  NavUpdate OnMapUpdated(const Pose2& T_building_base, double t_s);

  NavStatus status() const { return status_; }
  const BaseTrajectory& trajectory() const { return trajectory_; }
  std::uint64_t trajectory_id() const { return trajectory_id_; }
  const std::optional<GoalRegion>& goal() const { return goal_; }
  std::size_t progress_index() const { return progress_; }
  int replans() const { return replans_; }
  const std::optional<PlanResult>& last_plan() const { return last_plan_; }
  // After a kNoPath plan: the doors that explain it (door_passage.hpp); after
  // a goal refused as too far outside the map: by how much; else empty.
  const std::string& no_path_reason() const { return no_path_reason_; }
  OccupancyMap& map() {
    Join();
    return map_;
  }
  const OccupancyMap& map() const {
    Join();
    return map_;
  }
  const NavigatorParams& params() const { return params_; }

 private:
  PlanResult PlanFrom(const Pose2& start, double t_s);
  // Why the goal is out of reach before any planning (empty: it may be reached).
  std::string GoalBeyondMap(const Pose2& start) const;
  void UpdateProgress(const Pose2& pose);
  // The insertion of one sweep and the clearing of the base (what the worker runs).
  struct Inserted {
    ScanInsertStats scan;
    int footprint_cleared = 0;
  };
  Inserted Insert(const common::Rigidd& T_building_lidar, const std::vector<Eigen::Vector3f>& points_lidar,
                  const Pose2& T_building_base);
  // Completes a pending insertion (no-op without one); its stats wait in joined_.
  void Join() const;
  NavigatorParams params_;
  OccupancyMap map_;
  Planner planner_;
  std::optional<GoalRegion> goal_;
  BaseTrajectory trajectory_;
  std::uint64_t trajectory_id_ = 0;
  std::size_t progress_ = 0;
  std::size_t escape_end_ = 0;   // samples before it are the plan's escape (invalid with the margin)
  NavStatus status_ = NavStatus::kIdle;
  int replans_ = 0;
  int scans_seen_ = 0;
  double last_attempt_s_ = -1e300;
  std::optional<PlanResult> last_plan_;
  std::vector<Door> doors_;
  std::string no_path_reason_;
  mutable std::future<Inserted> pending_;
  mutable std::optional<Inserted> joined_;   // completed, not yet reported by OnScan
};

}  // namespace waco::planning
