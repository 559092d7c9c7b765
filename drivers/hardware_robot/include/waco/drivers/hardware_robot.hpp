#pragma once
// HardwareRobot: Waco's five device drivers behind hal::RobotInterface. The same
// object serves the robot (`hardware`: device paths and addresses of the real
// devices) and the device emulator (`hil`: its pseudo-terminals and ports); only
// the endpoints in Params differ (docs/hil_wire.md, docs/hal_iface.md).
//
// Lifecycle: Configure() opens every link and runs each device's handshake
// (throws nothing: a failure is kDeviceError with LastError() naming the device,
// its endpoint and what did not answer); Activate() starts the robot clock at 0;
// Deactivate() commands zero wheel speed and an arm hold at its last angles (the
// links stay open, so the devices keep reporting). The destructor deactivates
// and stops the I/O threads.
//
// Time: the drivers stamp on a clock started at Configure(); Read() shifts every
// stamp so that 0 is Activate() (readings from before it are dropped).
// Threads: one caller at a time (the executor's); the drivers' I/O threads are
// synchronized inside them.

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>

#include "waco/drivers/arm_bridge/arm_bridge_driver.hpp"
#include "waco/drivers/clock.hpp"
#include "waco/drivers/laser_head/laser_head_driver.hpp"
#include "waco/drivers/roboteq/roboteq_driver.hpp"
#include "waco/drivers/vlp16/vlp16_driver.hpp"
#include "waco/drivers/xsens/mti_driver.hpp"
#include "waco/hal_iface/robot_interface.hpp"

namespace waco::drivers {

struct HardwareRobotParams {
  std::string implementation = "hardware";   // "hil" against the emulator
  vlp16::Vlp16Driver::Params lidar;
  xsens::MtiDriver::Params imu;
  roboteq::RoboteqDriver::Params base;
  laser_head::LaserHeadDriver::Params laser_head;
  arm_bridge::ArmBridgeDriver::Params arm;
  // What the stack must know to read the readings and keep to the limits (from
  // the URDF and drives.yaml; the application fills them).
  hal::HardwareInfo info;
  // A reading that arrives later than this after its measurement time marks its
  // device stale: a device (or the emulator) that falls behind delivers old
  // data at a normal rate, which arrival gaps alone do not show. Normal ages
  // over the wire are under 3 ms (docs/hil.md).
  double max_reading_age_s = 0.1;
  void Validate() const;
};

class HardwareRobot final : public hal::RobotInterface {
 public:
  explicit HardwareRobot(const HardwareRobotParams& params);
  ~HardwareRobot() override;

  hal::Status Configure() override;
  hal::Status Activate() override;
  hal::Status Deactivate() override;
  hal::Status Read(hal::Readings& out) noexcept override;
  hal::Status Write(const hal::Commands& commands) noexcept override;
  hal::Status TriggerLaserDistance(std::uint32_t& id) noexcept override;
  double Now() const noexcept override;
  hal::HardwareInfo Info() const override { return params_.info; }
  hal::LifecycleState State() const noexcept override { return state_; }
  std::string LastError() const override { return last_error_; }

  // The bound ports (port 0 in Params: chosen at Configure), for the emulator.
  int lidar_port() const { return lidar_->data_port(); }
  int arm_state_port() const { return arm_->state_port(); }
  // Per device: bytes, frames, checksum failures, malformed, dropped, gaps, sent.
  nlohmann::json LinkStats() const;

 private:
  void Shift(hal::Readings& r, double t0) const;
  void CheckAges(hal::Readings& r) const;
  HardwareRobotParams params_;
  RobotClock clock_;
  double t_activate_s_ = 0.0;   // on the drivers' clock
  bool activated_ = false;
  std::unique_ptr<vlp16::Vlp16Driver> lidar_;
  std::unique_ptr<xsens::MtiDriver> imu_;
  std::unique_ptr<roboteq::RoboteqDriver> base_;
  std::unique_ptr<laser_head::LaserHeadDriver> laser_;
  std::unique_ptr<arm_bridge::ArmBridgeDriver> arm_;
  hal::LifecycleState state_ = hal::LifecycleState::kUnconfigured;
  std::string last_error_;
  std::uint32_t trigger_count_ = 0;
  std::optional<hal::ArmJointState> last_arm_;
};

}  // namespace waco::drivers
