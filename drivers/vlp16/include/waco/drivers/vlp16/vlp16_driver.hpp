#pragma once
// The Velodyne VLP-16 driver: receives the sensor's UDP data packets (and,
// optionally, its position packets), decodes them (vlp16_protocol.hpp) and
// assembles one hal::LidarScan per revolution (scan_assembler.hpp), stamped on
// the robot clock. docs/hil_wire.md is the contract; the same driver reads the
// device emulator (hil) and the sensor (hardware), only the endpoints differ.
//
// Threads: Start() opens the sockets and starts one I/O thread, which owns the
// sockets, the decoder and the assembler. Drain, Health, Counters, LastPosition
// may be called from any thread at any time; they never wait for I/O. Start and
// Stop belong to the owner's thread.
//
// Malformed datagrams (any size other than 1206 bytes, bad block flags, an
// azimuth or timestamp out of range) are counted in `malformed` and skipped;
// well-formed packets this driver does not read (dual return, another product),
// datagrams from another sender than Params::source_host, and late packets are
// counted in `dropped`; `gaps` counts the packets missing from the timestamps.
//
// Health: kOk while valid data packets arrive (and during the first
// stale_after_s after Start); kStale when none arrived for stale_after_s;
// kFault when the socket failed, or before Start / after Stop. The VLP-16
// reports no faults of its own in its packets.

#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "waco/common/posix_io.hpp"
#include "waco/drivers/clock.hpp"
#include "waco/drivers/vlp16/scan_assembler.hpp"
#include "waco/drivers/vlp16/vlp16_protocol.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::drivers::vlp16 {

inline constexpr int kDefaultDataPort = 2368;
inline constexpr int kDefaultPositionPort = 8308;

// A position packet as it arrived.
struct PositionReading {
  double t_arrival_s = 0.0;   // robot clock
  PositionPacket packet;
};

class Vlp16Driver {
 public:
  struct Params {
    // Where the data packets arrive (bound; port 0: any free port, see data_port()).
    // On the robot, the address of the interface the sensor is wired to (or 0.0.0.0).
    common::Endpoint data{"127.0.0.1", kDefaultDataPort};
    // Where the position packets arrive; std::nullopt: not listened to.
    std::optional<common::Endpoint> position = common::Endpoint{"127.0.0.1", kDefaultPositionPort};
    // Accept datagrams only from this IPv4 address ("" = from anyone), as the
    // ROS driver's device_ip.
    std::string source_host;
    double stale_after_s = 0.2;       // kStale without a valid data packet for this long
    double poll_timeout_s = 0.05;     // longest wait of one receive: how soon Stop() is noticed
    std::size_t max_queued_scans = 50;   // undrained scans beyond this drop the oldest (counted in dropped)
    ScanAssembler::Params assembler;
    void Validate() const;   // throws std::invalid_argument naming the field and value
  };

  // Does no I/O. `clock` must outlive the driver.
  Vlp16Driver(const Params& params, const RobotClock& clock);
  ~Vlp16Driver();   // Stop()
  Vlp16Driver(const Vlp16Driver&) = delete;
  Vlp16Driver& operator=(const Vlp16Driver&) = delete;

  // Binds the data (and position) socket, throwing std::runtime_error naming the
  // endpoint and the reason; then starts the I/O thread. The VLP-16 needs no
  // handshake: it streams by itself. Throws std::logic_error when already
  // running or when the robot clock has not been started. A stopped driver may
  // be started again (a fresh assembler; the counters keep counting).
  void Start();
  // Idempotent. The I/O thread notices within poll_timeout_s and is joined.
  void Stop();

  // The bound ports (the real ones when Params asked for port 0); 0 when not started
  // (or, for the position port, when disabled).
  int data_port() const { return data_port_.load(); }
  int position_port() const { return position_port_.load(); }

  hal::DeviceStatus Health(double now_s) const;
  // The data port's counters.
  LinkCountersSnapshot Counters() const;
  // The position port's counters (frames = position packets decoded).
  LinkCountersSnapshot PositionCounters() const;
  // The assembler's counters, as of the last packet.
  ScanAssembler::Counters AssemblerCounters() const;

  // Appends the scans completed since the last call, oldest first.
  void Drain(std::vector<hal::LidarScan>& out);
  // The last position packet, if any arrived since Start.
  std::optional<PositionReading> LastPosition() const;

 private:
  void Run();
  // false: the socket failed (the I/O thread ends).
  bool ReceiveData(std::vector<std::uint8_t>& buf, std::vector<hal::LidarScan>& completed);
  bool ReceivePositions(std::vector<std::uint8_t>& buf);
  void Publish(std::vector<hal::LidarScan>& completed);
  void Refuse(DecodeStatus status, long size);
  bool FromAcceptedSender(const common::Endpoint& from) const;
  void Fail(const std::string& what);

  Params params_;
  const RobotClock& clock_;
  common::UdpSocket data_socket_, position_socket_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<int> data_port_{0}, position_port_{0};

  LinkCounters counters_, position_counters_;
  std::atomic<double> t_started_s_{0.0};
  std::atomic<double> t_last_valid_s_{-1.0};   // arrival of the last valid data packet; < 0: none

  ScanAssembler assembler_;   // I/O thread only
  std::uint64_t own_dropped_ = 0;   // I/O thread only

  mutable std::mutex mutex_;   // guards what follows
  std::deque<hal::LidarScan> queue_;
  std::optional<PositionReading> last_position_;
  ScanAssembler::Counters assembler_counters_;
  std::string fault_;          // not empty: the link failed
  std::string last_reject_;    // why the last refused data datagram was refused
};

}  // namespace waco::drivers::vlp16
