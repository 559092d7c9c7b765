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

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/arm_motion/ik.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/fine_localization/calibration.hpp"
#include "waco/fine_localization/hal.hpp"
#include "waco/fine_localization/hal_poses.hpp"
#include "waco/hal_iface/robot_interface.hpp"

namespace waco::manager {

struct StationParams {
  fine_localization::HalParams hal;
  fine_localization::HalPoseParams hal_poses;
  fine_localization::CalibrationParams calibration;
  arm_motion::IkParams ik;
  double settle_s = 0.6;               // after a move, before measuring: the arm comes to rest
  double measure_timeout_s = 0.5;
  double approach_distance_m = 0.05;   // pre-pose: marker tip this far in front of the surface
  double press_depth_m = 0.006;        // tip commanded this far behind the planned surface (spring travel 15 mm)
  double press_dwell_s = 0.4;
  double approach_speed_mps = 0.02;
  double joint_speed_fraction = 0.6;   // of the joint velocity limits, for joint-space moves
  int calibration_poses = 60;          // head poses of a self-calibration scan (D-optimal)
  double calibration_tilt_rad = 1.0;   // how far candidates turn from facing the corner
  std::uint64_t seed = 3;
  std::vector<double> stow_rad;        // the arm's stowed posture (empty: where it starts)
  template <class V>
  void VisitFields(V& v) {
    v("hal", hal);
    v("hal_poses", hal_poses);
    v("calibration", calibration);
    v("ik", ik);
    v("settle_s", settle_s);
    v("measure_timeout_s", measure_timeout_s);
    v("approach_distance_m", approach_distance_m);
    v("press_depth_m", press_depth_m);
    v("press_dwell_s", press_dwell_s);
    v("approach_speed_mps", approach_speed_mps);
    v("joint_speed_fraction", joint_speed_fraction);
    v("calibration_poses", calibration_poses);
    v("calibration_tilt_rad", calibration_tilt_rad);
    v("seed", seed);
    v("stow_rad", stow_rad);
  }
  void Validate() const;
};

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

  // The base pose the work starts from (the estimator's, or a stand-in).
  void SetBasePose(const common::Rigidd& T_building_base) { T_building_base_ = T_building_base; }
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
  std::optional<std::vector<double>> SolveIk(const common::Rigidd& T_building_tool, const std::string& tool,
                                             const std::vector<double>& seed) const;
  common::Rigidd ToolPose(const fine_localization::TaskGeometry& g, const Eigen::Vector3d& tip_point) const;
  void AddJointMove(const std::string& name, std::function<std::optional<std::vector<double>>()> target);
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
  common::Rigidd T_base_armbase_;
  std::array<Eigen::Matrix3d, 3> R_flange_lds_;
  std::vector<double> vel_limit_;
  common::Rigidd T_building_base_;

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
};

}  // namespace waco::manager
