// The emulated arm bridge against frames built by hand from docs/hil_wire.md
// ("Arm"): CRC-32, command frames taken or dropped (CRC, magic, version, length,
// size, sequence with wrap), the hold after command_timeout_s and the resume,
// the hold flag, emergency stop, and the state frame byte by byte.
#include "waco/emulator/arm_bridge_device.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

namespace waco::emulator {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Bit by bit, as the contract states it (IEEE 802.3 reflected, init and final
// xor 0xFFFFFFFF): independent of the device's table.
std::uint32_t ReferenceCrc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int b = 0; b < 8; ++b) c = (c >> 1) ^ ((c & 1u) ? 0xEDB88320u : 0u);
  }
  return ~c;
}

void Put(Bytes& f, std::size_t offset, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) f[offset + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
void PutDouble(Bytes& f, std::size_t offset, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, 8);
  Put(f, offset, bits, 8);
}
std::uint64_t Get(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
void Seal(Bytes& f) { Put(f, 168, ReferenceCrc32(f.data(), 168), 4); }

// A command frame: magic WAC1 at 0, version 1 at 4, length 172 at 6, sequence
// at 8, time at 12, mode at 20, flags at 21, positions 24, velocities 72,
// torques 120 (joint j: 0.1 j + 0.1, -0.2 j, 1.5 j), CRC at 168.
Bytes CommandFrame(std::uint32_t sequence, std::uint8_t mode = 0, std::uint8_t flags = 0) {
  Bytes f(172, 0);
  f[0] = 'W';
  f[1] = 'A';
  f[2] = 'C';
  f[3] = '1';
  Put(f, 4, 1, 2);
  Put(f, 6, 172, 2);
  Put(f, 8, sequence, 4);
  Put(f, 12, 123456789, 8);
  f[20] = mode;
  f[21] = flags;
  for (int j = 0; j < 6; ++j) {
    PutDouble(f, 24 + 8 * static_cast<std::size_t>(j), 0.1 * j + 0.1);
    PutDouble(f, 72 + 8 * static_cast<std::size_t>(j), -0.2 * j);
    PutDouble(f, 120 + 8 * static_cast<std::size_t>(j), 1.5 * j);
  }
  Seal(f);
  return f;
}

hal::ArmJointState ArmAt(double t_s, double angle_rad) {
  hal::ArmJointState s;
  s.t_s = t_s;
  s.position_rad.fill(angle_rad);
  s.velocity_radps.fill(0.3);
  s.torque_Nm.fill(2.0);
  return s;
}

bool Send(ArmBridgeDevice& dev, const Bytes& f, double t_s) { return dev.OnDatagram(f.data(), f.size(), t_s); }

void ExpectHoldAt(const std::optional<hal::ArmCommand>& c, double angle_rad) {
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->mode, hal::ArmMode::kJointPosition);
  for (int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(c->position_rad[static_cast<std::size_t>(j)], angle_rad);
    EXPECT_DOUBLE_EQ(c->velocity_radps[static_cast<std::size_t>(j)], 0.0);
    EXPECT_DOUBLE_EQ(c->torque_Nm[static_cast<std::size_t>(j)], 0.0);
  }
}

TEST(ArmBridgeCrc32, MatchesTheStandardCheckValue) {
  const char* check = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(check);
  EXPECT_EQ(Crc32Ieee(p, 9), 0xCBF43926u);
  EXPECT_EQ(ReferenceCrc32(p, 9), 0xCBF43926u);
  EXPECT_EQ(Crc32Ieee(p, 0), 0u);
  const Bytes f = CommandFrame(42);
  EXPECT_EQ(Crc32Ieee(f.data(), 168), ReferenceCrc32(f.data(), 168));
}

TEST(ArmBridgeDevice, TakesAHandBuiltCommandFrame) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  EXPECT_TRUE(Send(dev, CommandFrame(5, 1), 0.0));
  const std::optional<hal::ArmCommand> c = dev.Poll(0.0, ArmAt(0.0, 9.0));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->mode, hal::ArmMode::kTorque);
  for (int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(c->position_rad[static_cast<std::size_t>(j)], 0.1 * j + 0.1);
    EXPECT_DOUBLE_EQ(c->velocity_radps[static_cast<std::size_t>(j)], -0.2 * j);
    EXPECT_DOUBLE_EQ(c->torque_Nm[static_cast<std::size_t>(j)], 1.5 * j);
  }
  EXPECT_FALSE(dev.Poll(0.01, ArmAt(0.01, 9.0)).has_value());   // once
  EXPECT_FALSE(dev.holding());
  EXPECT_EQ(dev.counters().taken, 1u);
}

TEST(ArmBridgeDevice, DropsMalformedFrames) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  Bytes bad_crc = CommandFrame(1);
  bad_crc[30] ^= 0x01;
  Bytes bad_crc_field = CommandFrame(1);
  bad_crc_field[171] ^= 0x80;
  Bytes bad_magic = CommandFrame(1);
  bad_magic[2] = 'S';   // a state frame's magic
  Seal(bad_magic);
  Bytes bad_version = CommandFrame(1);
  Put(bad_version, 4, 2, 2);
  Seal(bad_version);
  Bytes bad_length = CommandFrame(1);
  Put(bad_length, 6, 171, 2);
  Seal(bad_length);
  Bytes bad_mode = CommandFrame(1, 2);
  Bytes nan_value = CommandFrame(1);
  PutDouble(nan_value, 80, std::numeric_limits<double>::quiet_NaN());
  Seal(nan_value);
  Bytes short_frame = CommandFrame(1);
  short_frame.pop_back();
  Bytes long_frame = CommandFrame(1);
  long_frame.push_back(0);
  for (const Bytes* f : {&bad_crc, &bad_crc_field, &bad_magic, &bad_version, &bad_length, &bad_mode, &nan_value,
                         &short_frame, &long_frame}) {
    EXPECT_FALSE(Send(dev, *f, 0.0));
  }
  EXPECT_FALSE(dev.OnDatagram(nullptr, 0, 0.0));
  EXPECT_EQ(dev.counters().rejected, 10u);
  EXPECT_EQ(dev.counters().taken, 0u);
  EXPECT_TRUE(Send(dev, CommandFrame(1), 0.0));   // the good one still goes through
}

TEST(ArmBridgeDevice, DropsDuplicateAndOlderSequences) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  EXPECT_TRUE(Send(dev, CommandFrame(10), 0.0));
  EXPECT_FALSE(Send(dev, CommandFrame(10), 0.0));   // duplicate
  EXPECT_FALSE(Send(dev, CommandFrame(9), 0.0));    // older
  EXPECT_TRUE(Send(dev, CommandFrame(12), 0.0));    // a gap is fine
  EXPECT_EQ(dev.counters().stale_sequence, 2u);
  // 0xFFFFFFFF is (0xFFFFFFFF - 12) mod 2^32 >= 2^31 ahead of 12: older.
  EXPECT_FALSE(Send(dev, CommandFrame(0xFFFFFFFFu), 0.0));
  EXPECT_EQ(dev.counters().stale_sequence, 3u);
  EXPECT_EQ(dev.counters().taken, 2u);
}

TEST(ArmBridgeDevice, SequenceWrapsFromTheTopToZero) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  EXPECT_TRUE(Send(dev, CommandFrame(0xFFFFFFFEu), 0.0));
  EXPECT_TRUE(Send(dev, CommandFrame(0xFFFFFFFFu), 0.0));
  EXPECT_TRUE(Send(dev, CommandFrame(0), 0.0));     // wrapped: newer
  EXPECT_TRUE(Send(dev, CommandFrame(1), 0.0));
  EXPECT_FALSE(Send(dev, CommandFrame(0xFFFFFFFFu), 0.0));   // before the wrap: older
  EXPECT_FALSE(Send(dev, CommandFrame(0x80000001u), 0.0));   // exactly half a range ahead: not newer
  EXPECT_TRUE(Send(dev, CommandFrame(0x80000000u), 0.0));    // 2^31 - 1 ahead: newer
  EXPECT_EQ(dev.counters().stale_sequence, 2u);
}

TEST(ArmBridgeDevice, HoldsWhenCommandsStopAndResumesWithTheNext) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  EXPECT_TRUE(Send(dev, CommandFrame(1), 0.0));
  EXPECT_TRUE(dev.Poll(0.0, ArmAt(0.0, 0.4)).has_value());
  EXPECT_FALSE(dev.Poll(0.04, ArmAt(0.04, 0.4)).has_value());
  EXPECT_FALSE(dev.holding());
  ExpectHoldAt(dev.Poll(0.06, ArmAt(0.06, 0.45)), 0.45);   // 60 ms without a command
  EXPECT_TRUE(dev.holding());
  EXPECT_FALSE(dev.Poll(0.07, ArmAt(0.07, 0.5)).has_value());   // the hold starts once
  EXPECT_EQ(dev.EncodeState(ArmAt(0.07, 0.45))[21], 0x01);       // holding flag
  EXPECT_TRUE(Send(dev, CommandFrame(2), 0.08));
  const std::optional<hal::ArmCommand> c = dev.Poll(0.08, ArmAt(0.08, 0.45));
  ASSERT_TRUE(c.has_value());
  EXPECT_DOUBLE_EQ(c->position_rad[0], 0.1);
  EXPECT_FALSE(dev.holding());
  EXPECT_EQ(dev.EncodeState(ArmAt(0.08, 0.45))[21], 0x00);
  EXPECT_EQ(dev.counters().holds, 1u);
}

TEST(ArmBridgeDevice, HoldsBeforeTheFirstCommandAndOnTheHoldFlag) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  ExpectHoldAt(dev.Poll(0.0, ArmAt(0.0, -0.2)), -0.2);
  EXPECT_TRUE(Send(dev, CommandFrame(1), 0.01));
  EXPECT_TRUE(dev.Poll(0.01, ArmAt(0.01, -0.2)).has_value());
  EXPECT_TRUE(Send(dev, CommandFrame(2, 0, 0x01), 0.02));   // hold here
  ExpectHoldAt(dev.Poll(0.02, ArmAt(0.02, 0.7)), 0.7);
  EXPECT_TRUE(dev.holding());
  EXPECT_TRUE(Send(dev, CommandFrame(3, 0, 0x01), 0.03));   // still holding: no new hold point
  EXPECT_FALSE(dev.Poll(0.03, ArmAt(0.03, 0.8)).has_value());
  EXPECT_FALSE(dev.Poll(0.06, ArmAt(0.06, 0.8)).has_value());   // hold frames feed the timeout
  EXPECT_TRUE(Send(dev, CommandFrame(4), 0.07));
  EXPECT_TRUE(dev.Poll(0.07, ArmAt(0.07, 0.8)).has_value());
  EXPECT_FALSE(dev.holding());
  EXPECT_EQ(dev.counters().holds, 2u);
}

TEST(ArmBridgeDevice, EmergencyStopHoldsAndRefusesCommandsUntilReleased) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  EXPECT_TRUE(Send(dev, CommandFrame(1), 0.0));
  dev.SetEmergencyStop(true);
  EXPECT_TRUE(dev.emergency_stop());
  ExpectHoldAt(dev.Poll(0.0, ArmAt(0.0, 0.3)), 0.3);   // the taken command is not applied
  EXPECT_FALSE(Send(dev, CommandFrame(2), 0.01));
  EXPECT_FALSE(dev.Poll(0.01, ArmAt(0.01, 0.3)).has_value());
  EXPECT_EQ(dev.EncodeState(ArmAt(0.01, 0.3))[21], 0x03);   // holding | e-stop
  EXPECT_EQ(dev.counters().estop_refused, 1u);
  dev.SetEmergencyStop(false);
  EXPECT_TRUE(dev.holding());   // released, still holding until a command
  EXPECT_EQ(dev.EncodeState(ArmAt(0.02, 0.3))[21], 0x01);
  EXPECT_TRUE(Send(dev, CommandFrame(2), 0.02));   // the refused sequence was not taken
  EXPECT_TRUE(dev.Poll(0.02, ArmAt(0.02, 0.3)).has_value());
  EXPECT_FALSE(dev.holding());
}

TEST(ArmBridgeDevice, EncodesTheStateFrameByteByByte) {
  ArmBridgeDevice dev{ArmBridgeDeviceParams{}};
  hal::ArmJointState s;
  s.t_s = 12.0000014;   // -> 12000001 us
  s.position_rad.fill(0.5);       // 0x3FE0000000000000
  s.velocity_radps.fill(-2.0);    // 0xC000000000000000
  s.torque_Nm.fill(1.5);          // 0x3FF8000000000000
  s.position_mode = false;
  const ArmBridgeDevice::StateFrame f = dev.EncodeState(s);
  const std::uint8_t header[] = {0x57, 0x41, 0x53, 0x31, 0x01, 0x00, 0xAC, 0x00, 0x00, 0x00, 0x00, 0x00};
  for (std::size_t i = 0; i < sizeof header; ++i) EXPECT_EQ(f[i], header[i]) << "byte " << i;
  EXPECT_EQ(Get(&f[12], 8), 12000001u);
  EXPECT_EQ(f[20], 1);   // torque mode
  EXPECT_EQ(f[21], 0);   // before any Poll: no flags
  EXPECT_EQ(f[22], 0);
  EXPECT_EQ(f[23], 0);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(Get(&f[24 + 8 * j], 8), 0x3FE0000000000000u) << j;
    EXPECT_EQ(Get(&f[72 + 8 * j], 8), 0xC000000000000000u) << j;
    EXPECT_EQ(Get(&f[120 + 8 * j], 8), 0x3FF8000000000000u) << j;
  }
  EXPECT_EQ(f[31], 0x3F);   // little-endian: the exponent byte last
  EXPECT_EQ(Get(&f[168], 4), ReferenceCrc32(f.data(), 168));
  s.position_mode = true;
  s.t_s = -1.0;
  const ArmBridgeDevice::StateFrame g = dev.EncodeState(s);
  EXPECT_EQ(Get(&g[8], 4), 1u);   // sequence +1
  EXPECT_EQ(Get(&g[12], 8), 0u);
  EXPECT_EQ(g[20], 0);
  EXPECT_EQ(dev.counters().states_sent, 2u);
}

TEST(ArmBridgeDevice, ParamsAreValidated) {
  ArmBridgeDeviceParams p;
  EXPECT_NO_THROW(p.Validate());
  p.command_timeout_s = 0.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  EXPECT_THROW(ArmBridgeDevice{p}, std::invalid_argument);
}

}  // namespace
}  // namespace waco::emulator
