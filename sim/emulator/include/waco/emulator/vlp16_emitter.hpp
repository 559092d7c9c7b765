#pragma once
// The Velodyne VLP-16 as the device emulator serves it: turns the simulator's
// LiDAR sweeps (sim::Vlp16Model) into the sensor's 1206-byte UDP data packets at
// the real timing, and makes its 512-byte position packets (docs/hil_wire.md,
// "Velodyne VLP-16"). Pure and deterministic: no I/O, no clock, no randomness;
// the emulator loop sends the packets it returns to the data and position ports.
//
// Firings: the model fires firing sequence g (counted from 0 since simulated
// time 0, contiguous across sweeps) at t = g * firing_period_s; sweep `sequence`
// holds g = sequence * firings_per_revolution + k, k = 0 .. firings_per_revolution - 1.
// Packet P carries firings 24 P .. 24 P + 23 (block b = firings 24 P + 2 b and
// 24 P + 2 b + 1) and leaves once all of them fired, i.e. once
// (24 P + 23) * firing_period_s < t_now_s. When firings_per_revolution is not a
// multiple of 24 (1808 at the real timing) a packet spans two sweeps: its
// firings are buffered until the later sweep has been fed.
//
// Per packet (little-endian):
//  - block azimuth: the clockwise azimuth of the block's first firing, laser 0,
//    omega * k * firing_period_s with omega = 2 pi rate_hz and k the firing's
//    index within its own sweep (so it wraps to 0 at every sweep start, as the
//    simulator's beam pattern does), in 0.01 deg rounded, mod 36000;
//  - record: distance = |point| in 2 mm units rounded (0 = no return: a firing or
//    laser without a point), reflectivity = intensity rounded, clamped 0..255;
//  - timestamp: (time of firing 24 P + clock_offset_s) in microseconds, rounded,
//    mod 3600e6 (microseconds past the hour of the device clock);
//  - bytes 1204, 1205: 0x37 (strongest return), 0x22 (VLP-16).
//
// Points are mapped to (firing, laser) by their ring (laser = the firing-order
// id of the ring) and t_offset_s (k = round((t_offset_s - laser *
// laser_spacing_s) / firing_period_s)); no geometry is recomputed but the range.
//
// Gaps: a sweep that is never fed (a simulated dropout, or the sweeps before the
// first one fed) yields no returns; a packet all of whose firings lie in sweeps
// never fed is not sent at all (the driver sees a gap, as with lost datagrams),
// one that only partly does is sent with distance 0 there.
//
// Threads: one (the emulator loop's); not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "waco/hal_iface/types.hpp"

namespace waco::emulator {

// Must match the sim::Vlp16Params the simulator's model runs with.
struct Vlp16EmitterParams {
  double rate_hz = 10.0;                // revolutions per second (600 rpm)
  double firing_period_s = 55.296e-6;   // between firing sequences (the real timing)
  double laser_spacing_s = 2.304e-6;    // between consecutive lasers of a firing sequence
  double clock_offset_s = 3590.0;       // device clock = simulated time + this (hour wrap 10 s into a run)
  void Validate() const;                // throws std::invalid_argument naming the field and value
};

inline constexpr std::size_t kVlp16DataPacketBytes = 1206;
inline constexpr std::size_t kVlp16PositionPacketBytes = 512;
using Vlp16Packet = std::array<std::uint8_t, kVlp16DataPacketBytes>;
using Vlp16PositionPacket = std::array<std::uint8_t, kVlp16PositionPacketBytes>;

class Vlp16Emitter {
 public:
  // Data packet layout (the manual's, docs/hil_wire.md).
  static constexpr int kBlocksPerPacket = 12;
  static constexpr int kFiringsPerBlock = 2;
  static constexpr int kFiringsPerPacket = kBlocksPerPacket * kFiringsPerBlock;   // 24
  static constexpr int kLasers = hal::kNumLidarRings;                              // 16
  static constexpr std::size_t kBlockBytes = 100;
  static constexpr std::size_t kRecordBytes = 3;
  static constexpr std::size_t kBlockFlagOffset = 0;       // within a block: FF EE
  static constexpr std::size_t kBlockAzimuthOffset = 2;    // uint16, 0.01 deg
  static constexpr std::size_t kBlockRecordsOffset = 4;    // 32 records
  static constexpr std::size_t kTimestampOffset = 1200;    // uint32, us past the hour
  static constexpr std::size_t kReturnModeOffset = 1204;
  static constexpr std::size_t kProductIdOffset = 1205;
  static constexpr std::uint8_t kBlockFlag0 = 0xFF, kBlockFlag1 = 0xEE;
  static constexpr std::uint8_t kReturnModeStrongest = 0x37;
  static constexpr std::uint8_t kProductIdVlp16 = 0x22;
  static constexpr double kDistanceUnit_m = 0.002;
  static constexpr double kAzimuthUnitsPerRevolution = 36000.0;   // 0.01 deg
  static constexpr double kMicrosecondsPerHour = 3600e6;
  // Position packet layout.
  static constexpr std::size_t kPositionTimestampOffset = 198;   // uint32, us past the hour
  static constexpr std::size_t kPositionPpsOffset = 202;         // 0: no PPS
  static constexpr std::size_t kPositionNmeaOffset = 206;        // $GPRMC ... \r\n, then zeros

  explicit Vlp16Emitter(const Vlp16EmitterParams& params);   // validates params

  // `sweep`: a simulated sweep, growing (the loop passes the in-progress sweep
  // after every physics step) or complete; sweeps are passed in order of
  // `sequence`, each possibly many times as it grows (the points already
  // consumed, by count, are skipped; a sweep older than the newest one fed is
  // ignored). `firings_per_revolution`: the model's (FiringsPerRevolution()).
  // Appends, in order, every data packet whose 24 firing sequences all fired
  // before t_now_s (the simulator fires every firing with t < t_now_s during a
  // step) and whose sweeps have been fed. Throws std::invalid_argument when
  // firings_per_revolution < 1; malformed points (a ring > 15, a time offset
  // outside the sweep, a firing already sent) are counted and skipped.
  void Feed(const hal::LidarScan& sweep, int firings_per_revolution, double t_now_s,
            std::vector<Vlp16Packet>& packets);

  // The 512-byte position packet for simulated time t_s (device clock = t_s +
  // clock_offset_s): timestamp, PPS status 0 (none), and a void `$GPRMC` sentence
  // carrying the device clock's time of day (no fix, no date).
  Vlp16PositionPacket PositionPacket(double t_s) const;

  std::uint64_t packets_emitted() const { return packets_emitted_; }
  // Points skipped: ring out of range, time offset outside the sweep, or a firing
  // whose packet was already sent.
  std::uint64_t points_rejected() const { return points_rejected_; }
  // Packets skipped because all their firings lie in sweeps never fed.
  std::uint64_t packets_skipped() const { return packets_skipped_; }

 private:
  struct Record {
    std::uint16_t distance_2mm = 0;
    std::uint8_t reflectivity = 0;
  };
  struct Firing {
    std::array<Record, hal::kNumLidarRings> records{};   // by laser id
  };
  struct FiringRange {
    std::uint64_t begin = 0, end = 0;   // global firing indices [begin, end)
  };

  void StartSweep(const hal::LidarScan& sweep, std::uint64_t first_firing);
  void PruneFedSweeps();
  bool AnyFiringFed(std::uint64_t begin, std::uint64_t end) const;
  void Consume(const hal::LidarScan& sweep);
  void EmitReady(double t_now_s, std::vector<Vlp16Packet>& packets);
  Firing& FiringAt(std::uint64_t g);
  void Encode(std::uint64_t packet, Vlp16Packet& out) const;
  std::uint16_t AzimuthOf(std::uint64_t g) const;
  std::uint32_t MicrosecondsPastHour(double t_s) const;

  Vlp16EmitterParams params_;
  std::uint64_t per_rev_ = 0;          // firings per revolution of the sweeps fed
  bool started_ = false;               // a sweep has been fed
  std::uint32_t sequence_ = 0;         // the newest sweep fed
  std::size_t consumed_ = 0;           // points of it already taken
  std::uint64_t next_packet_ = 0;      // the next packet to send
  std::deque<FiringRange> fed_sweeps_; // the sweeps fed that reach 24 * next_packet_ or later, in order
  std::deque<Firing> firings_;         // firings from 24 * next_packet_ on (those with points)
  std::uint64_t packets_emitted_ = 0;
  std::uint64_t points_rejected_ = 0;
  std::uint64_t packets_skipped_ = 0;
};

}  // namespace waco::emulator
