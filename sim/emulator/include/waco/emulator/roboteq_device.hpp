#pragma once
// The base's motor controller as the device emulator serves it: a Roboteq-style
// ASCII command interpreter (docs/hil_wire.md, "Base"). A pure state machine: it
// does no I/O and reads no clock. The emulator loop feeds it the bytes the
// driver wrote to the pseudo-terminal with the simulated time they arrived at,
// writes back the bytes it returns, gives it the simulated wheel state for the
// queries, and drives the simulated wheels with Command().
//
// Wiring (Waco's): motor channel 1 = left pair (front_left, rear_left), channel 2
// = right pair; encoder inputs 1..4 = front_left, front_right, rear_left,
// rear_right (the hal's wheel order).
//
// Lines: a command ends with CR; LF is ignored; an answer ends with CR. While
// echo is on (at start) the line is echoed (with its CR) before the answer. A
// line longer than kMaxLineBytes without CR is discarded (no echo, no answer)
// up to the next CR and counted as garbage; a line with bytes that are not
// printable ASCII is answered `-` and counted as garbage; an empty line is
// ignored. Command names are case-insensitive; tokens are separated by spaces.
// The numeric forms (`!$00 ch v`, `?$03 ch`) are not implemented: answered `-`.
//
// Watchdog: trips when the last accepted `!G` (any channel) is older than the
// watchdog period (`^RWD ms`, start value Params::watchdog_s, 0 = off), and
// before the first `!G`; a tripped watchdog zeroes both set-points, which stay
// zero until the next `!G` of each channel. `!EX` (or SetEmergencyStop) zeroes
// them too and refuses `!G` until `!MG`.
//
// Threads: one (the emulator loop's); not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "waco/emulator/line_buffer.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::emulator {

struct RoboteqDeviceParams {
  // `!G ch 1000` commands this wheel speed (drives.yaml wheels.max_velocity_radps).
  double max_wheel_speed_radps = 6.0;
  // Command watchdog period at power-on (the contract's 200 ms); 0 = off.
  double watchdog_s = 0.2;
  void Validate() const;   // throws std::invalid_argument naming the field and value
};

class RoboteqDevice {
 public:
  static constexpr std::size_t kMaxLineBytes = 64;   // longer lines are discarded
  static constexpr int kCommandLimit = 1000;          // !G range -1000..1000
  static constexpr int kMaxWatchdogMs = 65000;        // ^RWD range 0..65000
  static constexpr unsigned kFaultEmergencyStop = 1u << 4;   // ?FF bit 4
  static constexpr const char* kFirmwareId = "Roboteq v2.0 Waco twin emulator";

  explicit RoboteqDevice(const RoboteqDeviceParams& params);

  // Bytes from the driver at simulated time t_s; answers (and the echo while
  // echo is on) are appended to `out`. Any bytes are accepted; never throws.
  void OnBytes(const std::uint8_t* data, std::size_t n, double t_s, std::vector<std::uint8_t>& out);

  // The simulated state queries answer from: cumulative encoder ticks (4 wheels,
  // contract order) and wheel speeds (rad/s, positive forward).
  void SetState(const std::array<std::int64_t, 4>& ticks, const std::array<double, 4>& wheel_velocity_radps);

  // The wheel set-points (rad/s) the drive follows at t_s: channel 1's to
  // front_left and rear_left, channel 2's to the right pair; zero in emergency
  // stop or while the watchdog is tripped.
  hal::WheelVelocityCommand Command(double t_s) const;

  bool emergency_stop() const { return emergency_stop_; }
  bool watchdog_tripped(double t_s) const;
  bool echo() const { return echo_; }
  double watchdog_s() const { return watchdog_s_; }
  // Fault injection (as the hardware e-stop button): on = as `!EX`, off = as `!MG`.
  void SetEmergencyStop(bool on);

  struct Counters {
    std::uint64_t lines = 0;      // complete lines taken (not the discarded overlong ones)
    std::uint64_t commands = 0;   // lines answered `+` or with a value
    std::uint64_t refused = 0;    // printable lines answered `-`
    std::uint64_t garbage = 0;    // overlong lines, and lines with non-printable bytes
  };
  const Counters& counters() const { return counters_; }

 private:
  // The answer to one complete line (without CR), "-" when refused.
  std::string Execute(const std::string& line, double t_s);
  std::string ExecuteMotorCommand(const std::vector<std::string>& tokens, double t_s);
  std::string ExecuteQuery(const std::vector<std::string>& tokens) const;
  std::string ExecuteConfig(const std::vector<std::string>& tokens);
  void TakeLine(const std::string& line, double t_s, std::vector<std::uint8_t>& out);

  RoboteqDeviceParams params_;
  LineBuffer lines_{kMaxLineBytes, LineBuffer::Ending::kCr};
  bool echo_ = true;
  bool emergency_stop_ = false;
  double watchdog_s_ = 0.0;
  bool any_go_ = false;       // a !G was accepted
  double last_go_t_s_ = 0.0;
  std::array<int, 2> go_value_{};   // per channel, -1000..1000
  std::array<std::int64_t, 4> ticks_{};
  std::array<double, 4> wheel_velocity_radps_{};
  Counters counters_;
};

}  // namespace waco::emulator
