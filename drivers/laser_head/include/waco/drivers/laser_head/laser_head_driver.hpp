#pragma once
// The laser head: three distance sensors (lds_0..2, device ids 0..2) on one
// serial line or the device emulator's pseudo-terminal (docs/hil_wire.md, "Laser
// head"; the codec is laser_head_protocol.hpp).
//
// Trigger(id) queues a measurement. The I/O thread serves triggers one at a
// time, in order: it writes `s0g s1g s2g` at once and stamps the reading's t_s
// with the robot time of that write (the sensors measure when asked), then
// matches answers to sensors by their device id, in whatever order they come.
// When all three answered, the hal::LaserDistanceReading is delivered
// (t_arrival_s = arrival of the last answer; range_m[i] is std::nullopt for an
// error answer such as 255 "no return"). After answer_timeout_s it is delivered
// anyway with the silent sensors std::nullopt (t_arrival_s = the timeout), and
// each silent sensor gets `sNc` (stop / clear) so that it drops the request.
// Answers that arrive while no trigger is in flight, from an id other than 0..2,
// or twice for one trigger are counted dropped; garbage is counted malformed and
// the line resynchronizes at the next LF.
//
// Health: kOk while idle (no data is expected without a trigger); kStale after
// a trigger some sensor did not answer (detail names them) until a later
// trigger is answered by all three; kFault when a sensor answered an error that
// is not a measurement outcome (e.g. 252 out of temperature range, 203 invalid
// command) until a later trigger is answered without one, or when the line is
// gone (the thread then stops; Stop/Start to reopen).
//
// Threads: Start/Stop from the owner's thread; Trigger, Drain, Health, Counters
// from any thread (none blocks on I/O). Time is the robot clock.

#include <array>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "waco/drivers/clock.hpp"
#include "waco/drivers/io_thread.hpp"
#include "waco/drivers/laser_head/laser_head_protocol.hpp"
#include "waco/drivers/line_link.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::drivers::laser_head {

class LaserHeadDriver {
 public:
  struct Params {
    std::string device_path;                 // serial device or the emulator's pseudo-terminal
    int baud = 115200;                       // ignored by pseudo-terminals
    double answer_timeout_s = 0.5;           // per trigger, from the write of its requests
    std::size_t max_queued_triggers = 64;    // more waiting triggers: the oldest is dropped (counted)
    void Validate() const;                   // throws std::invalid_argument naming the field and value
  };

  // Validates `params`; does no I/O. `clock` must outlive the driver.
  LaserHeadDriver(const Params& params, const RobotClock& clock);
  ~LaserHeadDriver();   // Stop()
  LaserHeadDriver(const LaserHeadDriver&) = delete;
  LaserHeadDriver& operator=(const LaserHeadDriver&) = delete;

  // Opens the line (std::runtime_error naming the path) and starts the I/O
  // thread. There is no handshake: the head answers only measurements. A second
  // Start while running does nothing.
  void Start();
  // Idempotent; a trigger in flight and the queued ones are abandoned (not
  // delivered). The thread notices within 0.05 s and is joined.
  void Stop();

  hal::DeviceStatus Health(double now_s) const;
  LinkCountersSnapshot Counters() const;

  // Queues one measurement of all three sensors; its reading carries `trigger_id`
  // (queued before Start: served once started; dropped by Stop).
  void Trigger(std::uint32_t trigger_id);
  // Appends the readings delivered since the last call, in trigger order.
  void Drain(std::vector<hal::LaserDistanceReading>& out);

 private:
  struct InFlight {
    hal::LaserDistanceReading reading;
    std::array<bool, hal::kNumLaserSensors> answered{};
    std::array<int, hal::kNumLaserSensors> error_code{};   // 0: none
    int count = 0;
  };

  bool DiscardLines();
  void TakeAnswers(InFlight& f);
  bool Serve(std::uint32_t trigger_id);
  bool ClearSilent(const InFlight& f);
  void Publish(const InFlight& f);
  void Loop();

  const Params params_;
  const RobotClock& clock_;
  LinkCounters counters_;
  LineLink link_;              // the I/O thread's (Start's before it runs)
  IoThread io_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::uint32_t> queue_;
  std::vector<hal::LaserDistanceReading> readings_;
  std::string stale_;          // "" unless the last trigger had silent sensors
  std::string fault_;          // "" unless the last answered trigger had a sensor error
  bool started_ = false;
};

}  // namespace waco::drivers::laser_head
