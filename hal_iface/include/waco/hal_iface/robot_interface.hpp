#pragma once
// The hardware-abstraction seam: the only view the stack has of a robot.
//
// Lifecycle (as ros2_control's SystemInterface): Configure -> Activate -> (Read/Write)*
// -> Deactivate (no finalized state: an implementation releases its devices in
// its destructor). Read and Write never throw; they return a status, and the caller
// decides what a failure means. An implementation owns its device (a simulator, a
// socket, a serial port); the stack owns nothing of it and holds it by reference.
//
// Implementations in this repository:
//   - sim::SimRobot            (sim/)        in-process MuJoCo world and sensor models, lockstep
//   - drivers::HardwareRobot   (drivers/)    the five device drivers, against the device
//                                            emulator (hil) or the robot's devices (hardware)
//   - hal::MockRobot           (hal_iface/)  mirrors commands into states, for unit tests
// The application picks the implementation (apps/, `waco run --robot`). See
// docs/hal_iface.md for the device-health policy and docs/hil_wire.md for the wire.
//
// Threads: one thread at a time calls an implementation (the executor's); an
// implementation with I/O threads of its own synchronizes with them inside.
// Every way out of a run (normal end, error, SIGINT/SIGTERM) calls Deactivate().

#include <cstdint>
#include <string>

#include "waco/hal_iface/types.hpp"

namespace waco::hal {

enum class Status {
  kOk,
  kNotConfigured,     // Read/Write before Configure/Activate
  kNotActive,
  kInvalidCommand,    // NaN/Inf or out-of-range set-point: rejected, previous command kept
  kDeviceError,       // the device reported a fault; see LastError()
};

const char* ToString(Status status);

enum class LifecycleState { kUnconfigured, kInactive, kActive };

class RobotInterface {
 public:
  RobotInterface() = default;
  RobotInterface(const RobotInterface&) = delete;
  RobotInterface& operator=(const RobotInterface&) = delete;
  virtual ~RobotInterface() = default;

  // Opens devices and checks they answer; kInactive on success.
  virtual Status Configure() = 0;
  // Starts streaming; the robot clock (Now()) starts at 0. kActive on success.
  virtual Status Activate() = 0;
  // Stops the base, holds the arm in position, stops streaming.
  virtual Status Deactivate() = 0;

  // Moves everything received since the last Read into `out` (cleared first).
  virtual Status Read(Readings& out) noexcept = 0;
  // Sends commands; invalid values are rejected with kInvalidCommand
  // (ValidateCommand against Info()) and the previous command stays in force.
  virtual Status Write(const Commands& commands) noexcept = 0;
  // Asks the laser head for one measurement of all three sensors; `id` is the
  // trigger id its LaserDistanceReading will carry (ids grow from 1).
  virtual Status TriggerLaserDistance(std::uint32_t& id) noexcept = 0;

  // Robot clock, seconds since Activate.
  virtual double Now() const noexcept = 0;
  virtual HardwareInfo Info() const = 0;
  virtual LifecycleState State() const noexcept = 0;
  // Human-readable description of the last non-kOk status.
  virtual std::string LastError() const = 0;
};

// Checks a command for NaN/Inf and against the limits in `info` (wheel speed,
// arm joint range in position mode, joint speed, joint torque in torque mode);
// returns an explanation naming the field, value and limit, or empty when valid.
std::string ValidateCommand(const Commands& commands, const HardwareInfo& info);

// The worst health among the devices (the order of DeviceHealth), and the
// first device that has it.
Device WorstDevice(const DeviceStatuses& devices);

}  // namespace waco::hal
