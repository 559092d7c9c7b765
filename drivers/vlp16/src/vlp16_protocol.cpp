#include "waco/drivers/vlp16/vlp16_protocol.hpp"

#include <cmath>

namespace waco::drivers::vlp16 {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerCentideg = kAzimuthUnit_deg * kPi / 180.0;
constexpr int kLastPpsStatus = static_cast<int>(PpsStatus::kError);

std::uint16_t ReadU16Le(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

std::uint32_t ReadU32Le(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// The contract's interpolation: a_block + gap * (2.304 l + 55.296 s) / 110.592, wrapped.
double InterpolateCentideg(int block_azimuth_centideg, int gap_centideg, int sequence_in_block, int laser) {
  const double a = block_azimuth_centideg + gap_centideg * FiringOffsetS(sequence_in_block, laser) / kBlockPeriod_s;
  return a >= kAzimuthsPerTurn ? a - kAzimuthsPerTurn : a;
}

}  // namespace

const char* ToString(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kWrongSize: return "wrong size";
    case DecodeStatus::kBadBlockFlag: return "bad block flag (not FF EE)";
    case DecodeStatus::kBadAzimuth: return "block azimuth above 35999";
    case DecodeStatus::kBadTimestamp: return "timestamp past the hour";
    case DecodeStatus::kUnsupportedReturnMode: return "unsupported return mode (not 0x37 strongest or 0x38 last)";
    case DecodeStatus::kUnsupportedProduct: return "unsupported product id (not 0x22 VLP-16)";
    case DecodeStatus::kBadPpsStatus: return "PPS status above 3";
  }
  return "unknown";
}

DecodeStatus DecodeDataPacket(const std::uint8_t* data, std::size_t size, DataPacket* out) {
  if (data == nullptr || size != kDataPacketBytes) return DecodeStatus::kWrongSize;
  // Check everything before writing, so that a refused packet leaves *out alone.
  for (int k = 0; k < kBlocksPerPacket; ++k) {
    const std::uint8_t* b = data + k * kBlockBytes;
    if (b[0] != kBlockFlag0 || b[1] != kBlockFlag1) return DecodeStatus::kBadBlockFlag;
    if (ReadU16Le(b + kBlockAzimuthOffset) >= kAzimuthsPerTurn) return DecodeStatus::kBadAzimuth;
  }
  const std::uint32_t timestamp_us = ReadU32Le(data + kTimestampOffset);
  if (timestamp_us >= kMicrosecondsPerHour) return DecodeStatus::kBadTimestamp;
  const std::uint8_t mode = data[kReturnModeOffset];
  if (mode != kReturnStrongest && mode != kReturnLast) return DecodeStatus::kUnsupportedReturnMode;
  const std::uint8_t product = data[kProductIdOffset];
  if (product != kProductVlp16) return DecodeStatus::kUnsupportedProduct;

  for (int k = 0; k < kBlocksPerPacket; ++k) {
    const std::uint8_t* b = data + k * kBlockBytes;
    Block& block = out->blocks[k];
    block.azimuth_centideg = ReadU16Le(b + kBlockAzimuthOffset);
    for (int r = 0; r < kRecordsPerBlock; ++r) {
      const std::uint8_t* rec = b + kBlockRecordsOffset + r * kRecordBytes;
      block.records[r].distance_2mm = ReadU16Le(rec);
      block.records[r].reflectivity = rec[2];
    }
  }
  out->timestamp_us = timestamp_us;
  out->return_mode = mode;
  out->product_id = product;
  return DecodeStatus::kOk;
}

double LaserElevationRad(int laser) { return kLaserElevation_deg[laser] * kPi / 180.0; }

int BlockAzimuthGapCentideg(const DataPacket& packet, int block) {
  const int from = block < kBlocksPerPacket - 1 ? block : kBlocksPerPacket - 2;
  const int a0 = packet.blocks[from].azimuth_centideg;
  const int a1 = packet.blocks[from + 1].azimuth_centideg;
  return (a1 - a0 + kAzimuthsPerTurn) % kAzimuthsPerTurn;
}

double FiringAzimuthCentideg(const DataPacket& packet, int block, int sequence_in_block, int laser) {
  return InterpolateCentideg(packet.blocks[block].azimuth_centideg, BlockAzimuthGapCentideg(packet, block),
                             sequence_in_block, laser);
}

void PacketToPoints(const DataPacket& packet, std::vector<FiringPoint>& out) {
  // The elevation's sine and cosine, once.
  static const auto trig = [] {
    std::array<std::array<double, 2>, kLasers> t{};
    for (int l = 0; l < kLasers; ++l) t[l] = {std::cos(LaserElevationRad(l)), std::sin(LaserElevationRad(l))};
    return t;
  }();
  for (int k = 0; k < kBlocksPerPacket; ++k) {
    const Block& block = packet.blocks[k];
    const int gap = BlockAzimuthGapCentideg(packet, k);
    for (int r = 0; r < kRecordsPerBlock; ++r) {
      const Record& rec = block.records[r];
      if (rec.distance_2mm == 0) continue;
      const int s = r / kLasers, l = r % kLasers;
      const double a = InterpolateCentideg(block.azimuth_centideg, gap, s, l);
      FiringPoint p;
      p.block = k;
      p.sequence = k * kSequencesPerBlock + s;
      p.laser = l;
      p.ring = LaserRing(l);
      p.azimuth_rad = a * kRadPerCentideg;
      p.elevation_rad = LaserElevationRad(l);
      p.distance_m = rec.distance_2mm * kDistanceUnit_m;
      const double horizontal_m = p.distance_m * trig[l][0];
      p.x_m = horizontal_m * std::cos(p.azimuth_rad);
      p.y_m = -horizontal_m * std::sin(p.azimuth_rad);
      p.z_m = p.distance_m * trig[l][1];
      p.reflectivity = rec.reflectivity;
      p.t_offset_s = FiringOffsetS(p.sequence, l);
      out.push_back(p);
    }
  }
}

DecodeStatus DecodePositionPacket(const std::uint8_t* data, std::size_t size, PositionPacket* out) {
  if (data == nullptr || size != kPositionPacketBytes) return DecodeStatus::kWrongSize;
  const std::uint32_t timestamp_us = ReadU32Le(data + kPositionTimestampOffset);
  if (timestamp_us >= kMicrosecondsPerHour) return DecodeStatus::kBadTimestamp;
  const std::uint8_t pps = data[kPpsStatusOffset];
  if (pps > kLastPpsStatus) return DecodeStatus::kBadPpsStatus;
  // The sentence runs to its CR LF, or to the zero padding, or to the end.
  std::size_t end = kNmeaOffset;
  while (end < size && data[end] != 0) ++end;
  std::string nmea(reinterpret_cast<const char*>(data + kNmeaOffset), end - kNmeaOffset);
  const auto crlf = nmea.find("\r\n");
  if (crlf != std::string::npos) nmea.resize(crlf);
  out->timestamp_us = timestamp_us;
  out->pps = static_cast<PpsStatus>(pps);
  out->nmea = std::move(nmea);
  return DecodeStatus::kOk;
}

}  // namespace waco::drivers::vlp16
