#pragma once
// The Waco arm bridge's two UDP frames (docs/hil_wire.md, "Arm"): pure encode and
// decode, bytes in and typed values out, no I/O.
//
// Both frames are 172 bytes, little-endian, IEEE-754 float64, SI units (rad,
// rad/s, N m):
//   0 magic (4)  4 version u16 = 1  6 length u16 = 172  8 sequence u32
//   12 time u64 (us)  20 mode u8  21 flags u8  22 reserved u16 = 0
//   24 positions 6 x f64  72 velocities 6 x f64  120 torques 6 x f64
//   168 CRC-32 of bytes 0..167 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF)
// State frames (arm -> driver) have magic "WAS1" and the arm's time since
// power-on; command frames (driver -> arm) "WAC1" and the driver's robot-clock time.
//
// Thread-safety: everything here is pure.

#include <array>
#include <cstddef>
#include <cstdint>

#include "waco/hal_iface/types.hpp"

namespace waco::drivers::arm_bridge {

inline constexpr std::size_t kFrameSize = 172;
inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::array<std::uint8_t, 4> kStateMagic = {0x57, 0x41, 0x53, 0x31};     // "WAS1"
inline constexpr std::array<std::uint8_t, 4> kCommandMagic = {0x57, 0x41, 0x43, 0x31};   // "WAC1"

// Byte offsets.
inline constexpr std::size_t kOffsetMagic = 0;
inline constexpr std::size_t kOffsetVersion = 4;
inline constexpr std::size_t kOffsetLength = 6;
inline constexpr std::size_t kOffsetSequence = 8;
inline constexpr std::size_t kOffsetTime = 12;
inline constexpr std::size_t kOffsetMode = 20;
inline constexpr std::size_t kOffsetFlags = 21;
inline constexpr std::size_t kOffsetReserved = 22;
inline constexpr std::size_t kOffsetPositions = 24;
inline constexpr std::size_t kOffsetVelocities = 72;
inline constexpr std::size_t kOffsetTorques = 120;
inline constexpr std::size_t kOffsetCrc = 168;   // the CRC covers bytes [0, kOffsetCrc)

// Mode byte.
inline constexpr std::uint8_t kModeJointPosition = 0;
inline constexpr std::uint8_t kModeTorque = 1;

// State flags (bit masks).
inline constexpr std::uint8_t kStateHolding = 1u << 0;         // no fresh command: the arm stopped and holds
inline constexpr std::uint8_t kStateEmergencyStop = 1u << 1;
inline constexpr std::uint8_t kStateJointLimit = 1u << 2;
inline constexpr std::uint8_t kStateTorqueLimit = 1u << 3;
inline constexpr std::uint8_t kStateFault = 1u << 4;
// Command flags (bit masks).
inline constexpr std::uint8_t kCommandHoldHere = 1u << 0;

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final xor
// 0xFFFFFFFF); Crc32("123456789") = 0xCBF43926.
std::uint32_t Crc32(const std::uint8_t* data, std::size_t n);

struct StateFrame {
  std::uint32_t sequence = 0;
  std::uint64_t arm_time_us = 0;   // since the arm's power-on, of the sample
  std::uint8_t mode = kModeJointPosition;
  std::uint8_t flags = 0;          // kState* bits
  hal::ArmVector position_rad{};
  hal::ArmVector velocity_radps{};
  hal::ArmVector torque_Nm{};
};

struct CommandFrame {
  std::uint32_t sequence = 0;      // the arm takes only a newer one than the last it took
  std::uint64_t time_us = 0;       // robot clock of the send
  std::uint8_t mode = kModeJointPosition;
  std::uint8_t flags = 0;          // kCommand* bits
  hal::ArmVector position_rad{};
  hal::ArmVector velocity_radps{};   // feed-forward
  hal::ArmVector torque_Nm{};
};

// Why a received frame was rejected, checked in this order.
enum class DecodeStatus { kOk, kSize, kMagic, kVersion, kLength, kCrc };
const char* ToString(DecodeStatus status);

// Decodes a state frame of `n` bytes into `out` (untouched unless kOk). The
// mode byte is passed on as received (0 joint position, 1 torque).
DecodeStatus DecodeState(const std::uint8_t* data, std::size_t n, StateFrame& out);

// The 172 bytes of a command frame, CRC included.
std::array<std::uint8_t, kFrameSize> EncodeCommand(const CommandFrame& frame);

}  // namespace waco::drivers::arm_bridge
