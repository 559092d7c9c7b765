#pragma once
// SimRobot: the simulated Waco behind hal::RobotInterface. It owns the MuJoCo
// physics of the robot in the as-built world, the sensor models (IMU, wheel
// encoders, arm joint sensors, VLP-16, laser distance head), emulations of the
// drive firmware (the base motor controller's PI wheel-velocity loop; the arm's
// joint-position control with velocity limits, or pass-through torque mode; all
// clamped to the torque limits), and the ground truth.
//
// Time: the robot clock is steps * timestep since Activate() (the settling
// before it is not counted); the executor calls Step() once per physics step. Readings become visible to Read() when they
// would arrive on the real robot (scans at the end of their sweep plus latency,
// laser distances a latency after the trigger). Ground truth is exposed only
// through Truth()/dots()/contacts(), never through the hal interface.

#include <memory>
#include <map>
#include <set>

#include "waco/sim/drives.hpp"
#include "waco/common/random.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/hal_iface/robot_interface.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/sim/physics.hpp"
#include "waco/sim/sensors/encoder_models.hpp"
#include "waco/sim/sensors/imu_model.hpp"
#include "waco/sim/sensors/laser_distance_model.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"

namespace waco::sim {

struct SensorParams {
  ImuParams imu;
  WheelEncoderParams wheel_encoders;
  ArmStateParams arm_state;
  Vlp16Params lidar;
  LaserDistanceParams laser_distance;
  bool lidar_enabled = true;   // false: no VLP-16 simulated (saves its ray casting)
  template <class V>
  void VisitFields(V& v) {
    v("imu", imu);
    v("wheel_encoders", wheel_encoders);
    v("arm_state", arm_state);
    v("lidar", lidar);
    v("laser_distance", laser_distance);
    v("lidar_enabled", lidar_enabled);
  }
};

// How long a device may stay silent before the robot reports it stale (the
// simulated streams fall silent only in their scripted dropouts).
struct StaleLimits {
  double imu_s = 0.05;
  double base_s = 0.1;
  double lidar_s = 0.25;
  double arm_s = 0.05;
  template <class V>
  void VisitFields(V& v) {
    v("imu_s", imu_s);
    v("base_s", base_s);
    v("lidar_s", lidar_s);
    v("arm_s", arm_s);
  }
};

// Injected actuator faults (scenario `sim.faults`; docs/faults.md).
struct ArmTorqueFault {
  int joint = -1;               // 0..5 (j1..j6); -1: no fault
  double from_s = 0.0;          // s, robot clock: from then on the joint's actuator ...
  double torque_scale = 0.0;    // ... delivers this fraction of its torque, [0, 1) (0: none: it stops following)
  template <class V>
  void VisitFields(V& v) {
    v("joint", joint);
    v("from_s", from_s);
    v("torque_scale", torque_scale);
  }
  bool Active(double t_s) const { return joint >= 0 && t_s >= from_s; }
};
struct FaultParams {
  ArmTorqueFault arm_torque;
  template <class V>
  void VisitFields(V& v) {
    v("arm_torque", arm_torque);
  }
  void Validate() const;
};

struct SimParams {
  PhysicsParams physics;
  SensorParams sensors;
  double settle_time_s = 0.3;   // physics run before the clock starts, so the base rests on its wheels
  // The drives' command watchdog (the Roboteq's RWD, the arm's 100 Hz command
  // loop): without a fresh wheel command the wheels stop; without a fresh arm
  // command the arm holds (position mode: the last set-point, no feed-forward;
  // torque mode: switches to position mode where it is). 0: off.
  double command_timeout_s = 0.1;
  StaleLimits stale_after;
  FaultParams faults;           // injected actuator faults (the sensors' are under sensors.*)
  template <class V>
  void VisitFields(V& v) {
    v("physics", physics);
    v("sensors", sensors);
    v("settle_time_s", settle_time_s);
    v("command_timeout_s", command_timeout_s);
    v("stale_after", stale_after);
    v("faults", faults);
  }
  void Validate() const;   // also checks that sensor rates fall on physics steps
};

// What Waco's hardware tells the stack (hal::HardwareInfo) from the robot model,
// drives.yaml and the sensor rates: joint names, encoder resolution, rates and
// the command limits. The simulated robot reports it; the drivers' robot
// (apps, hil and hardware) is given the same. `implementation` and
// `command_timeout_s` are left to the implementation.
hal::HardwareInfo WacoHardwareInfo(const common::RobotModel& robot, const sim::DriveParams& drives,
                                   const SimParams& params);

struct GroundTruth {
  double t_s = 0.0;
  Eigen::Isometry3d T_building_base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_building_ee = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_building_marker_tip = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_building_lidar = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_building_base_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_building_base_radps = Eigen::Vector3d::Zero();
  hal::ArmVector arm_q_rad{}, arm_dq_radps{}, arm_tau_Nm{};
  std::array<double, hal::kNumWheels> wheel_angle_rad{}, wheel_velocity_radps{};
  double marker_compression_m = 0.0;
  bool arm_position_mode = true;
};

// A marker dot: where the tip touched the as-built surface.
struct DotEvent {
  double t_s = 0.0;
  Eigen::Vector3d p_building_m = Eigen::Vector3d::Zero();
  std::string component;
};

// Contact between the robot and the world that is not wheel-on-floor or the
// marker tip: a collision in ground truth.
struct ContactEvent {
  double t_s = 0.0;
  std::string robot_link;
  std::string world_geom;
  double penetration_m = 0.0;
};

class SimRobot final : public hal::RobotInterface {
 public:
  // Throws common::ConfigError ("start: the pose ... puts the robot's <link>
  // into the world's <geom> ...") when the robot at `start` intersects the world.
  SimRobot(const common::RobotModel& robot, const sim::DriveParams& drives,
           std::shared_ptr<const AsBuiltWorld> world, const SimParams& params, const StartPose& start,
           std::uint64_t seed);
  ~SimRobot() override;

  hal::Status Configure() override;
  hal::Status Activate() override;
  hal::Status Deactivate() override;
  hal::Status Read(hal::Readings& out) noexcept override;
  hal::Status Write(const hal::Commands& commands) noexcept override;
  hal::Status TriggerLaserDistance(std::uint32_t& id) noexcept override;
  double Now() const noexcept override { return static_cast<double>(steps_ - activate_step_) * dt_; }
  hal::HardwareInfo Info() const override;
  hal::LifecycleState State() const noexcept override { return state_; }
  std::string LastError() const override { return last_error_; }

  // Advances physics by one step and runs every sensor due in it.
  void Step();
  double timestep_s() const { return dt_; }
  std::uint64_t steps() const { return steps_; }

  GroundTruth Truth() const;
  const std::vector<DotEvent>& dots() const { return dots_; }
  const std::vector<ContactEvent>& contacts() const { return contacts_; }
  // Smallest distance to the world seen so far per robot body (bodies that never
  // came within the physics' clearance_probe_m are absent; 0 after a contact).
  const std::map<std::string, double>& min_clearance_m() const { return min_clearance_m_; }
  const Physics& physics() const { return *physics_; }
  const AsBuiltWorld& world() const { return *world_; }
  const std::string& mjcf() const { return mjcf_; }
  // Nominal extrinsics of the laser sensors and the MuJoCo warnings seen so far.
  int mujoco_warnings() const { return MujocoWarningCount() - warnings_at_start_; }
  // Wall-clock seconds spent in the LiDAR model (for benchmarks).
  double lidar_compute_s() const { return lidar_compute_s_; }
  // The LiDAR sweep being fired (null when none, or the LiDAR is off), and the
  // firings per revolution: the device emulator packs sweeps into packets as
  // they grow.
  const hal::LidarScan* LidarSweepInProgress() const { return lidar_ ? lidar_->SweepInProgress() : nullptr; }
  int LidarFiringsPerRevolution() const { return lidar_ ? lidar_->FiringsPerRevolution() : 0; }

 private:
  void ApplyArmFirmware();
  void SampleSensors(double t0, const Eigen::Isometry3d& T_lidar0);
  // Throws std::runtime_error naming the link, the world geom and the depth
  // when the robot placed at `start` intersects the world.
  void ThrowIfStartCollides(const StartPose& start);
  void CheckContacts();
  void CheckMarker();
  void ApplyWatchdog(double t);
  hal::DeviceStatuses Health(double t) const;

  std::shared_ptr<const AsBuiltWorld> world_;
  SimParams params_;
  sim::DriveParams drives_;
  std::string mjcf_;
  std::unique_ptr<Physics> physics_;
  double dt_ = 0.002;
  std::uint64_t steps_ = 0;
  std::uint64_t activate_step_ = 0;
  hal::LifecycleState state_ = hal::LifecycleState::kUnconfigured;
  std::string last_error_;
  int warnings_at_start_ = 0;

  // Ids.
  int base_body_ = -1, ee_body_ = -1, lidar_body_ = -1, marker_tip_body_ = -1;
  int base_free_dof_ = -1;   // first velocity index of the base's free joint
  std::array<int, hal::kNumWheels> wheel_joint_{}, wheel_act_{};
  std::array<int, hal::kNumArmJoints> arm_joint_{}, arm_act_{};
  std::array<int, hal::kNumLaserSensors> lds_body_{};
  int marker_joint_ = -1;
  int gyro_adr_ = -1, accel_adr_ = -1, imu_body_ = -1;
  std::set<int> robot_bodies_, wheel_bodies_, marker_bodies_;
  std::vector<std::string> geom_names_;
  std::vector<bool> geom_is_floor_;
  std::vector<std::string> body_names_;

  // Arm firmware state.
  hal::ArmCommand arm_cmd_;
  hal::ArmVector q_ref_internal_{}, integral_{};
  std::array<double, hal::kNumArmJoints> vel_limit_{}, torque_limit_{};
  std::array<double, hal::kNumWheels> wheel_cmd_{}, wheel_integral_{};
  double last_wheel_cmd_s_ = 0.0, last_arm_cmd_s_ = 0.0;
  bool wheels_holding_ = false, arm_holding_ = false;
  // Last arrival per device (hal::Device order), for the staleness in Health().
  std::array<double, hal::kNumDevices> last_arrival_s_{};
  hal::HardwareInfo info_;

  // Sensors.
  common::Rng rng_imu_, rng_arm_, rng_lidar_, rng_lds_;
  std::unique_ptr<ImuModel> imu_;
  std::unique_ptr<WheelEncoderModel> encoders_;   // counts, with the injected stuck wheel
  std::unique_ptr<Vlp16Model> lidar_;
  std::unique_ptr<LaserDistanceModel> lds_;
  std::uint64_t imu_every_ = 1, enc_every_ = 1, arm_every_ = 1;
  struct PendingScan {
    double arrival_s;
    hal::LidarScan scan;
  };
  std::vector<PendingScan> pending_scans_;
  struct PendingTrigger {
    double due_s;
    std::uint32_t id;
  };
  std::vector<PendingTrigger> pending_triggers_;
  std::uint32_t trigger_count_ = 0;
  hal::Readings ready_;
  double lidar_compute_s_ = 0.0;

  // Ground truth.
  std::vector<DotEvent> dots_;
  std::vector<ContactEvent> contacts_;
  std::set<std::pair<int, int>> active_contacts_;
  std::map<std::string, double> min_clearance_m_;
  bool marker_pressed_ = false;
};

}  // namespace waco::sim
