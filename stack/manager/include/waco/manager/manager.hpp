#pragma once
// Manager: Waco's high-level state machine (paper Sec. III): it takes tasks one
// after the other and switches the mode by where the tool is relative to the
// target, as the paper does:
//
//   kPlanning     the navigator plans from the estimate to the task's approach
//                 pose (the MPC's rest state for the tool's pre-pose);
//   kNavigating   far away: the navigator's base trajectory is the MPC's base
//                 plan (alpha = 0, arm in the default posture);
//   kApproaching  close (the tool within `ee_tracking_switch_distance_m` of its
//                 target, or the plan about to end): the MPC tracks the
//                 end-effector pre-pose (alpha -> 1), base and arm together;
//   kHolding      a reach task holds the reached pose for `reach_hold_s`;
//   kStation      base stopped: HAL, final positioning from the HAL-corrected
//                 pose by IK in joint-position mode, the task (marking dots),
//                 retract and stow (StationExecutor);
//   then the next task.
//
// Failures never hang: no path (for longer than `no_path_timeout_s`), HAL
// refused, a target out of reach, the estimator lost (no estimate, or its
// position sigma above `estimator_max_sigma_m`), a phase over its time limit:
// the robot stops safely (wheels at rest, arm holding its position) and the
// task is failed with the reason; the manager goes on with the next task.
// Operator commands (Pause, Resume, Skip, Abort) work in every mode.
//
// Stops that end the mission (mission_stop(): docs/faults.md): a device that
// is stale, faulty or emergency-stopped (device_lost), an arm joint that stops
// following its reference in the torque loop (arm_fault: the joint tracking
// watch), the operator's emergency stop (estop) and a stop signal to the
// process (interrupted). Each stops the base and holds the arm in the cycle it
// happens, ends the active task (failed; skipped for estop and interrupted)
// and skips the rest; the manager then only holds. Every safe stop, and every
// hold while there is no path, is recorded (stops()).
//
// The manager sees the robot only through hal::RobotInterface (two clients of
// one hal::Multiplexer: its own for arm states and LiDAR sweeps, and one for the
// station work), and the estimator through an estimate callback.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/control/joint_tracking_watch.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/estimation/estimator_node.hpp"
#include "waco/hal_iface/robot_interface.hpp"
#include "waco/manager/station_executor.hpp"
#include "waco/manager/whole_body_motion.hpp"
#include "waco/mpc/params.hpp"
#include "waco/planning/navigator.hpp"
#include "waco/task_interface/tasks.hpp"

namespace waco::manager {

struct ManagerParams {
  WholeBodyMotionParams motion;   // the MPC + controller loop and the reach schedule
  StationParams station;          // the work at a standstill: HAL, marking, stow
  // The navigator, here with pipelined map updates (the insertion runs on the
  // second core; re-plans come one sweep later) and a 0.10 m footprint margin.
  planning::NavigatorParams navigation = [] {
    planning::NavigatorParams n;
    n.pipeline_map_updates = true;
    n.planner.footprint.margin_m = 0.10;
    return n;
  }();
  bool seed_map_from_model = true;              // false: the navigator maps from scratch (HAL still uses the model)
  double pre_pose_standoff_m = 0.10;            // m; the MPC's tool target (pre-pose): this far off the wall
                                                //    at the task point
  double rest_base_distance_m = 0.9;            // m; the rest-state solve's first guess of the base-wall distance
  double final_straight_m = 0.6;                // m; the last stretch to the rest pose: straight, along its heading
  double rest_pose_margin_m = 0.05;             // m; footprint margin of the rest pose and the final straight
  double ee_tracking_switch_distance_m = 1.5;   // m; the tool this close to its pre-pose (straight line) ...
  double approach_max_plan_left_s = 10.0;       // s; ... with at most this much base plan left: end-effector tracking
  double goal_position_tolerance_m = 0.05;      // m; navigator goal region around the approach pose
  double goal_yaw_tolerance_rad = 0.05;         // rad; ... and in yaw
  double no_path_timeout_s = 10.0;              // s; no path for longer: the task fails
  double navigate_timeout_s = 180.0;            // s; navigation, from the task's start; also caps the approach's clock
  // s; the approach's limit, from the later of the switch and the end of the base
  // plan it follows (that end at most navigate_timeout_s after the switch).
  double approach_timeout_s = 40.0;
  double approach_timeout_handover_m = 0.02;    // m; a mark approach timing out this close to its pre-pose
                                                //    goes on to the station
  double station_timeout_s = 400.0;             // s; station work (HAL, dots, stow)
  double estimator_max_sigma_m = 0.10;          // m; largest position sigma of a usable estimate
  double estimator_startup_s = 15.0;            // s; wait this long for the first good estimate
  double estimator_grace_s = 3.0;               // s; a bad estimate for longer: lost
  double reach_hold_s = 1.0;                    // s; a reach task holds the pose this long before it is done
  double cycle_s = 0.01;                        // s; the manager / MPC / controller period
  double stop_settle_s = 1.0;                   // s; after a stop, before the next task
  double self_filter_radius_m = 0.15;           // m; LiDAR returns this close to the arm's links are dropped (0: off)
  // An arm joint not following the torque loop's reference: arm_fault (driving, approaching, holding).
  control::JointTrackingWatchParams tracking_watch;
  template <class V>
  void VisitFields(V& v) {
    v("motion", motion);
    v("station", station);
    v("navigation", navigation);
    v("seed_map_from_model", seed_map_from_model);
    v("pre_pose_standoff_m", pre_pose_standoff_m);
    v("rest_base_distance_m", rest_base_distance_m);
    v("final_straight_m", final_straight_m);
    v("rest_pose_margin_m", rest_pose_margin_m);
    v("ee_tracking_switch_distance_m", ee_tracking_switch_distance_m);
    v("approach_max_plan_left_s", approach_max_plan_left_s);
    v("goal_position_tolerance_m", goal_position_tolerance_m);
    v("goal_yaw_tolerance_rad", goal_yaw_tolerance_rad);
    v("no_path_timeout_s", no_path_timeout_s);
    v("navigate_timeout_s", navigate_timeout_s);
    v("approach_timeout_s", approach_timeout_s);
    v("approach_timeout_handover_m", approach_timeout_handover_m);
    v("station_timeout_s", station_timeout_s);
    v("estimator_max_sigma_m", estimator_max_sigma_m);
    v("estimator_startup_s", estimator_startup_s);
    v("estimator_grace_s", estimator_grace_s);
    v("reach_hold_s", reach_hold_s);
    v("cycle_s", cycle_s);
    v("stop_settle_s", stop_settle_s);
    v("self_filter_radius_m", self_filter_radius_m);
    v("tracking_watch", tracking_watch);
  }
  void Validate() const;
};

// The arm as the LiDAR sees it: segments between its joint frames (lidar
// frame); returns within `radius_m` of them are the robot itself and are
// dropped before the map update, or the arm in front of the mast would leave
// obstacles inside the footprint.
struct ArmSkeleton {
  std::vector<Eigen::Vector3f> joints;   // arm base, joint frames, tool; empty: no filter
  float radius_m = 0.f;
  void RemoveHits(std::vector<Eigen::Vector3f>* pts_lidar) const;
};

enum class TaskType { kNavigate, kReach, kMark };
const char* ToString(TaskType t);
using TaskStatus = task_interface::TaskState;

struct ManagedTask {
  std::string id;
  TaskType type = TaskType::kMark;
  planning::Pose2 base_goal;                      // kNavigate: where the base goes
  // kNavigate: the goal region around base_goal (default: the manager's
  // goal_position_tolerance_m / goal_yaw_tolerance_rad). A loose one is for
  // "somewhere around there" goals, such as the experiment's random starts.
  std::optional<double> goal_position_tolerance_m, goal_yaw_tolerance_rad;
  fine_localization::TaskGeometry geometry;       // kReach, kMark: the wall point, normal, lateral direction
  std::vector<MarkJob> dots;                      // kMark: the dots (building frame, on the wall's face)
  bool hal = true;                                // kMark: refine the base pose by HAL first
  // Filled in by the manager.
  TaskStatus status = TaskStatus::kPending;
  std::string reason;                             // why it failed or was skipped
  double t_start_s = -1.0, t_end_s = -1.0;
  std::string location, group;                   // labels for the report
  std::optional<common::Rigidd> T_building_tool_goal;    // the approach's tool target (reach, mark)
  double reach_error_m = -1.0, reach_error_rad = -1.0;   // estimate-based, at the end of the approach
  std::optional<fine_localization::HalResult> hal_result;
  std::vector<MarkRecord> marks;
};

enum class Mode { kIdle, kPlanning, kNavigating, kApproaching, kHolding, kStation, kStopped, kPaused, kDone };
const char* ToString(Mode m);

using EstimateSource = std::function<std::optional<estimation::BaseEstimate>(double t_s)>;

// A safe stop (the robot stopped, the arm held) and why.
struct StopRecord {
  double t_s = 0.0;
  std::string reason;
};

// A stop that ended the mission: its status (device_lost, arm_fault, estop,
// interrupted), why, and when (robot clock).
struct MissionStop {
  std::string status;
  std::string reason;
  double t_s = -1.0;
};

struct ManagerStats {
  std::vector<double> planning_ms;   // per planner call
  int replans = 0;
  int map_updates = 0;
  std::vector<double> map_update_ms;
};

class Manager {
 public:
  Manager(hal::RobotInterface& robot, hal::RobotInterface& station_robot, const common::RobotModel& model,
          const common::BuildingModel* as_planned, const mpc::MpcParams& mpc,
          const control::WholeBodyControllerParams& control, const ManagerParams& params, EstimateSource estimate);
  ~Manager();

  // Appends a task; it runs after those before it. Tasks may be added at any
  // time (an operator's submit_task): one added after all were handled (or
  // after an abort) starts at the next Tick. A navigation goal's heading may be
  // given in any turn (it is wrapped to (-pi, pi]); a NaN or infinite base_goal
  // throws std::invalid_argument naming the task.
  void AddTask(ManagedTask task);
  // The sensor head's extrinsic calibration (a self-calibration's result) for
  // HAL and marking; without one the head's nominal extrinsics from the URDF.
  void SetHeadCalibration(std::optional<fine_localization::HeadCalibration> calibration) {
    head_calibration_ = std::move(calibration);
  }
  // One cycle at robot time t_s (call every `cycle_s`).
  void Tick(double t_s);

  // Operator commands.
  void Pause(double t_s);
  void Resume(double t_s);
  void Skip(double t_s, const std::string& why = "skipped by the operator");
  void Abort(double t_s, const std::string& why = "aborted by the operator");
  // The operator's emergency stop: base stopped and arm held in this call, the
  // active and pending tasks skipped, the mission ended (status estop). Latched:
  // resume and new tasks do not restart it.
  void EmergencyStop(double t_s, const std::string& why = "emergency stop by the operator");
  // The process was asked to stop (SIGTERM, SIGINT): as EmergencyStop, status interrupted.
  void Interrupt(double t_s, const std::string& why = "interrupted: the process was asked to stop");

  Mode mode() const { return mode_; }
  bool Done() const { return mode_ == Mode::kDone; }
  const std::vector<ManagedTask>& tasks() const { return tasks_; }
  int current_task() const { return current_; }
  struct Event {
    double t_s;
    std::string what;
  };
  const std::vector<Event>& events() const { return events_; }
  const ManagerStats& stats() const { return stats_; }
  const WholeBodyMotion& motion() const { return *motion_; }
  const planning::Navigator& navigator() const { return *navigator_; }
  // The newest arm joint state the manager read (its view of the arm; none before the first).
  const std::optional<hal::ArmJointState>& arm_state() const { return arm_; }
  // Why the mission ended early because a device failed ("lidar stale: ..."),
  // empty otherwise (docs/hal_iface.md, device-health policy).
  const std::string& device_stop() const { return device_stop_; }
  double device_stop_t_s() const { return device_stop_t_s_; }   // when (robot clock); -1: none
  // The stop that ended the mission, if one did (see the file comment).
  const std::optional<MissionStop>& mission_stop() const { return mission_stop_; }
  // Every safe stop, in order, and every hold while there is no path (its first tick).
  const std::vector<StopRecord>& stops() const { return stops_; }
  // The largest joint tracking error the watch saw (rad; the torque loop's reference minus the measurement).
  double tracking_error_max_rad() const { return tracking_watch_.max_error_seen_rad(); }
  double torque_error_max_Nm() const { return tracking_watch_.max_torque_error_seen_Nm(); }   // commanded - measured

 private:
  // The device-health policy: a stale, faulty or emergency-stopped IMU, base,
  // LiDAR or arm stops the base, holds the arm, fails the active task and ends
  // the mission with the device and its state as the reason. True when it did.
  bool CheckDevices(double t);
  // Ends the mission (the first call only): records the stop, ends the active
  // task as `active_becomes` with the reason, skips the rest, holds.
  void EndMission(double t, const std::string& status, const std::string& reason, TaskStatus active_becomes);
  // After a motion step, with the torque command the arm applied while this
  // cycle's reading was taken: false when the arm faulted (the mission ended).
  bool WatchTracking(double t, const std::optional<hal::ArmVector>& torque_in_effect);
  void StartTask(double t);
  // A reach or mark task's tool pre-pose, the MPC's rest state for it, the rest
  // and approach poses; false (the task failed) when out of reach or blocked.
  bool PlanRestPose(double t, ManagedTask& task);
  bool FinalStraightFree(double t);   // the approach pose -> rest pose drive; else fails the task
  // The mode handlers of Tick. WatchEstimate: false when this tick is over (a
  // hold while the estimate is bad, or the task failed). TickPlanning: true
  // when a plan is being followed (then TickNavigating runs in the same tick).
  bool WatchEstimate(double t);
  bool TickPlanning(double t, const estimation::BaseEstimate& est);
  void TickNavigating(double t, const estimation::BaseEstimate& est);
  bool CheckGoalReached(double t, const estimation::BaseEstimate& est, double plan_end_s);   // navigate tasks
  void MaybeStartApproach(double t, const estimation::BaseEstimate& est, double plan_end_s); // reach, mark tasks
  void TickApproaching(double t, const estimation::BaseEstimate& est);
  void EnterStation(double t, const estimation::BaseEstimate& est);
  void TickHolding(double t, const estimation::BaseEstimate& est);
  void TickStation(double t);
  bool WriteMotionOrFail(double t, const estimation::BaseEstimate& est);   // false: motion failed, task failed
  void FinishTask(double t, TaskStatus status, const std::string& reason);
  void SafeStop(double t, const std::string& why);
  void EnterPlanning(double t);
  planning::GoalRegion GoalFor(const ManagedTask& task) const;   // around approach_pose_
  void ReadRobot(double t);
  bool EstimateOk(double t, estimation::BaseEstimate* out, std::string* why) const;
  void Log(double t, const std::string& what) { events_.push_back({t, what}); }
  std::vector<mpc::BasePlanSample> PlanFromTrajectory() const;
  // The arm's skeleton now, for dropping its own returns from a sweep.
  ArmSkeleton ArmSkeletonInLidar() const;
  void WriteMotion(double t, const estimation::BaseEstimate& est);
  void WriteHold();

  std::string device_stop_;
  double device_stop_t_s_ = -1.0;
  std::optional<MissionStop> mission_stop_;
  std::vector<StopRecord> stops_;
  control::JointTrackingWatch tracking_watch_;
  std::optional<hal::ArmVector> last_torque_cmd_;   // the last torque-mode arm command written
  hal::RobotInterface& robot_;
  hal::RobotInterface& station_robot_;
  const common::RobotModel& model_;
  const common::BuildingModel* as_planned_;
  ManagerParams params_;
  EstimateSource estimate_;
  std::unique_ptr<WholeBodyMotion> motion_;
  std::unique_ptr<planning::Navigator> navigator_;
  std::unique_ptr<StationExecutor> station_;
  std::optional<fine_localization::HeadCalibration> head_calibration_;
  control::WholeBodyController hold_controller_;
  common::KinematicChain chain_ee_;
  common::Rigidd T_base_armbase_;
  common::Rigidd T_base_lidar_;
  std::array<Eigen::Matrix3d, 3> R_flange_lds_;

  std::vector<ManagedTask> tasks_;
  int current_ = -1;
  Mode mode_ = Mode::kIdle;
  Mode paused_from_ = Mode::kIdle;
  double t_mode_ = 0.0;
  double approach_plan_end_s_ = -1e300;   // the approach's base plan ends here (plan clock; + plan_delay_s())
  double t_no_path_ = -1.0;
  double t_estimate_bad_ = -1.0;
  bool had_good_estimate_ = false;
  std::uint64_t trajectory_id_ = 0;
  mpc::Pose ee_goal_;
  planning::Pose2 approach_pose_;            // the navigator's goal
  std::optional<planning::Pose2> rest_pose_; // a task's rest pose, after the final straight
  std::optional<hal::ArmJointState> arm_;
  std::optional<hal::ArmVector> hold_q_;
  hal::Readings readings_;
  std::vector<Event> events_;
  ManagerStats stats_;
};

}  // namespace waco::manager
