#pragma once
// StationExecutor: the work Waco does while its base stands still (paper Sec.
// III-B, III-D.3, III-E): a HAL scan (move the sensor head through its poses in
// joint-position mode, trigger the laser sensors at each, solve for the base
// position), the head's self-calibration scan, and marking (pre-pose in front
// of the wall, approach along the tool axis until the marker's spring is
// compressed, retract). It talks to the robot only through hal::RobotInterface.
//
// Arm motion: joint-space moves with a quintic profile timed to the joint
// velocity limits, and straight tool-axis approaches by pose interpolation with
// iterative IK at every tick; the arm stays in joint-position mode throughout,
// as in the paper.
//
// Near the wall. A joint-space move is a straight line in joint space, not in
// the workspace: from a HAL pose to a dot's pre-pose near the wall, or from
// there to the stowed posture, the tool can swing through the wall
// (docs/tasks_and_manager.md). So every move of a station is checked before it
// starts: the marker tip, the flange and the three laser sensors, sampled
// along the joint path, must stay `wall_clearance_m` in front of the task's
// wall plane. A move that does not goes via the
// standoff in front of its target on the target's own IK branch (two joint
// moves, each checked), else retreats along the wall's normal to
// `wall_standoff_m` and then makes the joint move (checked again; still in the
// way: another standoff out, up to `max_retreats` times; then, for a target
// near the wall, a straight Cartesian tool path; else the station fails with
// the reason). A dot's pre-pose is the IK solution from which its straight
// approach can be tracked and the joint move is wall-safe (up to
// `pre_pose_candidates` other solutions are tried). Cartesian moves track with
// a seed-only IK (no random restarts: a local descent stays on its branch) and
// fail rather than jump more than `max_ik_step_rad` from the last command (a
// tick that would first slows the path down, `max_step_halvings`).

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/arm_motion/ik.hpp"
#include "waco/arm_motion/pose_interpolation.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/fine_localization/calibration.hpp"
#include "waco/fine_localization/hal.hpp"
#include "waco/fine_localization/hal_poses.hpp"
#include "waco/hal_iface/robot_interface.hpp"

namespace waco::manager {

struct StationParams {
  fine_localization::HalParams hal;                  // the HAL solve
  fine_localization::HalPoseParams hal_poses;        // the sensor head's poses of a HAL scan
  fine_localization::CalibrationParams calibration;  // the head's self-calibration solve
  arm_motion::IkParams ik;                           // inverse kinematics of joint-move targets
  double settle_s = 0.6;                 // s; after a move, before measuring: the arm comes to rest
  double measure_timeout_s = 0.5;        // s; the laser head must answer a trigger within this
  double mark_pre_pose_standoff_m = 0.05;   // m; a dot's pre-pose: marker tip this far in front of the surface
  double press_depth_m = 0.006;          // m; tip commanded this far behind the planned surface (spring travel 15 mm)
  double press_dwell_s = 0.4;            // s; the tip held pressed
  double approach_speed_mps = 0.02;      // m/s; the straight approach from the pre-pose (the retract: twice this)
  double joint_speed_fraction = 0.6;     // of the joint velocity limits, for joint-space moves
  int calibration_poses = 60;            // head poses of a self-calibration scan (D-optimal)
  double calibration_tilt_rad = 1.0;     // rad; how far calibration candidates turn from facing the corner
  std::uint64_t seed = 3;                // of the random IK starts and calibration candidates
  std::vector<double> stow_rad;          // rad; the arm's stowed posture, 6 angles (empty: where it starts)
  // Moves near the wall (see the header comment).
  double wall_clearance_m = 0.02;        // m; tip, flange and sensors in front of the wall plane on joint moves
  double wall_standoff_m = 0.15;         // m; tip distance from the wall a retreat goes out to
  double cartesian_speed_mps = 0.1;      // m/s; of the tool on those replacement moves
  double max_ik_step_rad = 0.1;          // rad; per tick on Cartesian moves; more is a jump to another IK branch
  int max_retreats = 2;                  // further standoffs out when the joint path still passes the wall
  // A Cartesian tick whose IK step exceeds max_ik_step_rad, or asks a joint
  // faster than cartesian_joint_speed_fraction of its limit, advances the path
  // by half as much, up to max_step_halvings times; a jump that remains at the
  // smallest advance is another IK branch and fails the move.
  int max_step_halvings = 4;
  double cartesian_joint_speed_fraction = 0.9;   // of the joint velocity limits, on Cartesian moves
  int pre_pose_candidates = 40;          // other IK solutions tried for a pre-pose whose approach is not trackable
  // true: HAL fuses the base pose's prior (SetBasePose's covariance) with the
  // beams, surfaces allowed their as-built tolerance (fine_localization/hal.hpp);
  // false: the paper's HAL, beams alone.
  bool hal_uses_prior = true;
  // true: the press follows the task wall where HAL put it: the planned point
  // moves along the wall's normal by HAL's offset of the surface its beams saw
  // facing that normal (within press_surface_max_angle_rad); laterally and
  // vertically the dot stays where the model has it.
  bool press_follows_hal_surface = true;
  double press_surface_max_angle_rad = 0.1;   // rad
  template <class V>
  void VisitFields(V& v) {
    v("hal", hal);
    v("hal_poses", hal_poses);
    v("calibration", calibration);
    v("ik", ik);
    v("settle_s", settle_s);
    v("measure_timeout_s", measure_timeout_s);
    v("mark_pre_pose_standoff_m", mark_pre_pose_standoff_m);
    v("press_depth_m", press_depth_m);
    v("press_dwell_s", press_dwell_s);
    v("approach_speed_mps", approach_speed_mps);
    v("joint_speed_fraction", joint_speed_fraction);
    v("calibration_poses", calibration_poses);
    v("calibration_tilt_rad", calibration_tilt_rad);
    v("seed", seed);
    v("stow_rad", stow_rad);
    v("wall_clearance_m", wall_clearance_m);
    v("wall_standoff_m", wall_standoff_m);
    v("cartesian_speed_mps", cartesian_speed_mps);
    v("max_ik_step_rad", max_ik_step_rad);
    v("max_retreats", max_retreats);
    v("max_step_halvings", max_step_halvings);
    v("cartesian_joint_speed_fraction", cartesian_joint_speed_fraction);
    v("pre_pose_candidates", pre_pose_candidates);
    v("hal_uses_prior", hal_uses_prior);
    v("press_follows_hal_surface", press_follows_hal_surface);
    v("press_surface_max_angle_rad", press_surface_max_angle_rad);
  }
  void Validate() const;
};

// HAL's offset (m, along its normal) of the surface HAL saw facing `n` (within
// max_angle_rad; of several, the one with most beams), which the press follows
// (StationParams::press_follows_hal_surface); nullopt when HAL did not converge,
// solved without a prior (no offsets then), or saw no surface facing `n`.
std::optional<double> PressSurfaceOffset(const fine_localization::HalResult& hal, const Eigen::Vector3d& n,
                                         double max_angle_rad);

// A dot to place: the point on the wall's face (building frame), the wall's
// outward normal, and the direction toward the lateral reference (sets the tool's
// roll so the sensor head keeps its HAL orientation).
struct MarkJob {
  std::string id;
  fine_localization::TaskGeometry geometry;
};

struct MarkRecord {
  std::string id;
  Eigen::Vector3d commanded_m = Eigen::Vector3d::Zero();
  double t_start_s = 0.0;   // the mark job began (pre-pose): its dot is made after this
  double t_press_start_s = 0.0, t_press_end_s = 0.0;
  bool ok = false;
  std::string failure;
};

enum class StationState { kIdle, kBusy, kDone, kFailed };
const char* ToString(StationState s);

class StationExecutor {
 public:
  StationExecutor(hal::RobotInterface& robot, const common::RobotModel& model, const common::BuildingModel& as_planned,
                  const StationParams& params, std::optional<fine_localization::HeadCalibration> calibration);

  // The base pose the work starts from (the estimator's, or a stand-in), and,
  // if known, its position covariance (m^2): HAL's prior. Without one HAL
  // trusts the model's surfaces alone.
  void SetBasePose(const common::Rigidd& T_building_base,
                   const std::optional<Eigen::Matrix3d>& position_covariance = std::nullopt);
  const common::Rigidd& base_pose() const { return T_building_base_; }
  void SetCalibration(std::optional<fine_localization::HeadCalibration> c) { calibration_ = std::move(c); }

  // Queue work; it runs in order on Tick.
  void QueueHal(const fine_localization::TaskGeometry& task);
  void QueueCalibration(const fine_localization::TaskGeometry& corner);
  void QueueMark(const MarkJob& job);
  void QueueStow();

  void Tick(double t_s);
  StationState state() const { return state_; }
  const std::string& failure() const { return failure_; }

  const std::vector<fine_localization::HalResult>& hal_results() const { return hal_results_; }
  const std::optional<fine_localization::CalibrationResult>& calibration_result() const { return calibration_result_; }
  const std::vector<MarkRecord>& marks() const { return marks_; }
  struct Event {
    double t_s;
    std::string what;
  };
  const std::vector<Event>& events() const { return events_; }

 private:
  struct Step {
    std::string name;
    std::function<void(double)> start;
    std::function<bool(double)> update;   // true when done
  };
  void Fail(double t, const std::string& why);
  void Log(double t, const std::string& what) { events_.push_back({t, what}); }
  // track: the seed's branch only; else the nearest solution (IK SolveNearest).
  std::optional<std::vector<double>> SolveIk(const common::Rigidd& T_building_tool, const std::string& tool,
                                             const std::vector<double>& seed, bool track = false) const;
  common::Rigidd ToolPose(const fine_localization::TaskGeometry& g, const Eigen::Vector3d& tip_point) const;
  // The wall plane a move must stay in front of: a point on it and its outward normal.
  struct Plane {
    Eigen::Vector3d point_m, normal;
  };
  void AddJointMove(const std::string& name, std::function<std::optional<std::vector<double>>()> target,
                    std::optional<Plane> wall = std::nullopt);
  // Smallest distance in front of the plane of the tip, flange and sensors on
  // the joint-space line q0 -> q1.
  double WallClearance(const Plane& wall, const std::vector<double>& q0, const std::vector<double>& q1) const;
  common::Rigidd ToolPoseAt(const std::vector<double>& q) const;   // T_building_ee
  // Pose interpolation + IK at every tick. kLost (no IK, or a jump: `lost`
  // says which) leaves the arm commanded at the last tracked point; the caller
  // decides whether that fails the station.
  struct CartesianTrack {
    std::unique_ptr<arm_motion::PoseInterpolation> path;
    double t_prev = 0;
    double s = 0;   // progress along the path (its time, s): slowed near a singularity
    std::string lost;
    // A straight tool path a -> b at `speed_mps` (quintic timing), from time t.
    void Start(const common::Rigidd& a, const common::Rigidd& b, double speed_mps, double t);
  };
  enum class Track { kMoving, kArrived, kLost };
  Track TrackCartesian(CartesianTrack& c, double t, const std::string& tool, const std::string& name);
  // A joint move's state and its phases (AddJointMove's step): the quintic
  // joint segment, and when that passes the wall the detour (via the standoff,
  // or a Cartesian retreat, then the joint segment; see the header comment).
  struct JointMove;
  void StartJointMove(JointMove& m, double t);
  void StartWallDetour(JointMove& m, double t);
  void StartJointSegment(JointMove& m, double t);
  void StartCartesianSegment(JointMove& m, double t, const common::Rigidd& to);
  bool UpdateJointMove(JointMove& m, double t);          // true when the move is done
  bool UpdateCartesianSegment(JointMove& m, double t);
  // The joint angles of a dot's pre-pose from which its straight approach is trackable.
  std::optional<std::vector<double>> PrePose(const fine_localization::TaskGeometry& g, const Eigen::Vector3d& p,
                                             const Eigen::Vector3d& n, double approach, double depth);
  bool ApproachTrackable(const std::vector<double>& q_pre, const fine_localization::TaskGeometry& g,
                         const Eigen::Vector3d& p, const Eigen::Vector3d& n, double approach, double depth) const;
  void AddWait(double seconds);
  void AddMeasure(std::vector<fine_localization::LaserMeasurement>* out, int pose_index);
  void AddCartesian(const std::string& name, std::function<common::Rigidd()> from, std::function<common::Rigidd()> to,
                    double speed_mps, const std::string& tool);
  void CommandJoints(const std::vector<double>& q, const std::vector<double>& dq);
  common::Rigidd SensorPose(int sensor, const std::vector<double>& q) const;   // T_base_lds (calibrated)

  hal::RobotInterface& robot_;
  const common::RobotModel& model_;
  StationParams params_;
  std::optional<fine_localization::HeadCalibration> calibration_;
  fine_localization::HighAccuracyLocalizer hal_;
  fine_localization::HeadCalibrator calibrator_;
  common::KinematicChain chain_ee_, chain_flange_;
  std::array<common::KinematicChain, 3> chain_lds_;   // base_link -> lds_i
  arm_motion::InverseKinematics ik_ee_, ik_flange_;
  // Seed-only IK for Cartesian tracking: a local descent from the last command
  // stays on its branch (random restarts can switch it).
  arm_motion::InverseKinematics track_ee_, track_flange_;
  common::Rigidd T_base_armbase_;
  std::array<common::Rigidd, 3> T_flange_lds_;
  std::array<Eigen::Matrix3d, 3> R_flange_lds_;
  std::vector<double> vel_limit_;
  common::Rigidd T_building_base_;
  std::optional<fine_localization::PositionPrior> base_prior_;   // the estimator's, kept through HAL

  std::deque<Step> steps_;
  bool step_started_ = false;
  StationState state_ = StationState::kIdle;
  std::string failure_;
  hal::Readings readings_;
  std::optional<hal::ArmJointState> arm_;
  std::vector<double> q_cmd_;   // last commanded joint positions
  std::vector<double> q_start_; // the arm's position when the station began (the default stow)
  std::vector<fine_localization::HalResult> hal_results_;
  std::optional<fine_localization::CalibrationResult> calibration_result_;
  std::vector<MarkRecord> marks_;
  std::vector<Event> events_;
  common::Rng rng_;
  std::vector<hal::LaserDistanceReading> laser_;
  std::vector<fine_localization::LaserMeasurement> hal_beams_;          // with the calibrated head
  std::vector<fine_localization::LaserMeasurement> calibration_beams_;  // with the nominal head
  std::optional<Plane> last_wall_;   // of the last queued HAL scan or mark: the stow keeps clear of it
  double t_now_ = 0.0;               // of the current Tick (for the log of steps that start in it)
};

}  // namespace waco::manager
