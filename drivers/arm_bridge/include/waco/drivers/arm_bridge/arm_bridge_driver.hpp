#pragma once
// The arm through the Waco arm bridge (UDP; docs/hil_wire.md, "Arm"; the codec
// is arm_bridge_protocol.hpp).
//
// Start() binds the state port (`Params::state`; port 0 picks a free one, see
// state_port()) and starts the I/O thread, which receives the arm's 100 Hz
// state frames: each valid one with a newer sequence number becomes the latest
// hal::ArmJointState (t_s = the arm's time mapped to the robot clock by a
// ClockMapper, no wrap; t_arrival_s = when it arrived; position_mode = mode 0).
// Rejected frames are counted: a wrong size, magic, version, length field or
// mode as malformed, a wrong CRC as a checksum failure, an old or repeated
// sequence as dropped; a jump in the sequence counts the missing frames as gaps.
// A sequence that goes back together with the arm's time going back by more
// than 1 s is an arm restart: taken, and the clock mapping starts again.
//
// SetCommand() sends one command frame at once from the caller's thread
// (sequence + 1 from 1 at construction, time = robot clock in us, flags 0). The
// driver never repeats a command: the arm's own watchdog must see the stack stop.
//
// Health: kFault when the socket is gone, or the last send failed (no command
// endpoint, a send error); kStale when no state frame was taken for
// stale_after_s (kOk in the first stale_after_s after Start); then from the
// latest frame's flags: kEmergencyStop (bit 1), kFault naming joint limit /
// torque limit / fault (bits 2-4), kHolding (bit 0: no fresh command).
//
// Threads: Start/Stop from the owner's thread; everything else from any thread
// (none blocks on I/O; SetCommand only sends a datagram).

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "waco/common/posix_io.hpp"
#include "waco/drivers/arm_bridge/arm_bridge_protocol.hpp"
#include "waco/drivers/clock.hpp"
#include "waco/drivers/io_thread.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::drivers::arm_bridge {

class ArmBridgeDriver {
 public:
  struct Params {
    common::Endpoint state{"127.0.0.1", 0};     // bound by the driver: the arm sends state frames here
    common::Endpoint command{"127.0.0.1", 0};   // where the arm listens (port 0: not known yet, see SetCommandEndpoint)
    double stale_after_s = 0.05;                // five state frames at 100 Hz
    double clock_window_s = 2.0;                // ClockMapper window of the arm-time mapping
    void Validate() const;                      // throws std::invalid_argument naming the field and value
  };

  // Validates `params`; does no I/O. `clock` must outlive the driver.
  ArmBridgeDriver(const Params& params, const RobotClock& clock);
  ~ArmBridgeDriver();   // Stop()
  ArmBridgeDriver(const ArmBridgeDriver&) = delete;
  ArmBridgeDriver& operator=(const ArmBridgeDriver&) = delete;

  // Binds the state port (std::runtime_error naming the endpoint and reason) and
  // starts the I/O thread. No handshake (the arm streams on its own). A second
  // Start while running does nothing.
  void Start();
  // Idempotent; the thread notices within 0.05 s and is joined.
  void Stop();

  // The bound state port (0 before the first Start; a later Start binds it again).
  int state_port() const { return state_port_.load(); }
  // Where command frames go from now on (e.g. the port the emulator reported).
  void SetCommandEndpoint(const common::Endpoint& command);

  hal::DeviceStatus Health(double now_s) const;
  LinkCountersSnapshot Counters() const;

  // The latest state taken, if any since Start.
  std::optional<hal::ArmJointState> Latest() const;
  // Sets `out` to the latest state if one was taken since the last call;
  // otherwise leaves `out` as it is.
  void Drain(std::optional<hal::ArmJointState>& out);

  // Sends one command frame now (counted `sent`; a failed send is counted
  // dropped and shows in Health until a send succeeds).
  void SetCommand(const hal::ArmCommand& command);

 private:
  std::string Loop();
  void Take(const StateFrame& frame, double t_arrival_s);

  const Params params_;
  const RobotClock& clock_;
  common::UdpSocket state_socket_;   // read by the I/O thread only
  std::atomic<int> state_port_{0};
  ClockMapper mapper_;               // the I/O thread's
  bool have_sequence_ = false;       // the I/O thread's
  std::uint32_t last_sequence_ = 0;
  std::uint64_t last_arm_time_us_ = 0;
  IoThread io_;

  std::mutex send_mu_;               // SetCommand: the sequence and the sending socket
  common::UdpSocket command_socket_;
  common::Endpoint command_endpoint_;
  std::uint32_t sequence_ = 0;

  mutable std::mutex mu_;
  std::optional<hal::ArmJointState> latest_;
  bool fresh_ = false;               // latest_ not yet drained
  std::uint8_t flags_ = 0;           // of latest_
  double start_s_ = 0.0;
  double last_arrival_s_ = -1.0;     // < 0: nothing taken since Start
  std::string send_error_;
  bool started_ = false;

  LinkCounters counters_;
};

}  // namespace waco::drivers::arm_bridge
