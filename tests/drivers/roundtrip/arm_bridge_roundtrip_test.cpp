// Arm bridge cross-check: the driver's command frames (drivers/arm_bridge) into
// the emulator's ArmBridgeDevice (sim/emulator), its state frames back through
// the driver's decoder (docs/hil_wire.md, "Arm"). Float64 on the wire: every
// value comes back bit for bit.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "waco/drivers/arm_bridge/arm_bridge_protocol.hpp"
#include "waco/emulator/arm_bridge_device.hpp"

namespace waco {
namespace {

namespace ab = drivers::arm_bridge;

::testing::AssertionResult SameBits(const hal::ArmVector& a, const hal::ArmVector& b) {
  for (int j = 0; j < hal::kNumArmJoints; ++j)
    if (std::memcmp(&a[j], &b[j], sizeof(double)) != 0)
      return ::testing::AssertionFailure() << "joint " << j << ": " << a[j] << " vs " << b[j];
  return ::testing::AssertionSuccess();
}

// Values whose bits a decimal or float32 path would not keep.
const hal::ArmVector kPositions = {0.1, -1.2345678901234567, M_PI, -0.0, 1e-310, 2.5e300};
const hal::ArmVector kVelocities = {-0.3, 0.7000000000000001, 0.0, 1.0 / 3.0, -std::numeric_limits<double>::min(),
                                    123456.789};
const hal::ArmVector kTorques = {12.5, -7.25, std::numeric_limits<double>::max(), -1e-12, 0.0, 3.0000000000000004};

TEST(ArmBridgeRoundTrip, CommandFramesAreTakenBitExact) {
  emulator::ArmBridgeDevice device{emulator::ArmBridgeDeviceParams{}};
  hal::ArmJointState current;
  current.position_rad = {0.5, 0.4, 0.3, 0.2, 0.1, 0.0};
  ab::CommandFrame f;
  f.sequence = 1;
  f.time_us = 1234567;
  f.mode = ab::kModeTorque;
  f.position_rad = kPositions;
  f.velocity_radps = kVelocities;
  f.torque_Nm = kTorques;
  auto bytes = ab::EncodeCommand(f);
  ASSERT_TRUE(device.OnDatagram(bytes.data(), bytes.size(), 0.0));
  std::optional<hal::ArmCommand> c = device.Poll(0.001, current);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->mode, hal::ArmMode::kTorque);
  EXPECT_TRUE(SameBits(c->position_rad, kPositions));
  EXPECT_TRUE(SameBits(c->velocity_radps, kVelocities));
  EXPECT_TRUE(SameBits(c->torque_Nm, kTorques));
  // The next sequence in joint-position mode; the same sequence again is stale.
  f.sequence = 2;
  f.mode = ab::kModeJointPosition;
  std::swap(f.position_rad, f.torque_Nm);
  bytes = ab::EncodeCommand(f);
  ASSERT_TRUE(device.OnDatagram(bytes.data(), bytes.size(), 0.01));
  EXPECT_FALSE(device.OnDatagram(bytes.data(), bytes.size(), 0.011));
  c = device.Poll(0.012, current);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->mode, hal::ArmMode::kJointPosition);
  EXPECT_TRUE(SameBits(c->position_rad, kTorques));
  EXPECT_TRUE(SameBits(c->torque_Nm, kPositions));
  EXPECT_EQ(device.counters().taken, 2u);
  EXPECT_EQ(device.counters().rejected, 0u);
  EXPECT_EQ(device.counters().stale_sequence, 1u);
}

TEST(ArmBridgeRoundTrip, StateFramesDecodeBitExactWithTheHoldingFlag) {
  emulator::ArmBridgeDevice device{emulator::ArmBridgeDeviceParams{}};
  ab::CommandFrame f;
  f.sequence = 7;
  const auto cmd = ab::EncodeCommand(f);
  ASSERT_TRUE(device.OnDatagram(cmd.data(), cmd.size(), 1.0));
  hal::ArmJointState s;
  s.t_s = 1.005;
  s.position_rad = kPositions;
  s.velocity_radps = kVelocities;
  s.torque_Nm = kTorques;
  s.position_mode = false;
  ASSERT_TRUE(device.Poll(s.t_s, s).has_value());   // the command, not a hold
  auto bytes = device.EncodeState(s);
  ab::StateFrame d;
  ASSERT_EQ(ab::DecodeState(bytes.data(), bytes.size(), d), ab::DecodeStatus::kOk);
  EXPECT_EQ(d.sequence, 0u);
  EXPECT_EQ(d.arm_time_us, 1005000u);
  EXPECT_EQ(d.mode, ab::kModeTorque);
  EXPECT_EQ(d.flags, 0u);
  EXPECT_TRUE(SameBits(d.position_rad, kPositions));
  EXPECT_TRUE(SameBits(d.velocity_radps, kVelocities));
  EXPECT_TRUE(SameBits(d.torque_Nm, kTorques));
  // No command for longer than command_timeout_s (0.05 s): the arm holds at
  // its current angles and says so.
  s.t_s = 1.0 + 0.05 + 0.001;
  s.position_mode = true;
  const std::optional<hal::ArmCommand> hold = device.Poll(s.t_s, s);
  ASSERT_TRUE(hold.has_value());
  EXPECT_EQ(hold->mode, hal::ArmMode::kJointPosition);
  EXPECT_TRUE(SameBits(hold->position_rad, kPositions));
  EXPECT_TRUE(SameBits(hold->velocity_radps, hal::ArmVector{}));
  bytes = device.EncodeState(s);
  ASSERT_EQ(ab::DecodeState(bytes.data(), bytes.size(), d), ab::DecodeStatus::kOk);
  EXPECT_EQ(d.sequence, 1u);
  EXPECT_EQ(d.arm_time_us, 1051000u);
  EXPECT_EQ(d.mode, ab::kModeJointPosition);
  EXPECT_EQ(d.flags, ab::kStateHolding);
  // A fresh command clears it.
  f.sequence = 8;
  const auto cmd2 = ab::EncodeCommand(f);
  ASSERT_TRUE(device.OnDatagram(cmd2.data(), cmd2.size(), 1.06));
  ASSERT_TRUE(device.Poll(1.061, s).has_value());
  bytes = device.EncodeState(s);
  ASSERT_EQ(ab::DecodeState(bytes.data(), bytes.size(), d), ab::DecodeStatus::kOk);
  EXPECT_EQ(d.flags, 0u);
}

TEST(ArmBridgeRoundTrip, BothCrc32ImplementationsAgree) {
  const char* check = "123456789";
  const auto* c = reinterpret_cast<const std::uint8_t*>(check);
  EXPECT_EQ(emulator::Crc32Ieee(c, 9), 0xCBF43926u);
  EXPECT_EQ(ab::Crc32(c, 9), 0xCBF43926u);
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> byte(0, 255), length(0, 400);
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(length(rng)));
    for (auto& b : buf) b = static_cast<std::uint8_t>(byte(rng));
    ASSERT_EQ(emulator::Crc32Ieee(buf.data(), buf.size()), ab::Crc32(buf.data(), buf.size()))
        << "buffer " << i << " of " << buf.size() << " bytes";
  }
}

}  // namespace
}  // namespace waco
