#pragma once
// Decoded VLP-16 data packets -> one hal::LidarScan per revolution. Pure: no I/O,
// no clock of its own (the caller passes each packet's arrival time). One
// thread feeds it (the driver's I/O thread); not thread-safe.
//
// Time: a packet's timestamp (microseconds past the hour, of its first firing)
// is mapped to the robot clock with a drivers::ClockMapper (wrap 3600 s). The
// mapper is fed the time of the packet's last firing, since that is when the
// packet leaves the sensor (docs/hil_wire.md): the smallest arrival-minus-device
// offset is then the transport delay alone. Within a revolution every time comes
// from the device clock: t_start_s is the robot time of the revolution's first
// firing, t_offset_s and t_end_s follow from the device's firing times, so they
// are exact and monotone whatever the offset does.
//
// Revolutions: one ends where the block azimuth decreases (it wrapped past 0),
// at block granularity: the block whose azimuth is below its predecessor's
// starts the next revolution. Until the first wrap the sweep is partial and is
// discarded (unless Params::deliver_first_partial). A revolution that lasts
// longer than max_revolution_s (a stalled motor, a pause in the stream) is
// dropped and counted. Points with no return (distance 0) are not reported.
//
// Timestamps: a packet more than 1.5 packet periods (24 x 55.296 us) after the
// previous one is a gap; the packets missing are estimated from its length. A
// packet not after the previous one is late or repeated and is dropped (up to
// max_reorder_s back); further back the device clock restarted: the mapper and
// the revolution in progress start over.

#include <cstdint>
#include <vector>

#include "waco/drivers/clock.hpp"
#include "waco/drivers/vlp16/vlp16_protocol.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::drivers::vlp16 {

class ScanAssembler {
 public:
  struct Params {
    // The VLP-16 turns at 300..1200 rpm: a revolution takes at most 0.2 s.
    double max_revolution_s = 0.25;
    // A timestamp at most this far before the previous one is a late packet
    // (dropped); further back, the device clock restarted.
    double max_reorder_s = 0.5;
    // Sliding window of the device-clock offset (ClockMapper::Params::window_s).
    double clock_window_s = 2.0;
    // Deliver the sweep before the first wrap (a partial revolution) too.
    bool deliver_first_partial = false;
    void Validate() const;   // throws std::invalid_argument naming the field and value
  };

  struct Counters {
    std::uint64_t packets = 0;              // fed and used
    std::uint64_t gap_events = 0;           // timestamp steps over 1.5 packet periods
    std::uint64_t missing_packets = 0;      // packets those gaps stand for
    std::uint64_t out_of_order = 0;         // dropped: timestamp not after the previous one
    std::uint64_t clock_restarts = 0;       // timestamp jumped back more than max_reorder_s
    std::uint64_t scans = 0;                // revolutions delivered
    std::uint64_t revolutions_dropped = 0;  // over max_revolution_s, or cut by a clock restart
  };

  ScanAssembler() : ScanAssembler(Params()) {}
  explicit ScanAssembler(const Params& params);   // throws std::invalid_argument (Params::Validate)

  // Feeds one decoded packet that arrived at `t_arrival_s` (robot clock).
  // Appends the revolutions it completed to `out` (usually none, at most a few)
  // and returns how many.
  int Feed(const DataPacket& packet, double t_arrival_s, std::vector<hal::LidarScan>& out);

  const Counters& counters() const { return counters_; }
  const ClockMapper& clock() const { return mapper_; }
  // Points of the revolution in progress (0 when none is).
  std::size_t pending_points() const { return current_.points.size(); }

 private:
  // false: the packet is dropped (late or repeated).
  bool CheckTimestamp(std::uint32_t timestamp_us);
  void StartRevolution(double t_robot_s, double t_device_s);
  void DropRevolution();
  void FinishRevolution(double t_arrival_s, std::vector<hal::LidarScan>& out);

  Params params_;
  ClockMapper mapper_;
  Counters counters_;
  std::vector<FiringPoint> points_;   // of the packet being fed (reused)

  bool have_previous_ = false;
  std::uint32_t previous_timestamp_us_ = 0;
  int previous_block_azimuth_centideg_ = -1;   // -1: none since the (re)start

  bool in_revolution_ = false;
  hal::LidarScan current_;
  double start_device_s_ = 0.0;        // unwrapped device time of the revolution's first firing
  double last_firing_device_s_ = 0.0;  // ... of its last firing so far
  std::uint32_t next_sequence_ = 0;
  std::size_t last_scan_points_ = 0;   // to reserve the next one
};

}  // namespace waco::drivers::vlp16
