#pragma once
// The Xsens MTi-100 IMU on a serial line (or the device emulator's
// pseudo-terminal), MT binary protocol as docs/hil_wire.md fixes it. Delivers
// hal::ImuSample in the `imu` (sensor) frame: specific_force_mps2 = the
// device's Acceleration, angular_velocity_radps = its RateOfTurn.
//
// Start() opens the line and configures the device on the calling thread:
//   GoToConfig (resent every command_timeout_s, up to command_retries times,
//   until GoToConfigAck), ReqDID -> DeviceID, SetOutputConfiguration
//   (PacketCounter and SampleTimeFine with every sample, Acceleration and
//   RateOfTurn at imu_rate_hz, StatusWord with every sample) -> its echo,
//   ReqConfiguration -> Configuration, GoToMeasurement -> ack.
// The commands after GoToConfig are sent up to kCommandAttempts times each. An
// Error answer throws naming the command and the code; silence throws naming
// the path and the command. Then an I/O thread parses the MTData2 stream.
//
// Time: t_s = SampleTimeFine mapped onto the robot clock by a ClockMapper
// (wrap 86400 s); t_arrival_s = clock.Now() when the bytes were read. A sample
// without SampleTimeFine gets t_s = t_arrival_s.
//
// Counters: bytes; frames = well-formed messages; checksum_failures; malformed
// = bytes skipped while resynchronizing plus MTData2 messages whose packets do
// not parse; dropped = well-formed messages not wanted (other MIDs, samples
// without Acceleration or RateOfTurn, samples beyond kMaxPendingSamples
// undrained); gaps = samples missing by the packet counter (uint16, wraps; a
// jump of half the range or more is taken for a device restart, not counted);
// sent = commands written.
//
// Health: kFault when the line is gone, when the last StatusWord has the
// self-test bit (0) clear or clipping bits (8-13) set (detail names the axes);
// kStale when no MTData2 came for stale_after_s (kOk in the first
// stale_after_s after Start); kFault "not started" before Start / after Stop.
//
// Threads: Start/Stop from the owning thread; Health, Counters, Drain from any.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "waco/common/posix_io.hpp"
#include "waco/drivers/clock.hpp"
#include "waco/drivers/xsens/xbus_protocol.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::drivers::xsens {

class MtiDriver {
 public:
  struct Params {
    std::string device_path;            // serial device or pseudo-terminal slave
    int baud = 921600;                  // 9600 ... 921600; a pty ignores it
    double imu_rate_hz = 250.0;         // output frequency of Acceleration and RateOfTurn (integer Hz)
    double stale_after_s = 0.05;
    double command_timeout_s = 0.1;     // wait for each answer
    int command_retries = 30;           // GoToConfig sends before giving up
    void Validate() const;
  };
  // Sends of each configuration command after GoToConfig (they are idempotent).
  static constexpr int kCommandAttempts = 3;
  // Samples kept for Drain; more are dropped (and counted) until someone drains.
  static constexpr std::size_t kMaxPendingSamples = 4096;

  MtiDriver(const Params& params, const RobotClock& clock);   // validates params, does no I/O
  ~MtiDriver();                                               // Stop()
  MtiDriver(const MtiDriver&) = delete;
  MtiDriver& operator=(const MtiDriver&) = delete;

  // Opens the line, configures the device (above), starts the I/O thread.
  // Throws std::runtime_error naming the path and what failed; std::logic_error
  // when already started.
  void Start();
  // Idempotent; the I/O thread notices within 0.1 s and is joined.
  void Stop();

  hal::DeviceStatus Health(double now_s) const;
  LinkCountersSnapshot Counters() const;
  // Appends the samples that arrived since the previous call, oldest first.
  void Drain(std::vector<hal::ImuSample>& out);

  // What the handshake read (valid after Start returned).
  std::uint32_t device_id() const { return device_id_; }
  const Configuration& configuration() const { return configuration_; }

 private:
  std::vector<OutputConfig> OutputList() const;
  void Handshake();
  Message Command(const std::vector<std::uint8_t>& bytes, std::uint8_t mid, int attempts);
  bool AwaitAnswer(std::uint8_t mid, double timeout_s, Message& answer);
  long ReadChunk(double timeout_s);
  void SyncParserCounters();
  void Run();
  void HandleMessage(const Message& m, double arrival_s);
  void HandleSample(const MtData2& d, double arrival_s);
  void CountGap(std::uint16_t counter);

  Params params_;
  const RobotClock& clock_;
  common::Stream line_;
  XbusParser parser_;                    // Start's thread during the handshake, then the I/O thread's
  XbusParserStats synced_{};             // parser stats already added to counters_
  ClockMapper mapper_;                   // I/O thread
  bool have_counter_ = false;            // I/O thread
  std::uint16_t last_counter_ = 0;       // I/O thread
  double last_read_arrival_s_ = 0.0;     // arrival of the bytes the parser holds
  std::uint32_t device_id_ = 0;
  Configuration configuration_;

  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> link_gone_{false};
  std::atomic<double> start_s_{0.0};
  std::atomic<double> last_sample_s_{-1.0};   // arrival of the last MTData2; < 0: none yet
  std::atomic<bool> have_status_{false};
  std::atomic<std::uint32_t> status_word_{0};
  LinkCounters counters_;

  mutable std::mutex mutex_;             // guards pending_ and link_error_
  std::vector<hal::ImuSample> pending_;
  std::string link_error_;
};

}  // namespace waco::drivers::xsens
