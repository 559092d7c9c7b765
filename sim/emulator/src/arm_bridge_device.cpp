#include "waco/emulator/arm_bridge_device.hpp"

#include <cmath>
#include <cstring>

#include "waco/common/config.hpp"

namespace waco::emulator {
namespace {

// Frame layout (docs/hil_wire.md, "Arm"): offsets in bytes.
constexpr std::uint8_t kStateMagic[4] = {0x57, 0x41, 0x53, 0x31};     // "WAS1"
constexpr std::uint8_t kCommandMagic[4] = {0x57, 0x41, 0x43, 0x31};   // "WAC1"
constexpr std::uint16_t kVersion = 1;
constexpr std::size_t kOffsetMagic = 0;
constexpr std::size_t kOffsetVersion = 4;
constexpr std::size_t kOffsetLength = 6;
constexpr std::size_t kOffsetSequence = 8;
constexpr std::size_t kOffsetTime = 12;
constexpr std::size_t kOffsetMode = 20;
constexpr std::size_t kOffsetFlags = 21;
constexpr std::size_t kOffsetPositions = 24;
constexpr std::size_t kOffsetVelocities = 72;
constexpr std::size_t kOffsetTorques = 120;
constexpr std::size_t kOffsetCrc = 168;
constexpr std::uint8_t kModeJointPosition = 0;
constexpr std::uint8_t kModeTorque = 1;
constexpr std::uint8_t kFlagHolding = 1u << 0;   // state: holding; command: hold here
constexpr std::uint8_t kFlagEmergencyStop = 1u << 1;
constexpr double kUsPerS = 1e6;
constexpr std::uint32_t kCrcPolynomial = 0xEDB88320u;   // IEEE 802.3, reflected
constexpr std::uint32_t kCrcInit = 0xFFFFFFFFu;
constexpr std::uint32_t kCrcFinalXor = 0xFFFFFFFFu;
constexpr std::uint32_t kHalfSequenceRange = 0x80000000u;

using Crc32Table = std::array<std::uint32_t, 256>;

constexpr Crc32Table MakeCrc32Table() {
  Crc32Table table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (c >> 1) ^ kCrcPolynomial : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr Crc32Table kCrc32Table = MakeCrc32Table();

std::uint64_t GetLe(const std::uint8_t* p, std::size_t bytes) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

void PutLe(std::uint64_t v, std::size_t bytes, std::uint8_t* p) {
  for (std::size_t i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

double GetF64(const std::uint8_t* p) {
  const std::uint64_t bits = GetLe(p, 8);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

void PutF64(double v, std::uint8_t* p) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  PutLe(bits, 8, p);
}

bool ReadVector(const std::uint8_t* frame, std::size_t offset, hal::ArmVector& v) {
  bool finite = true;
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    v[static_cast<std::size_t>(j)] = GetF64(frame + offset + 8 * static_cast<std::size_t>(j));
    finite = finite && std::isfinite(v[static_cast<std::size_t>(j)]);
  }
  return finite;
}

void WriteVector(const hal::ArmVector& v, std::size_t offset, std::uint8_t* frame) {
  for (int j = 0; j < hal::kNumArmJoints; ++j)
    PutF64(v[static_cast<std::size_t>(j)], frame + offset + 8 * static_cast<std::size_t>(j));
}

// A decoded command frame.
struct CommandFrame {
  std::uint32_t sequence = 0;
  bool hold = false;
  hal::ArmCommand command;
};

// Decodes a command frame; nullopt when anything but the sequence is wrong.
std::optional<CommandFrame> DecodeCommandFrame(const std::uint8_t* data, std::size_t n) {
  if (data == nullptr || n != ArmBridgeDevice::kFrameBytes) return std::nullopt;
  if (std::memcmp(data + kOffsetMagic, kCommandMagic, sizeof kCommandMagic) != 0) return std::nullopt;
  if (GetLe(data + kOffsetVersion, 2) != kVersion || GetLe(data + kOffsetLength, 2) != ArmBridgeDevice::kFrameBytes)
    return std::nullopt;
  if (GetLe(data + kOffsetCrc, 4) != Crc32Ieee(data, kOffsetCrc)) return std::nullopt;
  const std::uint8_t mode = data[kOffsetMode];
  if (mode != kModeJointPosition && mode != kModeTorque) return std::nullopt;
  CommandFrame f;
  f.sequence = static_cast<std::uint32_t>(GetLe(data + kOffsetSequence, 4));
  f.hold = (data[kOffsetFlags] & kFlagHolding) != 0;
  f.command.mode = mode == kModeTorque ? hal::ArmMode::kTorque : hal::ArmMode::kJointPosition;
  const bool finite = ReadVector(data, kOffsetPositions, f.command.position_rad) &
                      ReadVector(data, kOffsetVelocities, f.command.velocity_radps) &
                      ReadVector(data, kOffsetTorques, f.command.torque_Nm);
  if (!finite) return std::nullopt;
  return f;
}

hal::ArmCommand HoldAt(const hal::ArmJointState& current) {
  hal::ArmCommand c;
  c.mode = hal::ArmMode::kJointPosition;
  c.position_rad = current.position_rad;
  return c;   // velocity and torque zero
}

}  // namespace

std::uint32_t Crc32Ieee(const std::uint8_t* data, std::size_t n) {
  std::uint32_t c = kCrcInit;
  for (std::size_t i = 0; i < n; ++i) c = kCrc32Table[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ kCrcFinalXor;
}

void ArmBridgeDeviceParams::Validate() const {
  common::RequirePositive(command_timeout_s, "command_timeout_s");
}

ArmBridgeDevice::ArmBridgeDevice(const ArmBridgeDeviceParams& params) : params_(params) { params_.Validate(); }

bool ArmBridgeDevice::OnDatagram(const std::uint8_t* data, std::size_t n, double t_s) {
  const std::optional<CommandFrame> frame = DecodeCommandFrame(data, n);
  if (!frame) {
    ++counters_.rejected;
    return false;
  }
  const std::uint32_t ahead = frame->sequence - last_sequence_;   // mod 2^32
  if (any_taken_ && (ahead == 0 || ahead >= kHalfSequenceRange)) {
    ++counters_.stale_sequence;
    return false;
  }
  if (emergency_stop_) {
    ++counters_.estop_refused;
    return false;
  }
  any_taken_ = true;
  last_sequence_ = frame->sequence;
  last_taken_t_s_ = t_s;
  ++counters_.taken;
  hold_requested_ = frame->hold;
  if (frame->hold) {
    pending_.reset();
  } else {
    pending_ = frame->command;
  }
  return true;
}

std::optional<hal::ArmCommand> ArmBridgeDevice::Poll(double t_s, const hal::ArmJointState& current) {
  const bool timed_out = !any_taken_ || t_s - last_taken_t_s_ > params_.command_timeout_s;
  if (emergency_stop_ || timed_out || hold_requested_) {
    pending_.reset();
    hold_requested_ = false;
    if (holding_) return std::nullopt;
    holding_ = true;
    ++counters_.holds;
    return HoldAt(current);
  }
  if (!pending_) return std::nullopt;
  holding_ = false;
  std::optional<hal::ArmCommand> command = pending_;
  pending_.reset();
  return command;
}

void ArmBridgeDevice::SetEmergencyStop(bool on) { emergency_stop_ = on; }

ArmBridgeDevice::StateFrame ArmBridgeDevice::EncodeState(const hal::ArmJointState& s) {
  StateFrame f{};
  std::memcpy(f.data() + kOffsetMagic, kStateMagic, sizeof kStateMagic);
  PutLe(kVersion, 2, f.data() + kOffsetVersion);
  PutLe(kFrameBytes, 2, f.data() + kOffsetLength);
  PutLe(state_sequence_++, 4, f.data() + kOffsetSequence);
  const double time_us = std::round(s.t_s * kUsPerS);
  PutLe(time_us > 0.0 ? static_cast<std::uint64_t>(time_us) : 0u, 8, f.data() + kOffsetTime);
  f[kOffsetMode] = s.position_mode ? kModeJointPosition : kModeTorque;
  f[kOffsetFlags] = static_cast<std::uint8_t>((holding_ ? kFlagHolding : 0u) |
                                              (emergency_stop_ ? kFlagEmergencyStop : 0u));
  WriteVector(s.position_rad, kOffsetPositions, f.data());
  WriteVector(s.velocity_radps, kOffsetVelocities, f.data());
  WriteVector(s.torque_Nm, kOffsetTorques, f.data());
  PutLe(Crc32Ieee(f.data(), kOffsetCrc), 4, f.data() + kOffsetCrc);
  ++counters_.states_sent;
  return f;
}

}  // namespace waco::emulator
