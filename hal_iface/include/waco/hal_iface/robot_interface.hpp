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
//   - sim::SimRobot     (sim/)        in-process MuJoCo world and sensor models
//   - hal::MockRobot    (hal_iface/)  mirrors commands into states, for unit tests
// An out-of-process or real-hardware implementation (hil, drivers) derives from
// RobotInterface, talks to its devices in Read/Write (or in its own threads,
// buffering samples between reads); the application picks the implementation
// (apps/). See docs/hal_iface.md.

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
  // Starts streaming; the clock starts at 0. kActive on success.
  virtual Status Activate() = 0;
  // Stops the base, holds the arm in position, stops streaming.
  virtual Status Deactivate() = 0;

  // Moves everything received since the last Read into `out` (cleared first).
  virtual Status Read(Readings& out) noexcept = 0;
  // Sends commands; invalid values are rejected with kInvalidCommand.
  virtual Status Write(const Commands& commands) noexcept = 0;

  // Robot clock, seconds since Activate.
  virtual double Now() const noexcept = 0;
  virtual HardwareInfo Info() const = 0;
  virtual LifecycleState State() const noexcept = 0;
  // Human-readable description of the last non-kOk status.
  virtual std::string LastError() const = 0;
};

// Checks a command for NaN/Inf; returns an explanation, or empty when valid.
std::string ValidateCommand(const Commands& commands);

}  // namespace waco::hal
