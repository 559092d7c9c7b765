#include "waco/sim/sim_robot.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/common/profile.hpp"

namespace waco::sim {

namespace {
const std::array<std::string, hal::kNumWheels> kWheelJoints = {"wheel_front_left", "wheel_front_right",
                                                                "wheel_rear_left", "wheel_rear_right"};
const std::array<std::string, hal::kNumArmJoints> kArmJoints = {"j1", "j2", "j3", "j4", "j5", "j6"};

std::uint64_t StepsPerSample(double rate_hz, double dt, const char* field) {
  if (!DividesPhysicsRate(rate_hz, dt))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(rate_hz) +
                                " Hz: must divide the physics rate " + std::to_string(1.0 / dt) + " Hz");
  return static_cast<std::uint64_t>(std::llround(1.0 / (rate_hz * dt)));
}
}  // namespace

hal::HardwareInfo WacoHardwareInfo(const common::RobotModel& robot, const sim::DriveParams& drives,
                                   const SimParams& params) {
  hal::HardwareInfo info;
  info.wheel_encoder_ticks_per_rev = params.sensors.wheel_encoders.ticks_per_rev;
  info.imu_rate_hz = params.sensors.imu.rate_hz;
  info.wheel_encoder_rate_hz = params.sensors.wheel_encoders.rate_hz;
  info.lidar_rate_hz = params.sensors.lidar.rate_hz;
  info.arm_state_rate_hz = params.sensors.arm_state.rate_hz;
  info.wheel_joint_names = kWheelJoints;
  info.arm_joint_names = kArmJoints;
  info.wheel_velocity_limit_radps = drives.wheels.max_velocity_radps;
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    const auto& J = robot.joints()[robot.JointIndex(kArmJoints[j])];
    if (J.Limited()) {
      info.arm_position_lower_rad[j] = J.lower;
      info.arm_position_upper_rad[j] = J.upper;
    }
    info.arm_velocity_limit_radps[j] = J.velocity_limit;
    info.arm_torque_limit_Nm[j] = J.effort_limit;
  }
  return info;
}

void FaultParams::Validate() const {
  if (arm_torque.joint < -1 || arm_torque.joint >= hal::kNumArmJoints)
    throw std::invalid_argument("faults.arm_torque.joint = " + std::to_string(arm_torque.joint) +
                                ": must be a joint index 0..5 (j1..j6), or -1 for no fault");
  common::RequireNonNegative(arm_torque.from_s, "faults.arm_torque.from_s");
  if (!(arm_torque.torque_scale >= 0.0 && arm_torque.torque_scale < 1.0))
    throw std::invalid_argument("faults.arm_torque.torque_scale = " + std::to_string(arm_torque.torque_scale) +
                                ": must be in [0, 1) (the fraction of its torque the faulty actuator delivers)");
}

void SimParams::Validate() const {
  physics.Validate();
  faults.Validate();
  sensors.imu.Validate();
  sensors.wheel_encoders.Validate();
  sensors.arm_state.Validate();
  sensors.lidar.Validate();
  sensors.laser_distance.Validate();
  constexpr double kMaxSettleS = 10.0;   // the base comes to rest on its wheels in well under a second
  common::RequireInRange(settle_time_s, 0.0, kMaxSettleS, "settle_time_s");
  StepsPerSample(sensors.imu.rate_hz, physics.timestep_s, "sensors.imu.rate_hz");
  StepsPerSample(sensors.wheel_encoders.rate_hz, physics.timestep_s, "sensors.wheel_encoders.rate_hz");
  StepsPerSample(sensors.arm_state.rate_hz, physics.timestep_s, "sensors.arm_state.rate_hz");
}

SimRobot::SimRobot(const common::RobotModel& robot, const sim::DriveParams& drives,
                   std::shared_ptr<const AsBuiltWorld> world, const SimParams& params, const StartPose& start,
                   std::uint64_t seed)
    : world_(std::move(world)),
      params_(params),
      drives_(drives),
      rng_imu_(seed, "sim.imu"),
      rng_arm_(seed, "sim.arm_state"),
      rng_lidar_(seed, "sim.lidar"),
      rng_lds_(seed, "sim.laser_distance") {
  params_.Validate();
  const MjcfModel mjcf = BuildMjcf(robot, drives_, *world_, params_.physics);
  mjcf_ = mjcf.xml;
  physics_ = std::make_unique<Physics>(mjcf_);
  dt_ = physics_->timestep_s();
  const mjModel* m = physics_->model();

  base_body_ = physics_->BodyId(robot.links()[robot.root_link()].name);
  ee_body_ = physics_->BodyId("ee");
  lidar_body_ = physics_->BodyId("lidar");
  imu_body_ = physics_->BodyId("imu");
  marker_tip_body_ = physics_->BodyId("marker_tip");
  marker_joint_ = physics_->JointId("marker_spring");
  base_free_dof_ = m->jnt_dofadr[physics_->JointId("base_free")];
  for (int i = 0; i < hal::kNumWheels; ++i) {
    wheel_joint_[i] = physics_->JointId(kWheelJoints[i]);
    wheel_act_[i] = physics_->ActuatorId(kWheelJoints[i]);
  }
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    arm_joint_[j] = physics_->JointId(kArmJoints[j]);
    arm_act_[j] = physics_->ActuatorId(kArmJoints[j]);
    const auto& J = robot.joints()[robot.JointIndex(kArmJoints[j])];
    vel_limit_[j] = J.velocity_limit;
    torque_limit_[j] = J.effort_limit;
  }
  info_ = WacoHardwareInfo(robot, drives_, params_);
  info_.implementation = "sim";
  info_.command_timeout_s = params_.command_timeout_s;
  for (int i = 0; i < hal::kNumLaserSensors; ++i) lds_body_[i] = physics_->BodyId("lds_" + std::to_string(i));
  gyro_adr_ = physics_->SensorAdr("imu_gyro");
  accel_adr_ = physics_->SensorAdr("imu_accel");
  for (int b = 0; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    body_names_.push_back(name ? name : "");
    if (m->body_rootid[b] == base_body_) robot_bodies_.insert(b);
    if (body_names_.back().rfind("wheel_", 0) == 0) wheel_bodies_.insert(b);
    if (body_names_.back() == "marker" || body_names_.back() == "marker_tip") marker_bodies_.insert(b);
  }
  geom_names_.resize(m->ngeom);
  geom_is_floor_.assign(m->ngeom, false);
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    geom_names_[g] = name ? name : "geom_" + std::to_string(g);
    auto it = mjcf.world_geom_piece.find(geom_names_[g]);
    if (it != mjcf.world_geom_piece.end())
      geom_is_floor_[g] = world_->pieces()[it->second].kind == common::ComponentKind::kFloor;
  }

  // Start: level on the as-built floor, arm in its start posture, then settle.
  const double floor_z = world_->FloorHeight(start.x_m, start.y_m, start.floor_search_z_m).value_or(0.0);
  physics_->ResetBase(start.x_m, start.y_m, floor_z + 0.002, start.yaw_rad, start.arm_q_rad);
  ThrowIfStartCollides(start);
  q_ref_internal_ = start.arm_q_rad;
  arm_cmd_.mode = hal::ArmMode::kJointPosition;
  arm_cmd_.position_rad = start.arm_q_rad;
  warnings_at_start_ = MujocoWarningCount();
  const auto settle = static_cast<std::uint64_t>(std::llround(params_.settle_time_s / dt_));
  for (std::uint64_t k = 0; k < settle; ++k) {
    ApplyArmFirmware();
    physics_->Step();
  }

  imu_ = std::make_unique<ImuModel>(params_.sensors.imu, rng_imu_);
  encoders_ = std::make_unique<WheelEncoderModel>(params_.sensors.wheel_encoders);
  lidar_ = std::make_unique<Vlp16Model>(params_.sensors.lidar);
  lds_ = std::make_unique<LaserDistanceModel>(params_.sensors.laser_distance);
  imu_every_ = StepsPerSample(params_.sensors.imu.rate_hz, dt_, "sensors.imu.rate_hz");
  enc_every_ = StepsPerSample(params_.sensors.wheel_encoders.rate_hz, dt_, "sensors.wheel_encoders.rate_hz");
  arm_every_ = StepsPerSample(params_.sensors.arm_state.rate_hz, dt_, "sensors.arm_state.rate_hz");
}

SimRobot::~SimRobot() = default;

hal::Status SimRobot::Configure() {
  if (state_ == hal::LifecycleState::kActive) return hal::Status::kOk;
  state_ = hal::LifecycleState::kInactive;
  return hal::Status::kOk;
}

hal::Status SimRobot::Activate() {
  if (state_ == hal::LifecycleState::kUnconfigured) {
    last_error_ = "Activate() before Configure()";
    return hal::Status::kNotConfigured;
  }
  if (state_ != hal::LifecycleState::kActive) {
    activate_step_ = steps_;
    last_wheel_cmd_s_ = last_arm_cmd_s_ = 0.0;
    last_arrival_s_.fill(0.0);
  }
  state_ = hal::LifecycleState::kActive;
  return hal::Status::kOk;
}

hal::Status SimRobot::Deactivate() {
  wheel_cmd_.fill(0.0);
  arm_cmd_.mode = hal::ArmMode::kJointPosition;
  for (int j = 0; j < hal::kNumArmJoints; ++j) arm_cmd_.position_rad[j] = physics_->JointPosition(arm_joint_[j]);
  arm_cmd_.velocity_radps.fill(0.0);
  state_ = hal::LifecycleState::kInactive;
  return hal::Status::kOk;
}

hal::Status SimRobot::Read(hal::Readings& out) noexcept {
  out.Clear();
  if (state_ != hal::LifecycleState::kActive) {
    last_error_ = "Read() while not active";
    return hal::Status::kNotActive;
  }
  std::swap(out, ready_);
  ready_.Clear();
  out.t_s = Now();
  out.devices = Health(out.t_s);
  return hal::Status::kOk;
}

hal::DeviceStatuses SimRobot::Health(double t) const {
  hal::DeviceStatuses st{};
  if (mujoco_warnings() > 0) {
    // The simulated robot as a whole is broken: every device is at fault.
    for (auto& d : st) d = {hal::DeviceHealth::kFault, "simulation reported: " + LastMujocoWarning()};
    return st;
  }
  const auto& lim = params_.stale_after;
  const std::array<std::pair<hal::Device, double>, 4> streams = {
      {{hal::Device::kImu, lim.imu_s}, {hal::Device::kBase, lim.base_s},
       {hal::Device::kLidar, params_.sensors.lidar_enabled ? lim.lidar_s + 1.0 / params_.sensors.lidar.rate_hz : 0.0},
       {hal::Device::kArm, lim.arm_s}}};
  for (const auto& [dev, limit] : streams) {
    const double silent = t - last_arrival_s_[static_cast<int>(dev)];
    if (limit > 0 && silent > limit)
      st[static_cast<int>(dev)] = {hal::DeviceHealth::kStale, "nothing for " + std::to_string(silent) + " s"};
  }
  if (wheels_holding_ && st[static_cast<int>(hal::Device::kBase)].health == hal::DeviceHealth::kOk)
    st[static_cast<int>(hal::Device::kBase)] = {hal::DeviceHealth::kHolding, "no wheel command: wheels stopped"};
  if (arm_holding_ && st[static_cast<int>(hal::Device::kArm)].health == hal::DeviceHealth::kOk)
    st[static_cast<int>(hal::Device::kArm)] = {hal::DeviceHealth::kHolding, "no arm command: holding"};
  return st;
}

void SimRobot::ApplyWatchdog(double t) {
  const double timeout = params_.command_timeout_s;
  if (timeout <= 0) return;
  if (!wheels_holding_ && t - last_wheel_cmd_s_ > timeout + 1e-9) {
    wheels_holding_ = true;
    wheel_cmd_.fill(0.0);
  }
  if (!arm_holding_ && t - last_arm_cmd_s_ > timeout + 1e-9) {
    arm_holding_ = true;
    if (arm_cmd_.mode == hal::ArmMode::kTorque) {
      for (int j = 0; j < hal::kNumArmJoints; ++j) q_ref_internal_[j] = physics_->JointPosition(arm_joint_[j]);
      arm_cmd_.position_rad = q_ref_internal_;
      integral_.fill(0.0);
    }
    arm_cmd_.mode = hal::ArmMode::kJointPosition;
    arm_cmd_.velocity_radps.fill(0.0);
  }
}

hal::Status SimRobot::Write(const hal::Commands& c) noexcept {
  if (state_ != hal::LifecycleState::kActive) {
    last_error_ = "Write() while not active";
    return hal::Status::kNotActive;
  }
  const std::string why = hal::ValidateCommand(c, info_);
  if (!why.empty()) {
    last_error_ = why;
    return hal::Status::kInvalidCommand;
  }
  if (c.wheels) {
    wheel_cmd_ = c.wheels->velocity_radps;
    last_wheel_cmd_s_ = Now();
    wheels_holding_ = false;
  }
  if (c.arm) {
    last_arm_cmd_s_ = Now();
    arm_holding_ = false;
    if (c.arm->mode != arm_cmd_.mode && c.arm->mode == hal::ArmMode::kJointPosition) {
      // Bumpless switch into position mode: start from where the arm is.
      for (int j = 0; j < hal::kNumArmJoints; ++j) q_ref_internal_[j] = physics_->JointPosition(arm_joint_[j]);
      integral_.fill(0.0);
    }
    arm_cmd_ = *c.arm;
  }
  return hal::Status::kOk;
}

hal::Status SimRobot::TriggerLaserDistance(std::uint32_t& id) noexcept {
  if (state_ != hal::LifecycleState::kActive) {
    last_error_ = "TriggerLaserDistance() while not active";
    return hal::Status::kNotActive;
  }
  id = ++trigger_count_;
  pending_triggers_.push_back({Now() + params_.sensors.laser_distance.latency_s, id});
  return hal::Status::kOk;
}

hal::HardwareInfo SimRobot::Info() const { return info_; }

void SimRobot::ApplyArmFirmware() {
  mjData* d = physics_->data();
  const auto& ap = drives_.arm;
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    const double q = physics_->JointPosition(arm_joint_[j]);
    const double dq = physics_->JointVelocity(arm_joint_[j]);
    double tau = 0.0;
    if (arm_cmd_.mode == hal::ArmMode::kJointPosition) {
      // The firmware moves its internal reference toward the set-point no faster
      // than the joint's velocity limit.
      const double vmax = vel_limit_[j];
      const double gap = arm_cmd_.position_rad[j] - q_ref_internal_[j];
      const double step = std::clamp(gap, -vmax * dt_, vmax * dt_);
      q_ref_internal_[j] += step;
      const double v_ref = std::abs(gap) <= vmax * dt_ ? std::clamp(arm_cmd_.velocity_radps[j], -vmax, vmax) : step / dt_;
      const double e = q_ref_internal_[j] - q;
      const double ki = ap.position_ki_Nm_per_rads[j];
      integral_[j] += e * dt_;
      if (ki > 0) integral_[j] = std::clamp(integral_[j], -torque_limit_[j] / ki, torque_limit_[j] / ki);
      tau = ap.position_kp_Nm_per_rad[j] * e + ap.position_kd_Nms_per_rad[j] * (v_ref - dq) + ki * integral_[j] +
            physics_->JointBias(arm_joint_[j]);
    } else {
      tau = arm_cmd_.torque_Nm[j];
      q_ref_internal_[j] = q;
      integral_[j] = 0.0;
    }
    tau = std::clamp(tau, -torque_limit_[j], torque_limit_[j]);
    // An injected torque fault: the actuator delivers only a fraction (none) of it.
    if (j == params_.faults.arm_torque.joint && params_.faults.arm_torque.Active(Now()))
      tau *= params_.faults.arm_torque.torque_scale;
    d->ctrl[arm_act_[j]] = tau;
  }
  // Base motor controller: PI on wheel velocity, torque-limited, with anti-windup.
  const auto& wp = drives_.wheels;
  for (int i = 0; i < hal::kNumWheels; ++i) {
    const double ref = std::clamp(wheel_cmd_[i], -wp.max_velocity_radps, wp.max_velocity_radps);
    const double e = ref - physics_->JointVelocity(wheel_joint_[i]);
    const double unsat = wp.velocity_kp_Nm_per_radps * e + wp.velocity_ki_Nm_per_rad * (wheel_integral_[i] + e * dt_);
    if (std::abs(unsat) < wp.max_torque_Nm) wheel_integral_[i] += e * dt_;
    const double tau = wp.velocity_kp_Nm_per_radps * e + wp.velocity_ki_Nm_per_rad * wheel_integral_[i];
    d->ctrl[wheel_act_[i]] = std::clamp(tau, -wp.max_torque_Nm, wp.max_torque_Nm);
  }
}

namespace {
namespace profile = common::profile;
const profile::Section kPhysics("physics.mj_step");
const profile::Section kContacts("sim.contacts");
const profile::Section kImu("sensor.imu");
const profile::Section kEncoders("sensor.wheel_encoders");
const profile::Section kArm("sensor.arm_state");
const profile::Section kLidar("sensor.lidar");
const profile::Section kLaser("sensor.laser_distance");
}  // namespace

void SimRobot::Step() {
  const double t0 = Now();
  const Eigen::Isometry3d T_lidar0 = physics_->BodyPose(lidar_body_);
  mjData* d = physics_->data();
  const mjModel* m = physics_->model();
  // Dynamic obstacles follow their scripted paths (mocap bodies).
  for (std::size_t i = 0; i < world_->dynamic_obstacles().size(); ++i) {
    const auto& ob = world_->dynamic_obstacles()[i];
    const Eigen::Vector3d pose = ob.PoseAt(t0 + dt_);
    const int mocap = m->body_mocapid[physics_->BodyId("dyn_" + SanitizeName(ob.name))];
    d->mocap_pos[3 * mocap + 0] = pose.x();
    d->mocap_pos[3 * mocap + 1] = pose.y();
    d->mocap_pos[3 * mocap + 2] = 0.5 * ob.size_m.z();
    d->mocap_quat[4 * mocap + 0] = std::cos(0.5 * pose.z());
    d->mocap_quat[4 * mocap + 1] = 0.0;
    d->mocap_quat[4 * mocap + 2] = 0.0;
    d->mocap_quat[4 * mocap + 3] = std::sin(0.5 * pose.z());
  }
  if (state_ == hal::LifecycleState::kActive) ApplyWatchdog(t0);
  ApplyArmFirmware();
  {
    profile::Scope scope(kPhysics);
    physics_->Step();
  }
  ++steps_;
  {
    profile::Scope scope(kContacts);
    CheckContacts();
    CheckMarker();
  }
  if (state_ == hal::LifecycleState::kActive) SampleSensors(t0, T_lidar0);
}

void SimRobot::SampleSensors(double t0, const Eigen::Isometry3d& T_lidar0) {
  const double t = Now();
  const mjData* d = physics_->data();
  if (steps_ % imu_every_ == 0 && !InDropout(params_.sensors.imu.dropouts_s, t)) {
    profile::Scope scope(kImu);
    ImuTruth truth;
    truth.angular_velocity_radps = Eigen::Vector3d(d->sensordata + gyro_adr_);
    truth.specific_force_mps2 = Eigen::Vector3d(d->sensordata + accel_adr_);
    ready_.imu.push_back(imu_->Sample(t, truth, rng_imu_));
    ready_.imu.back().t_arrival_s = t;
    last_arrival_s_[static_cast<int>(hal::Device::kImu)] = t;
  } else if (steps_ % imu_every_ == 0) {
    // The bias keeps walking while no samples arrive.
    imu_->Sample(t, ImuTruth{}, rng_imu_);
  }
  if (steps_ % enc_every_ == 0 && !InDropout(params_.sensors.wheel_encoders.dropouts_s, t)) {
    profile::Scope scope(kEncoders);
    std::array<double, hal::kNumWheels> angle{};
    for (int i = 0; i < hal::kNumWheels; ++i) angle[i] = physics_->JointPosition(wheel_joint_[i]);
    ready_.wheel_encoders.push_back(encoders_->Sample(t, angle));
    ready_.wheel_encoders.back().t_arrival_s = t;
    last_arrival_s_[static_cast<int>(hal::Device::kBase)] = t;
  }
  if (steps_ % arm_every_ == 0 && !InDropout(params_.sensors.arm_state.dropouts_s, t)) {
    profile::Scope scope(kArm);
    ArmTruth truth;
    for (int j = 0; j < hal::kNumArmJoints; ++j) {
      truth.q_rad[j] = physics_->JointPosition(arm_joint_[j]);
      truth.dq_radps[j] = physics_->JointVelocity(arm_joint_[j]);
      truth.tau_Nm[j] = d->actuator_force[arm_act_[j]];
    }
    truth.position_mode = arm_cmd_.mode == hal::ArmMode::kJointPosition;
    ready_.arm = SampleArmState(params_.sensors.arm_state, t, truth, rng_arm_);
    ready_.arm->t_arrival_s = t;
    last_arrival_s_[static_cast<int>(hal::Device::kArm)] = t;
  }
  if (params_.sensors.lidar_enabled) {
    profile::Scope scope(kLidar);
    const auto start = std::chrono::steady_clock::now();
    std::vector<hal::LidarScan> done;
    lidar_->Advance(t0, t, T_lidar0, physics_->BodyPose(lidar_body_), *world_, rng_lidar_, done);
    for (auto& s : done) pending_scans_.push_back({s.t_end_s + params_.sensors.lidar.latency_s, std::move(s)});
    lidar_compute_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  for (auto it = pending_scans_.begin(); it != pending_scans_.end();) {
    if (it->arrival_s <= t + 1e-12) {
      it->scan.t_arrival_s = t;
      last_arrival_s_[static_cast<int>(hal::Device::kLidar)] = t;
      ready_.lidar_scans.push_back(std::move(it->scan));
      it = pending_scans_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto it = pending_triggers_.begin(); it != pending_triggers_.end();) {
    if (it->due_s > t + 1e-12) {
      ++it;
      continue;
    }
    if (!InDropout(params_.sensors.laser_distance.dropouts_s, t)) {
      profile::Scope scope(kLaser);
      hal::LaserDistanceReading r;
      r.t_s = t;
      r.t_arrival_s = t;
      r.trigger_id = it->id;
      for (int i = 0; i < hal::kNumLaserSensors; ++i)
        r.range_m[i] = lds_->Measure(i, physics_->BodyPose(lds_body_[i]), t, *world_, &rng_lds_);
      ready_.laser_distances.push_back(r);
    }
    it = pending_triggers_.erase(it);
  }
}

void SimRobot::ThrowIfStartCollides(const StartPose& start) {
  CheckContacts();   // on the pose ResetBase's mj_forward left
  if (!contacts_.empty()) {
    const ContactEvent& c = contacts_.front();
    char what[160];
    std::snprintf(what, sizeof(what), "(%.3f, %.3f) m, heading %.1f deg, puts the robot's %s into the world's %s",
                  start.x_m, start.y_m, start.yaw_rad * 180.0 / M_PI, c.robot_link.c_str(), c.world_geom.c_str());
    char depth[96];
    std::snprintf(depth, sizeof(depth), " (%.1f mm deep, %zu contact(s))", c.penetration_m * 1e3, contacts_.size());
    throw common::ConfigError(std::string("start: the pose ") + what + depth + ": start the robot on free floor");
  }
  active_contacts_.clear();
  min_clearance_m_.clear();   // the run measures its own from the first step
}

void SimRobot::CheckContacts() {
  const mjModel* m = physics_->model();
  const mjData* d = physics_->data();
  std::set<std::pair<int, int>> now;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    int g_robot = con.geom1, g_world = con.geom2;
    if (!robot_bodies_.count(m->geom_bodyid[g_robot])) std::swap(g_robot, g_world);
    const int b_robot = m->geom_bodyid[g_robot];
    if (!robot_bodies_.count(b_robot) || robot_bodies_.count(m->geom_bodyid[g_world])) continue;
    if (marker_bodies_.count(b_robot)) continue;
    if (wheel_bodies_.count(b_robot) && geom_is_floor_[g_world]) continue;
    if (con.dist > 0) {   // an inactive contact of the clearance probe: a distance, not a touch
      const auto it = min_clearance_m_.emplace(body_names_[b_robot], con.dist).first;
      it->second = std::min(it->second, static_cast<double>(con.dist));
      continue;
    }
    min_clearance_m_[body_names_[b_robot]] = 0.0;
    const auto key = std::make_pair(g_robot, g_world);
    now.insert(key);
    if (!active_contacts_.count(key)) {
      contacts_.push_back({Now(), body_names_[b_robot], geom_names_[g_world], -con.dist});
      spdlog::debug("contact: {} touches {} at t={:.3f}", body_names_[b_robot], geom_names_[g_world], Now());
    }
  }
  active_contacts_ = std::move(now);
}

void SimRobot::CheckMarker() {
  const double compression = physics_->JointPosition(marker_joint_);
  const double thr = drives_.marker.dot_threshold_m;
  if (!marker_pressed_ && compression >= thr) {
    marker_pressed_ = true;
    const Eigen::Isometry3d T = physics_->BodyPose(marker_tip_body_);
    const Eigen::Vector3d axis = T.linear().col(2);
    DotEvent dot;
    dot.t_s = Now();
    dot.p_building_m = T.translation();
    // The dot is where the tool axis meets the real surface near the tip.
    if (auto hit = world_->Cast(T.translation() - 0.03 * axis, axis, Now(), 0.0, 0.06, true)) {
      dot.p_building_m = T.translation() - 0.03 * axis + hit->range_m * axis;
      if (hit->component >= 0) dot.component = world_->mesh().components()[hit->component].name;
    }
    dots_.push_back(dot);
  } else if (marker_pressed_ && compression < 0.5 * thr) {
    marker_pressed_ = false;
  }
}

GroundTruth SimRobot::Truth() const {
  GroundTruth g;
  const mjData* d = physics_->data();
  g.t_s = Now();
  g.T_building_base = physics_->BodyPose(base_body_);
  g.T_building_ee = physics_->BodyPose(ee_body_);
  g.T_building_marker_tip = physics_->BodyPose(marker_tip_body_);
  g.T_building_lidar = physics_->BodyPose(lidar_body_);
  const mjtNum* v = d->qvel + base_free_dof_;
  g.v_building_base_mps = Eigen::Vector3d(v[0], v[1], v[2]);
  g.omega_building_base_radps = g.T_building_base.linear() * Eigen::Vector3d(v[3], v[4], v[5]);
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    g.arm_q_rad[j] = physics_->JointPosition(arm_joint_[j]);
    g.arm_dq_radps[j] = physics_->JointVelocity(arm_joint_[j]);
    g.arm_tau_Nm[j] = d->actuator_force[arm_act_[j]];
  }
  for (int i = 0; i < hal::kNumWheels; ++i) {
    g.wheel_angle_rad[i] = physics_->JointPosition(wheel_joint_[i]);
    g.wheel_velocity_radps[i] = physics_->JointVelocity(wheel_joint_[i]);
  }
  g.marker_compression_m = physics_->JointPosition(marker_joint_);
  g.arm_position_mode = arm_cmd_.mode == hal::ArmMode::kJointPosition;
  return g;
}

}  // namespace waco::sim
