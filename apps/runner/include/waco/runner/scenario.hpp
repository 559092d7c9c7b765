#pragma once
// Scenario: everything one headless run needs, loaded from a scenario YAML.
//
//   name, description, seed, duration_s
//   site:      path of a site YAML (relative to the scenario file)
//   start:     base pose and arm posture at t = 0
//   as_built:  deviations of the real site from its model (simulator only)
//   sim:       physics and sensor overrides, injected dropouts and calibration errors
//   driver:    the scripted driver's steps (stands in for the stack)
//   record:    which streams go into the log
//   render:    off-screen pictures written at the end
//   stack:     which stack components run (estimator: {initial_pose_error, ...params},
//              localization, manager, mpc, control, station, initial_pose)
//   metrics:   windows over which the runner measures the stack against ground truth
//   stations:  sub-runs with the base parked at reference points (HAL, marking)
//   tasks, task_file, goals, random_goals, experiment, operator:
//              the manager's mission (building tasks, navigation goals, the
//              paper's experiment loop, scripted operator commands)
//   operator_link: the live rosbridge endpoint for an operator console
//              (OperatorLink; absent: none)
//
// Every error names the file, the field and the value (common::ConfigError).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "waco/common/profile.hpp"
#include "waco/mcap/records.hpp"
#include "waco/estimation/estimator_node.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/manager/manager.hpp"
#include "waco/manager/station_executor.hpp"
#include "waco/mpc/params.hpp"
#include "waco/runner/operator_link.hpp"
#include "waco/runner/scripted_driver.hpp"
#include "waco/task_interface/tasks.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/sim/site.hpp"

namespace waco::mcap {
// record.mcap_compression's spellings (common/config.hpp reads enums by them).
constexpr std::array<std::pair<Compression, const char*>, 3> EnumValues(Compression) {
  return {{{Compression::kZstd, "zstd"}, {Compression::kLz4, "lz4"}, {Compression::kNone, "none"}}};
}
}  // namespace waco::mcap

namespace waco::runner {

// What a run records (docs/logs.md): DIR/run.mcap, and which streams go into
// DIR/log/ as CSV and PLY.
struct RecordParams {
  bool mcap = true;                     // DIR/run.mcap: every hal stream, the stack's outputs, ground truth
  // run.mcap's chunk compression and zstd level (-7..22; negative: zstd's fast
  // levels); size against CPU time measured in docs/performance.md.
  mcap::Compression mcap_compression = mcap::Compression::kZstd;
  int mcap_zstd_level = 1;
  bool csv = false;                     // the hal streams as DIR/log/*.csv, lidar/*.ply (the fields below pick)
  bool imu = true;                      // imu.csv
  bool wheel_encoders = true;           // wheel_encoders.csv
  bool arm_state = true;                // arm_state.csv
  bool laser_distance = true;           // laser_distance.csv
  int lidar_every_n_scans = 10;         // every Nth LiDAR sweep as lidar/*.ply; 0: none
  double ground_truth_rate_hz = 50.0;   // Hz; ground_truth.csv sampling rate
  double flush_every_s = 1.0;           // s, robot clock; logs reach the disk at least this often (0.01..60)
  // Encode and write the run's bus (run.mcap, live view) on its own thread,
  // off the run's; false: inline (the same bytes, slower).
  bool bus_thread = true;
  // Those threads' nice value (the recording thread's and the MCAP writer's,
  // 0..19; 0: the run's priority): at 10 they yield the cores to the loop and
  // the worker, and catch up in the gaps (performance.md).
  int thread_nice = 10;
  template <class V>
  void VisitFields(V& v) {
    v("mcap", mcap);
    v("mcap_compression", mcap_compression);
    v("mcap_zstd_level", mcap_zstd_level);
    v("csv", csv);
    v("imu", imu);
    v("wheel_encoders", wheel_encoders);
    v("arm_state", arm_state);
    v("laser_distance", laser_distance);
    v("lidar_every_n_scans", lidar_every_n_scans);
    v("ground_truth_rate_hz", ground_truth_rate_hz);
    v("flush_every_s", flush_every_s);
    v("bus_thread", bus_thread);
    v("thread_nice", thread_nice);
  }
  void Validate() const;
};

// The off-screen pictures written at the end of a run.
struct RenderParams {
  bool enabled = true;   // false: no pictures
  int width = 960;       // pixels, 64..4096
  int height = 720;      // pixels, 64..4096
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("width", width);
    v("height", height);
  }
  void Validate() const;
};

// The rough start pose the stack is given: the true start plus this error
// (m, m, rad; building frame).
struct PoseError {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  template <class V>
  void VisitFields(V& v) {
    v("x_m", x_m);
    v("y_m", y_m);
    v("yaw_rad", yaw_rad);
  }
  void Validate() const;   // a rough guess: within kMaxGuessErrorM and half a turn
};

// The base pose the stack's station work starts from: the true pose perturbed by
// a LiDAR-grade error (a fair stand-in for the estimator's, which station runs
// do not run).
struct InitialPoseParams {
  Eigen::Vector3d position_error_m{0.03, -0.02, 0.0};   // m, building frame; added to the true position, <= 0.5 m
  double yaw_error_rad = 0.0002;                         // rad; added to the true yaw
  template <class V>
  void VisitFields(V& v) {
    v("position_error_m", position_error_m);
    v("yaw_error_rad", yaw_error_rad);
  }
  void Validate() const;
};

// Where a mission's base estimate comes from: the estimator (the real stack)
// or ground truth (a motion-capture stand-in for tests of the motion stack).
enum class LocalizationSource { kEstimator, kTruth };
constexpr std::array<std::pair<LocalizationSource, const char*>, 2> EnumValues(LocalizationSource) {
  return {{{LocalizationSource::kEstimator, "estimator"}, {LocalizationSource::kTruth, "truth"}}};
}
inline const char* ToString(LocalizationSource source) { return common::EnumName(source); }
// Throws std::invalid_argument naming the value and the allowed names.
inline LocalizationSource ParseLocalizationSource(const std::string& name) {
  return common::ParseEnum<LocalizationSource>(name, "localization");
}

// Which parts of the stack run, and their configuration.
// Which components of a multi-storey model the stack sees: those that reach
// into [floor - below_m, floor + above_m] of the working storey (m). above_m
// covers the robot's height (1.12 m LiDAR) and the arm's reach, and stays
// below a 2.8 m storey's ceiling slab.
struct StoreyBand {
  double below_m = 0.3;
  double above_m = 2.2;
  template <class V>
  void VisitFields(V& v) {
    v("below_m", below_m);
    v("above_m", above_m);
  }
  void Validate() const;
};

struct StackConfig {
  bool estimator = false;
  StoreyBand storey_band;
  LocalizationSource localization = LocalizationSource::kEstimator;
  manager::ManagerParams manager;
  mpc::MpcParams mpc;
  control::WholeBodyControllerParams control;
  estimation::EstimatorNodeParams estimator_params;
  PoseError initial_pose_error;
  manager::StationParams station;
  InitialPoseParams initial_pose;
  std::string calibration_file;   // a head calibration to start with (optional)
};

// A job of the station executor, at a named reference point of the site.
//   hal        HAL scan and solve
//   calibrate  the head's self-calibration scan at the reference point's corner
//   mark       one dot at the point, or a rows x cols grid of dots `spacing_m` apart
//   stow       arm to its stowed posture
enum class StationJobType { kHal, kCalibrate, kMark, kStow };
constexpr std::array<std::pair<StationJobType, const char*>, 4> EnumValues(StationJobType) {
  return {{{StationJobType::kHal, "hal"},
           {StationJobType::kCalibrate, "calibrate"},
           {StationJobType::kMark, "mark"},
           {StationJobType::kStow, "stow"}}};
}
struct StationJob {
  std::optional<StationJobType> type;   // required
  std::string location;      // a reference point of the site (the station's own when empty)
  int rows = 1, cols = 1;    // mark: the grid of dots, rows x cols <= 100
  double spacing_m = 0.05;   // m; mark: between neighbouring dots, 0.005..0.5
  template <class V>
  void VisitFields(V& v) {
    v("type", type);
    v("location", location);
    v("rows", rows);
    v("cols", cols);
    v("spacing_m", spacing_m);
  }
  void Validate() const;
};

// A sub-run with the base parked in front of a reference point.
struct Station {
  std::string name;
  std::string location;               // reference point the base parks at
  double base_distance_m = 0.9;       // m; base centre to the wall face along its normal, 0.45..1.5
  double lateral_offset_m = 0.0;      // m; along the wall, toward the lateral reference
  double duration_s = 120.0;          // s; cap of simulated time
  bool use_calibration = true;        // use the head calibration made earlier in the run
  std::string group;                  // results are summarized per (group, location)
  std::vector<StationJob> jobs;
  template <class V>
  void VisitFields(V& v) {
    v("name", name);
    v("location", location);
    v("base_distance_m", base_distance_m);
    v("lateral_offset_m", lateral_offset_m);
    v("duration_s", duration_s);
    v("use_calibration", use_calibration);
    v("group", group);
    v("jobs", jobs);
  }
  void Validate() const;
};

// A base pose for navigation (m, m, rad; building frame).
struct NavigationGoal {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  template <class V>
  void VisitFields(V& v) {
    v("x_m", x_m);
    v("y_m", y_m);
    v("yaw_rad", yaw_rad);
  }
};

// Random navigation goals: `count` free base poses drawn in the site, each at
// least min_distance_m from the previous one and min_clearance_m from the model.
struct RandomGoals {
  int count = 0;                  // goals drawn, 0..1000
  double min_distance_m = 3.0;    // m; from the previous goal (the first: from the start)
  double min_clearance_m = 0.8;   // m; free floor around the goal (FloorClearance)
  template <class V>
  void VisitFields(V& v) {
    v("count", count);
    v("min_distance_m", min_distance_m);
    v("min_clearance_m", min_clearance_m);
  }
  void Validate() const;
};

// The paper's experiment loop: `runs` runs cycling through `locations`; each run
// drives to a random pose `leave_distance_m` away (the random start), comes back,
// and places the next dot of that location's pattern.
struct ExperimentLoop {
  std::vector<std::string> locations;                  // reference points, visited in turn
  int runs = 0;                                        // 0..10000
  task_interface::PatternSpec pattern{3, 3, 0.05};     // each location's dots, one per visit
  std::array<double, 2> leave_distance_m{3.0, 6.0};    // m; [min, max] from the location's point to a random start
  double leave_clearance_m = 1.1;                      // m; free floor around a random start (as-built world)
  double leave_tolerance_m = 0.75;                     // m; a start within this of the drawn pose, any heading, 0.01..3
  std::string group;                                   // report label of the marks
  template <class V>
  void VisitFields(V& v) {
    v("locations", locations);
    v("runs", runs);
    v("pattern", pattern);
    v("leave_distance_m", leave_distance_m);
    v("leave_clearance_m", leave_clearance_m);
    v("leave_tolerance_m", leave_tolerance_m);
    v("group", group);
  }
  void Validate() const;
};

// An operator command at a time. estop: the emergency stop (base stopped, arm
// held at once, the mission ends with status estop; docs/faults.md).
enum class OperatorCommandType { kPause, kResume, kSkip, kAbort, kEstop };
constexpr std::array<std::pair<OperatorCommandType, const char*>, 5> EnumValues(OperatorCommandType) {
  return {{{OperatorCommandType::kPause, "pause"},
           {OperatorCommandType::kResume, "resume"},
           {OperatorCommandType::kSkip, "skip"},
           {OperatorCommandType::kAbort, "abort"},
           {OperatorCommandType::kEstop, "estop"}}};
}
struct OperatorCommand {
  double t_s = 0.0;                           // s, simulated; acts at the first manager tick at or after it
  std::optional<OperatorCommandType> command; // required
  template <class V>
  void VisitFields(V& v) {
    v("t_s", t_s);
    v("command", command);
  }
  void Validate() const;
};

// The manager's work: building tasks, navigation goals, the experiment loop.
struct MissionConfig {
  std::vector<task_interface::TaskSpec> tasks;
  std::vector<NavigationGoal> goals;
  RandomGoals random_goals;
  ExperimentLoop experiment;
  std::vector<OperatorCommand> operator_commands;
  bool stop_when_done = true;   // end the run when every task is handled
  bool empty() const {
    return tasks.empty() && goals.empty() && random_goals.count == 0 && experiment.runs == 0;
  }
};

// What the runner measures against ground truth (results.json).
struct MetricsParams {
  double estimator_settle_s = 2.0;                           // s; estimator errors before this are not counted
  std::vector<std::array<double, 2>> standstill_windows_s;   // s, [from, to]; estimate drift measured over each
  std::vector<std::array<double, 2>> dropout_windows_s;      // s, [from, to]; max error within, and recovery after
  double recovery_time_s = 5.0;                              // s; after a window's end: recovered error taken in the
                                                             //    last 1 s before this
  template <class V>
  void VisitFields(V& v) {
    v("estimator_settle_s", estimator_settle_s);
    v("standstill_windows_s", standstill_windows_s);
    v("dropout_windows_s", dropout_windows_s);
    v("recovery_time_s", recovery_time_s);
  }
  void Validate() const;   // windows [from, to] with 0 <= from < to; times >= 0
};

// `hardware:` where the robot's devices are, for `waco run --robot hardware`
// (docs/hil.md): serial devices by path, UDP endpoints as HOST:PORT. The
// defaults are the devices' factory settings; the same drivers serve `hil`
// with the emulator's endpoints.
struct HardwareEndpoints {
  std::string imu_device = "/dev/ttyUSB0";        // Xsens MTi-100 (USB serial)
  int imu_baud = 921600;
  std::string base_device = "/dev/ttyACM0";       // the base's motor controller
  int base_baud = 115200;
  std::string laser_device = "/dev/ttyUSB1";      // the laser head's RS-422 line
  int laser_baud = 115200;
  std::string lidar_udp = "0.0.0.0:2368";         // where the VLP-16 sends its data packets
  std::string lidar_source = "192.168.1.201";     // the VLP-16's address (factory default; "" any sender)
  std::string arm_state_udp = "0.0.0.0:7502";     // where the arm bridge sends state frames
  std::string arm_cmd_udp = "192.168.1.10:7501";  // where the arm bridge takes commands
  // A twin's ground truth (a `waco emulate` started by hand); "" none. A run
  // without it is not scored against ground truth.
  std::string truth_tcp;
  template <class V>
  void VisitFields(V& v) {
    v("imu_device", imu_device);
    v("imu_baud", imu_baud);
    v("base_device", base_device);
    v("base_baud", base_baud);
    v("laser_device", laser_device);
    v("laser_baud", laser_baud);
    v("lidar_udp", lidar_udp);
    v("lidar_source", lidar_source);
    v("arm_state_udp", arm_state_udp);
    v("arm_cmd_udp", arm_cmd_udp);
    v("truth_tcp", truth_tcp);
  }
  void Validate() const;   // endpoints parse, baud rates are serial rates
};

struct Scenario {
  std::string file;              // the scenario YAML
  std::vector<std::string> overrides;   // the --set assignments it was loaded with
  std::string name;
  std::string description;
  std::uint64_t seed = 0;
  double duration_s = 10.0;
  std::string site_file;         // resolved
  sim::Site site;
  // The storey the robot works on (`storey:` names it; default: the lowest
  // whose floor is under the start pose; -1 when the model has none) and the
  // stack's building model: the site's components that reach into that
  // storey's band (stack.storey_band), so slabs and roofs above are not the
  // map's floor, the ICP's model or HAL's planes.
  std::string storey;
  int working_storey = -1;
  double start_floor_z_m = 0.0;   // the working storey's floor where the site has several (the estimator's start z)
  common::BuildingModel stack_model;
  // Door states of the as-built world over the site's (door name or GlobalId).
  std::map<std::string, sim::DoorState> doors;
  sim::StartPose start;
  sim::AsBuiltSpec as_built;
  sim::SimParams sim;
  std::vector<DriverStep> driver;
  RecordParams record;
  common::profile::Params profile;   // results.json `profile` (docs/performance.md)
  RenderParams render;
  StackConfig stack;
  MetricsParams metrics;
  std::vector<Station> stations;   // when present, the run is these sub-runs
  MissionConfig mission;           // when present, the manager runs it
  std::optional<OperatorLinkParams> operator_link;   // the live operator endpoint of a mission
  HardwareEndpoints hardware;                        // --robot hardware: the devices' endpoints
};

// Throws common::ConfigError (file:line: field: message) or std::runtime_error
// naming a broken mesh.
// `overrides`: "dotted.key=value" assignments (value in YAML syntax) applied to
// the file's tree before it is read, e.g. "experiment.runs=6" (`waco run --set`);
// "stack.mpc.terms.input.weights[2]=0.5" sets one item of a list the file gives.
Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides = {});

// A task at a site location (`location` names one of the site's reference
// points) takes that point's component, position (unless position_given) and
// lateral reference where it names none. Returns the error (the unknown name and
// the known ones) when the site has no such point; empty when applied or when
// the task names no location.
std::string ApplyLocationDefaults(const std::map<std::string, sim::ReferencePoint>& reference_points,
                                  task_interface::TaskSpec& task, bool position_given);

// The task interface on `model` with the robot's sensor head (tool roll).
task_interface::TaskInterface MakeTaskInterface(const common::BuildingModel& model);

}  // namespace waco::runner
