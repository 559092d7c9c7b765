#include "waco/drivers/hardware_robot.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

namespace waco::drivers {

using nlohmann::json;

void HardwareRobotParams::Validate() const {
  lidar.Validate();
  imu.Validate();
  base.Validate();
  laser_head.Validate();
  arm.Validate();
  if (!(max_reading_age_s > 0))
    throw std::invalid_argument("HardwareRobotParams.max_reading_age_s = " + std::to_string(max_reading_age_s) +
                                ": must be positive");
  if (!(info.wheel_encoder_ticks_per_rev > 0))
    throw std::invalid_argument("HardwareRobotParams.info.wheel_encoder_ticks_per_rev = " +
                                std::to_string(info.wheel_encoder_ticks_per_rev) + ": must be positive");
}

HardwareRobot::HardwareRobot(const HardwareRobotParams& params) : params_(params) {
  params_.Validate();
  lidar_ = std::make_unique<vlp16::Vlp16Driver>(params_.lidar, clock_);
  imu_ = std::make_unique<xsens::MtiDriver>(params_.imu, clock_);
  base_ = std::make_unique<roboteq::RoboteqDriver>(params_.base, clock_);
  laser_ = std::make_unique<laser_head::LaserHeadDriver>(params_.laser_head, clock_);
  arm_ = std::make_unique<arm_bridge::ArmBridgeDriver>(params_.arm, clock_);
  params_.info.implementation = params_.implementation;
  params_.info.command_timeout_s = params_.base.watchdog_s;
}

HardwareRobot::~HardwareRobot() {
  if (state_ == hal::LifecycleState::kActive) Deactivate();
  arm_->Stop();
  laser_->Stop();
  base_->Stop();
  imu_->Stop();
  lidar_->Stop();
}

hal::Status HardwareRobot::Configure() {
  if (state_ != hal::LifecycleState::kUnconfigured) return hal::Status::kOk;
  clock_.Start();
  // The sinks first (they bind the ports the devices send to), then the
  // request-answer devices with their handshakes.
  const std::pair<const char*, std::function<void()>> starts[] = {
      {"lidar", [&] { lidar_->Start(); }}, {"arm", [&] { arm_->Start(); }}, {"imu", [&] { imu_->Start(); }},
      {"base", [&] { base_->Start(); }},   {"laser_head", [&] { laser_->Start(); }}};
  for (const auto& [name, start] : starts) {
    try {
      start();
    } catch (const std::exception& e) {
      last_error_ = std::string(name) + ": " + e.what();
      return hal::Status::kDeviceError;
    }
  }
  state_ = hal::LifecycleState::kInactive;
  return hal::Status::kOk;
}

hal::Status HardwareRobot::Activate() {
  if (state_ == hal::LifecycleState::kUnconfigured) {
    last_error_ = "Activate() before Configure()";
    return hal::Status::kNotConfigured;
  }
  if (state_ == hal::LifecycleState::kActive) return hal::Status::kOk;
  t_activate_s_ = clock_.Now();
  activated_ = true;
  // What arrived before the clock's zero is not part of the run.
  hal::Readings discard;
  state_ = hal::LifecycleState::kActive;
  Read(discard);
  return hal::Status::kOk;
}

hal::Status HardwareRobot::Deactivate() {
  if (state_ != hal::LifecycleState::kActive) return hal::Status::kOk;
  base_->SetWheelCommand(hal::WheelVelocityCommand{});
  if (const auto a = arm_->Latest()) {
    hal::ArmCommand hold;
    hold.mode = hal::ArmMode::kJointPosition;
    hold.position_rad = a->position_rad;
    arm_->SetCommand(hold);
  }
  state_ = hal::LifecycleState::kInactive;
  return hal::Status::kOk;
}

double HardwareRobot::Now() const noexcept {
  // Keeps counting after Deactivate (a run's results are written then).
  return activated_ ? clock_.Now() - t_activate_s_ : 0.0;
}

void HardwareRobot::Shift(hal::Readings& r, double t0) const {
  auto keep = [t0](double t) { return t >= t0; };
  auto shift = [t0](auto& s) {
    s.t_s -= t0;
    s.t_arrival_s -= t0;
  };
  auto filter = [&](auto& v) {
    v.erase(std::remove_if(v.begin(), v.end(), [&](const auto& s) { return !keep(s.t_arrival_s); }), v.end());
    for (auto& s : v) shift(s);
  };
  filter(r.imu);
  filter(r.wheel_encoders);
  filter(r.laser_distances);
  r.lidar_scans.erase(std::remove_if(r.lidar_scans.begin(), r.lidar_scans.end(),
                                     [&](const hal::LidarScan& s) { return !keep(s.t_start_s); }),
                      r.lidar_scans.end());
  for (auto& s : r.lidar_scans) {
    s.t_start_s -= t0;
    s.t_end_s -= t0;
    s.t_arrival_s -= t0;
  }
  if (r.arm && keep(r.arm->t_arrival_s)) {
    shift(*r.arm);
  } else {
    r.arm.reset();
  }
}

hal::Status HardwareRobot::Read(hal::Readings& out) noexcept {
  out.Clear();
  if (state_ != hal::LifecycleState::kActive) {
    last_error_ = "Read() while not active";
    return hal::Status::kNotActive;
  }
  const double now = clock_.Now();
  lidar_->Drain(out.lidar_scans);
  imu_->Drain(out.imu);
  base_->Drain(out.wheel_encoders);
  laser_->Drain(out.laser_distances);
  arm_->Drain(out.arm);
  Shift(out, t_activate_s_);
  if (out.arm) last_arm_ = out.arm;
  out.t_s = now - t_activate_s_;
  out.devices[static_cast<int>(hal::Device::kImu)] = imu_->Health(now);
  out.devices[static_cast<int>(hal::Device::kBase)] = base_->Health(now);
  out.devices[static_cast<int>(hal::Device::kLidar)] = lidar_->Health(now);
  out.devices[static_cast<int>(hal::Device::kArm)] = arm_->Health(now);
  out.devices[static_cast<int>(hal::Device::kLaserHead)] = laser_->Health(now);
  CheckAges(out);
  return hal::Status::kOk;
}

void HardwareRobot::CheckAges(hal::Readings& r) const {
  auto mark = [&](hal::Device d, double age_s) {
    hal::DeviceStatus& st = r.devices[static_cast<int>(d)];
    if (age_s <= params_.max_reading_age_s || st.health != hal::DeviceHealth::kOk) return;
    st = {hal::DeviceHealth::kStale, "readings arrive " + std::to_string(age_s) + " s after their measurement (over " +
                                         std::to_string(params_.max_reading_age_s) + " s): the device lags"};
  };
  double imu = 0, enc = 0, lidar = 0;
  for (const auto& s : r.imu) imu = std::max(imu, s.t_arrival_s - s.t_s);
  for (const auto& s : r.wheel_encoders) enc = std::max(enc, s.t_arrival_s - s.t_s);
  for (const auto& s : r.lidar_scans) lidar = std::max(lidar, s.t_arrival_s - s.t_end_s);
  mark(hal::Device::kImu, imu);
  mark(hal::Device::kBase, enc);
  mark(hal::Device::kLidar, lidar);
  if (r.arm) mark(hal::Device::kArm, r.arm->t_arrival_s - r.arm->t_s);
}

hal::Status HardwareRobot::Write(const hal::Commands& c) noexcept {
  if (state_ != hal::LifecycleState::kActive) {
    last_error_ = "Write() while not active";
    return hal::Status::kNotActive;
  }
  const std::string why = hal::ValidateCommand(c, params_.info);
  if (!why.empty()) {
    last_error_ = why;
    return hal::Status::kInvalidCommand;
  }
  if (c.wheels) base_->SetWheelCommand(*c.wheels);
  if (c.arm) arm_->SetCommand(*c.arm);
  return hal::Status::kOk;
}

hal::Status HardwareRobot::TriggerLaserDistance(std::uint32_t& id) noexcept {
  if (state_ != hal::LifecycleState::kActive) {
    last_error_ = "TriggerLaserDistance() while not active";
    return hal::Status::kNotActive;
  }
  id = ++trigger_count_;
  laser_->Trigger(id);
  return hal::Status::kOk;
}

json HardwareRobot::LinkStats() const {
  auto j = [](const LinkCountersSnapshot& c) {
    return json{{"bytes", c.bytes},   {"frames", c.frames}, {"checksum_failures", c.checksum_failures},
                {"malformed", c.malformed}, {"dropped", c.dropped}, {"gaps", c.gaps}, {"sent", c.sent}};
  };
  return {{"lidar", j(lidar_->Counters())},
          {"imu", j(imu_->Counters())},
          {"base", j(base_->Counters())},
          {"laser_head", j(laser_->Counters())},
          {"arm", j(arm_->Counters())}};
}

}  // namespace waco::drivers
