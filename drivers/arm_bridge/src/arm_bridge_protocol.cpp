#include "waco/drivers/arm_bridge/arm_bridge_protocol.hpp"

#include <cstring>

namespace waco::drivers::arm_bridge {

namespace {

constexpr std::uint32_t kCrcPolynomial = 0xEDB88320u;   // 0x04C11DB7 bit-reversed
constexpr std::uint32_t kCrcInitXor = 0xFFFFFFFFu;

struct CrcTable {
  std::uint32_t entry[256];
  constexpr CrcTable() : entry() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (c >> 1) ^ kCrcPolynomial : c >> 1;
      entry[i] = c;
    }
  }
};
constexpr CrcTable kCrcTable;

// Little-endian fields, independent of the host's byte order.
template <class T>
T GetLe(const std::uint8_t* p) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(p[i]) << (8 * i));
  return v;
}

template <class T>
void PutLe(std::uint8_t* p, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

double GetF64(const std::uint8_t* p) {
  const std::uint64_t bits = GetLe<std::uint64_t>(p);
  double v;
  std::memcpy(&v, &bits, sizeof(v));
  return v;
}

void PutF64(std::uint8_t* p, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  PutLe(p, bits);
}

void GetVector(const std::uint8_t* p, hal::ArmVector& v) {
  for (int j = 0; j < hal::kNumArmJoints; ++j) v[j] = GetF64(p + 8 * j);
}

void PutVector(std::uint8_t* p, const hal::ArmVector& v) {
  for (int j = 0; j < hal::kNumArmJoints; ++j) PutF64(p + 8 * j, v[j]);
}

}  // namespace

std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) {
  std::uint32_t c = kCrcInitXor;
  for (std::size_t i = 0; i < n; ++i) c = kCrcTable.entry[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ kCrcInitXor;
}

const char* ToString(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kSize: return "wrong datagram size";
    case DecodeStatus::kMagic: return "wrong magic";
    case DecodeStatus::kVersion: return "wrong version";
    case DecodeStatus::kLength: return "wrong length field";
    case DecodeStatus::kCrc: return "CRC mismatch";
  }
  return "unknown";
}

DecodeStatus DecodeState(const std::uint8_t* data, std::size_t n, StateFrame& out) {
  if (n != kFrameSize) return DecodeStatus::kSize;
  if (std::memcmp(data + kOffsetMagic, kStateMagic.data(), kStateMagic.size()) != 0) return DecodeStatus::kMagic;
  if (GetLe<std::uint16_t>(data + kOffsetVersion) != kVersion) return DecodeStatus::kVersion;
  if (GetLe<std::uint16_t>(data + kOffsetLength) != kFrameSize) return DecodeStatus::kLength;
  if (GetLe<std::uint32_t>(data + kOffsetCrc) != Crc32(data, kOffsetCrc)) return DecodeStatus::kCrc;
  out.sequence = GetLe<std::uint32_t>(data + kOffsetSequence);
  out.arm_time_us = GetLe<std::uint64_t>(data + kOffsetTime);
  out.mode = data[kOffsetMode];
  out.flags = data[kOffsetFlags];
  GetVector(data + kOffsetPositions, out.position_rad);
  GetVector(data + kOffsetVelocities, out.velocity_radps);
  GetVector(data + kOffsetTorques, out.torque_Nm);
  return DecodeStatus::kOk;
}

std::array<std::uint8_t, kFrameSize> EncodeCommand(const CommandFrame& frame) {
  std::array<std::uint8_t, kFrameSize> b{};
  std::memcpy(b.data() + kOffsetMagic, kCommandMagic.data(), kCommandMagic.size());
  PutLe<std::uint16_t>(b.data() + kOffsetVersion, kVersion);
  PutLe<std::uint16_t>(b.data() + kOffsetLength, static_cast<std::uint16_t>(kFrameSize));
  PutLe<std::uint32_t>(b.data() + kOffsetSequence, frame.sequence);
  PutLe<std::uint64_t>(b.data() + kOffsetTime, frame.time_us);
  b[kOffsetMode] = frame.mode;
  b[kOffsetFlags] = frame.flags;
  PutLe<std::uint16_t>(b.data() + kOffsetReserved, 0);
  PutVector(b.data() + kOffsetPositions, frame.position_rad);
  PutVector(b.data() + kOffsetVelocities, frame.velocity_radps);
  PutVector(b.data() + kOffsetTorques, frame.torque_Nm);
  PutLe<std::uint32_t>(b.data() + kOffsetCrc, Crc32(b.data(), kOffsetCrc));
  return b;
}

}  // namespace waco::drivers::arm_bridge
