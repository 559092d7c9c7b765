#pragma once
// The base's motor controller (Roboteq-style, ASCII over a serial line or the
// device emulator's pseudo-terminal; docs/hil_wire.md, "Base").
//
// Start() opens the line and configures the controller: `^ECHOF 1` (echo off;
// the controller starts with echo on, so its first answer follows the echoed
// line) and `^RWD <watchdog ms>` (the controller stops the motors when no `!G`
// came for that long), each answered `+`. Then one I/O thread talks to the
// controller, one request in flight at a time (a half-duplex controller answers
// in order), each waiting at most `answer_timeout_s` for its answer:
//   - a queued wheel command first: `!G 1 v` (left: mean of front_left and
//     rear_left) then `!G 2 v` (right), v = round(1000 w / max_wheel_speed_radps)
//     clamped to +-1000, both before the next query;
//   - `?C` at encoder_rate_hz -> hal::WheelEncoderSample (ticks in the hal's wheel
//     order = encoder inputs 1..4), t_s = midpoint of the request's write and the
//     answer's arrival (the controller has no clock), t_arrival_s = arrival;
//   - `?FF` at fault_poll_hz -> health.
// Echoed lines are skipped, garbage and answers that do not fit the request in
// flight (a late answer after a timeout) are counted and skipped; the line
// resynchronizes at the next CR.
//
// Health: kFault "link lost ..." when the line is gone (the thread then stops;
// Stop/Start to reopen); kStale when no encoder answer came for stale_after_s
// (kOk in the first stale_after_s after Start); kEmergencyStop when `?FF` has
// bit 4; kFault naming the flags for any other bit; kFault when the controller
// refused the last wheel command with `-` (until one is accepted). The Roboteq
// reports no watchdog stop, so this driver never reports kHolding.
//
// Threads: Start/Stop from the owner's thread; SetWheelCommand, Drain, Health,
// Counters from any thread (none blocks on I/O). Time is the robot clock.

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "waco/drivers/clock.hpp"
#include "waco/drivers/io_thread.hpp"
#include "waco/drivers/line_link.hpp"
#include "waco/drivers/roboteq/roboteq_protocol.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::drivers::roboteq {

class RoboteqDriver {
 public:
  struct Params {
    std::string device_path;             // serial device or the emulator's pseudo-terminal
    int baud = 115200;                   // 8N1 (ignored by pseudo-terminals)
    double max_wheel_speed_radps = 6.0;  // drives.yaml wheels.max_velocity_radps: the speed of v = 1000
    double encoder_rate_hz = 100.0;      // `?C` polling rate
    double fault_poll_hz = 10.0;         // `?FF` polling rate
    double watchdog_s = 0.2;             // sent as `^RWD <ms>` (0: off), 0..65 s
    double answer_timeout_s = 0.05;      // per request, in operation
    double handshake_timeout_s = 0.5;    // per configuration command in Start()
    double stale_after_s = 0.1;          // no encoder answer for this long -> kStale
    void Validate() const;               // throws std::invalid_argument naming the field and value
  };

  // Validates `params`; does no I/O. `clock` must outlive the driver.
  RoboteqDriver(const Params& params, const RobotClock& clock);
  ~RoboteqDriver();   // Stop()
  RoboteqDriver(const RoboteqDriver&) = delete;
  RoboteqDriver& operator=(const RoboteqDriver&) = delete;

  // Opens the line, configures the controller (throws std::runtime_error naming
  // the path and what did not answer or was refused), starts the I/O thread.
  // A second Start while running does nothing.
  void Start();
  // Idempotent. A wheel command still queued is sent first (so SetWheelCommand
  // of zeros then Stop stops the base); the thread is joined within about
  // 2 answer_timeout_s + 0.05 s.
  void Stop();

  hal::DeviceStatus Health(double now_s) const;
  LinkCountersSnapshot Counters() const;
  std::uint64_t answer_timeouts() const { return timeouts_.load(); }   // requests without an answer in time

  // Queues a wheel command; a newer one replaces one not yet sent (one queued
  // before Start is sent once started).
  void SetWheelCommand(const hal::WheelVelocityCommand& command);
  // Appends the encoder samples that arrived since the last call (at most the
  // last kMaxBufferedSamples are kept between calls; older ones are counted dropped).
  void Drain(std::vector<hal::WheelEncoderSample>& out);

  static constexpr std::size_t kMaxBufferedSamples = 10000;

 private:
  enum class Expect { kAck, kEncoders, kFaults };
  struct Reply {
    bool answered = false;
    Answer answer;
    double t_write_s = 0.0, t_arrival_s = 0.0;
  };

  bool Transact(const std::string& request, Expect expect, double timeout_s, Reply& reply);
  bool TakeLine(Expect expect, Reply& reply);
  void DiscardLines();
  void Handshake(const std::string& request);
  void Loop();
  bool SendMotorCommand(const std::array<int, 2>& values);
  bool PollEncoders();
  bool PollFaults();

  const Params params_;
  const RobotClock& clock_;
  LinkCounters counters_;
  std::atomic<std::uint64_t> timeouts_{0};
  LineLink link_;                // the I/O thread's (Start's before it runs)
  IoThread io_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::optional<std::array<int, 2>> pending_;   // motor values for channels 1 and 2
  std::vector<hal::WheelEncoderSample> samples_;
  double start_s_ = 0.0;
  double last_sample_s_ = -1.0;   // < 0: none since Start
  std::uint8_t fault_flags_ = 0;
  std::string refused_;           // the last refused command, "" once one is accepted
  bool started_ = false;          // Health: between Start and Stop
};

}  // namespace waco::drivers::roboteq
