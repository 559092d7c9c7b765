#pragma once
// The arm as the device emulator serves it: the Waco arm bridge (docs/hil_wire.md,
// "Arm"), two fixed 172-byte little-endian UDP frames at the arm's 100 Hz. A pure
// state machine: no I/O, no clock (time comes in as the simulated time t_s).
//
// Who does what: the emulator loop passes each datagram from the command port to
// OnDatagram(), calls Poll() every arm cycle with the simulated arm's state and
// hands what it returns to the simulated arm firmware, and sends EncodeState()
// of every simulated arm sample to the driver's state port.
//
// Commands: a frame is taken when its size, magic ("WAC1"), version (1), length
// field (172), CRC-32, mode byte (0 or 1) are right, every value is finite, and
// its sequence is newer than the last one taken (uint32, wrap-aware: newer when
// (seq - last) mod 2^32 is in 1..2^31-1; the first frame's sequence is taken as
// is). Hold: when no frame was taken for command_timeout_s (and before the first
// one), in emergency stop, or when a taken frame has the hold flag, the arm
// switches to joint-position mode at its current angles with zero velocity and
// torque, and the state frames carry the holding flag until the next command.
// The command frame's time (bytes 12-19) is not used.
//
// Threads: one (the emulator loop's); not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "waco/hal_iface/types.hpp"

namespace waco::emulator {

// CRC-32 as IEEE 802.3 (reflected polynomial 0xEDB88320, init and final xor
// 0xFFFFFFFF), table-based. Crc32Ieee("123456789") = 0xCBF43926.
std::uint32_t Crc32Ieee(const std::uint8_t* data, std::size_t n);

struct ArmBridgeDeviceParams {
  double command_timeout_s = 0.05;   // five cycles of the arm's 100 Hz without a taken command -> hold
  void Validate() const;             // throws std::invalid_argument naming the field and value
};

class ArmBridgeDevice {
 public:
  static constexpr std::size_t kFrameBytes = 172;
  using StateFrame = std::array<std::uint8_t, kFrameBytes>;

  explicit ArmBridgeDevice(const ArmBridgeDeviceParams& params);

  // A datagram from the driver at simulated time t_s; true when taken as the new
  // command, otherwise counted and dropped. Any bytes are accepted; never throws.
  bool OnDatagram(const std::uint8_t* data, std::size_t n, double t_s);

  // What the simulated arm firmware should follow at t_s, given the arm's current
  // state: the newly taken command (once), or a hold (joint-position mode at
  // `current`'s angles, zero velocity and torque; once, when the hold starts).
  // nullopt = keep the previous one.
  std::optional<hal::ArmCommand> Poll(double t_s, const hal::ArmJointState& current);

  bool holding() const { return holding_; }
  bool emergency_stop() const { return emergency_stop_; }
  // Fault injection: on = hold (at the next Poll) and set the e-stop flag;
  // command frames are refused until released. Released, the arm keeps holding
  // until a command is taken.
  void SetEmergencyStop(bool on);

  // The 172-byte state frame ("WAS1") for a simulated arm sample: sequence +1
  // per frame (the first is 0), arm time = round(s.t_s * 1e6) us (0 for
  // negative times), mode 0 joint position / 1 torque, flags bit 0 holding and
  // bit 1 emergency stop.
  StateFrame EncodeState(const hal::ArmJointState& s);

  struct Counters {
    std::uint64_t taken = 0;            // command frames taken
    std::uint64_t rejected = 0;         // wrong size, magic, version, length, CRC, mode or a non-finite value
    std::uint64_t stale_sequence = 0;   // well-formed but not newer than the last taken
    std::uint64_t estop_refused = 0;    // well-formed, refused in emergency stop
    std::uint64_t holds = 0;            // holds started
    std::uint64_t states_sent = 0;      // state frames encoded
  };
  const Counters& counters() const { return counters_; }

 private:
  ArmBridgeDeviceParams params_;
  bool any_taken_ = false;
  std::uint32_t last_sequence_ = 0;
  double last_taken_t_s_ = 0.0;
  std::optional<hal::ArmCommand> pending_;   // taken, not yet polled
  bool hold_requested_ = false;              // a taken frame had the hold flag
  bool holding_ = false;
  bool emergency_stop_ = false;
  std::uint32_t state_sequence_ = 0;
  Counters counters_;
};

}  // namespace waco::emulator
