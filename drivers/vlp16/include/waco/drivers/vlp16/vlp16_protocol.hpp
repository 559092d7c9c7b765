#pragma once
// The Velodyne VLP-16's UDP packets (docs/hil_wire.md, "Velodyne VLP-16";
// manual 63-9243 Rev D, section 9), decoded. Pure functions: bytes in, typed
// values out, no I/O, no state, callable from any thread.
//
// Data packet (1206 bytes, port 2368): 12 blocks of 100 bytes, each `FF EE`,
// the azimuth of its first firing (0.01 deg) and 32 records (distance in 2 mm,
// reflectivity); then the timestamp of the packet's first firing (microseconds
// past the hour), the return mode and the product id. Position packet (512
// bytes, port 8308): timestamp, PPS status and a $GPRMC sentence.
//
// DecodeDataPacket keeps the wire's integer units (names say which);
// PacketToPoints turns a decoded packet into points in SI units in the `lidar`
// frame (ROS convention: x forward, y left, z up; azimuth clockwise seen from
// above, 0 deg along +x, 90 deg along -y), with each firing's time after the
// packet's timestamp.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace waco::drivers::vlp16 {

// --- Data packet layout -----------------------------------------------------
inline constexpr std::size_t kDataPacketBytes = 1206;
inline constexpr int kBlocksPerPacket = 12;
inline constexpr std::size_t kBlockBytes = 100;
inline constexpr int kRecordsPerBlock = 32;
inline constexpr std::size_t kRecordBytes = 3;
inline constexpr std::size_t kBlockAzimuthOffset = 2;    // within a block
inline constexpr std::size_t kBlockRecordsOffset = 4;    // within a block
inline constexpr std::size_t kTimestampOffset = 1200;
inline constexpr std::size_t kReturnModeOffset = 1204;
inline constexpr std::size_t kProductIdOffset = 1205;
inline constexpr std::uint8_t kBlockFlag0 = 0xFF;        // a block starts `FF EE`
inline constexpr std::uint8_t kBlockFlag1 = 0xEE;

// --- Factory bytes ------------------------------------------------------------
inline constexpr std::uint8_t kReturnStrongest = 0x37;
inline constexpr std::uint8_t kReturnLast = 0x38;
inline constexpr std::uint8_t kReturnDual = 0x39;        // another block layout: not supported
inline constexpr std::uint8_t kProductVlp16 = 0x22;

// --- Units --------------------------------------------------------------------
inline constexpr std::uint16_t kAzimuthsPerTurn = 36000;   // azimuth in 0.01 deg, 0..35999
inline constexpr double kAzimuthUnit_deg = 0.01;
inline constexpr double kDistanceUnit_m = 0.002;
inline constexpr std::uint32_t kMicrosecondsPerHour = 3'600'000'000u;   // the timestamp wraps here
inline constexpr double kTimestampWrap_s = 3600.0;

// --- Firing geometry and timing -------------------------------------------------
inline constexpr int kLasers = 16;
inline constexpr int kSequencesPerBlock = 2;              // records 0-15: sequence 0, 16-31: sequence 1
inline constexpr int kSequencesPerPacket = kBlocksPerPacket * kSequencesPerBlock;   // 24
inline constexpr double kLaserPeriod_s = 2.304e-6;        // between two lasers of a sequence
inline constexpr double kSequencePeriod_s = 55.296e-6;    // 16 firings + recharge
inline constexpr double kBlockPeriod_s = kSequencesPerBlock * kSequencePeriod_s;     // 110.592 us
inline constexpr double kPacketPeriod_s = kSequencesPerPacket * kSequencePeriod_s;   // 1.327104 ms
// Time of a packet's last firing (laser 15 of sequence 23) after its timestamp:
// when the packet leaves the sensor.
inline constexpr double kLastFiringOffset_s =
    (kSequencesPerPacket - 1) * kSequencePeriod_s + (kLasers - 1) * kLaserPeriod_s;   // 1306.368 us
// Elevation of laser id 0..15, in firing order.
inline constexpr std::array<int, kLasers> kLaserElevation_deg = {-15, 1, -13, 3, -11, 5, -9, 7,
                                                                  -7,  9, -5, 11, -3, 13, -1, 15};

// --- Position packet layout -----------------------------------------------------
inline constexpr std::size_t kPositionPacketBytes = 512;
inline constexpr std::size_t kPositionTimestampOffset = 198;
inline constexpr std::size_t kPpsStatusOffset = 202;
inline constexpr std::size_t kNmeaOffset = 206;

// Why a datagram was refused. kWrongSize, kBadBlockFlag, kBadAzimuth,
// kBadTimestamp and kBadPpsStatus are malformed bytes; kUnsupportedReturnMode and
// kUnsupportedProduct are a well-formed packet from a sensor configured or built
// otherwise than this driver reads (dual return, another model).
enum class DecodeStatus : std::uint8_t {
  kOk,
  kWrongSize,
  kBadBlockFlag,
  kBadAzimuth,             // a block azimuth above 35999
  kBadTimestamp,           // a timestamp at or past the hour (3,600,000,000 us)
  kUnsupportedReturnMode,  // not 0x37 (strongest) or 0x38 (last)
  kUnsupportedProduct,     // not 0x22 (VLP-16)
  kBadPpsStatus,           // position packet: PPS status above 3
};
const char* ToString(DecodeStatus status);
inline bool IsMalformed(DecodeStatus s) {
  return s != DecodeStatus::kOk && s != DecodeStatus::kUnsupportedReturnMode && s != DecodeStatus::kUnsupportedProduct;
}

struct Record {
  std::uint16_t distance_2mm = 0;   // in 2 mm units; 0 = no return
  std::uint8_t reflectivity = 0;
};

struct Block {
  std::uint16_t azimuth_centideg = 0;   // of the block's first firing, 0..35999
  std::array<Record, kRecordsPerBlock> records{};
};

struct DataPacket {
  std::array<Block, kBlocksPerPacket> blocks{};
  std::uint32_t timestamp_us = 0;   // microseconds past the hour, of the packet's first firing
  std::uint8_t return_mode = kReturnStrongest;
  std::uint8_t product_id = kProductVlp16;
};

// Decodes one data packet. `*out` is written only when the result is kOk.
DecodeStatus DecodeDataPacket(const std::uint8_t* data, std::size_t size, DataPacket* out);

// Laser id 0..15 -> hal ring (elevation order, ring 0 = -15 deg, 15 = +15 deg).
inline constexpr int LaserRing(int laser) { return laser % 2 == 0 ? laser / 2 : kLasers / 2 + laser / 2; }
double LaserElevationRad(int laser);
// Time of laser `laser` of firing sequence `sequence` (0..23) after the packet's timestamp.
inline constexpr double FiringOffsetS(int sequence, int laser) {
  return sequence * kSequencePeriod_s + laser * kLaserPeriod_s;
}

// Azimuth advance from block `block` to the next one, in 0.01 deg, wrapped
// (35990 -> 30 is 40); the last block reuses the gap before it.
int BlockAzimuthGapCentideg(const DataPacket& packet, int block);
// Interpolated azimuth of laser `laser` of sequence `sequence_in_block` (0, 1) of
// block `block`, in 0.01 deg in [0, 36000).
double FiringAzimuthCentideg(const DataPacket& packet, int block, int sequence_in_block, int laser);

// One return of a data packet, in the `lidar` frame.
struct FiringPoint {
  int block = 0;                 // 0..11
  int sequence = 0;              // firing sequence within the packet, 0..23
  int laser = 0;                 // laser id, 0..15 (firing order)
  int ring = 0;                  // hal ring (elevation order)
  double azimuth_rad = 0.0;      // clockwise from +x seen from above, [0, 2 pi)
  double elevation_rad = 0.0;
  double distance_m = 0.0;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  std::uint8_t reflectivity = 0;
  double t_offset_s = 0.0;       // after the packet's timestamp (its first firing)
};

// Appends the returns of `packet` to `out` in firing order (block, sequence,
// laser); records with distance 0 are no return and give no point.
void PacketToPoints(const DataPacket& packet, std::vector<FiringPoint>& out);

enum class PpsStatus : std::uint8_t { kNone = 0, kSynchronizing = 1, kLocked = 2, kError = 3 };

struct PositionPacket {
  std::uint32_t timestamp_us = 0;   // microseconds past the hour
  PpsStatus pps = PpsStatus::kNone;
  std::string nmea;                 // the $GPRMC sentence without its CR LF ("" when none)
};

// Decodes one position packet. `*out` is written only when the result is kOk.
DecodeStatus DecodePositionPacket(const std::uint8_t* data, std::size_t size, PositionPacket* out);

}  // namespace waco::drivers::vlp16
