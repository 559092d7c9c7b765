// The arm bridge: the frame codec against bytes written out from
// docs/hil_wire.md ("Arm"), and the driver against a fake arm on a UDP socket.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/support/test_helpers.hpp"
#include "waco/common/posix_io.hpp"
#include "waco/drivers/arm_bridge/arm_bridge_driver.hpp"
#include "waco/drivers/arm_bridge/arm_bridge_protocol.hpp"

namespace waco::drivers::arm_bridge {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test::WaitUntil;
using test::WhatThrown;

// Little-endian writers and readers of the test's own, byte by byte.
void PutU(Bytes& b, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[at + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
std::uint64_t GetU(const Bytes& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}
void PutF64(Bytes& b, std::size_t at, double d) {
  std::uint64_t bits;
  std::memcpy(&bits, &d, 8);
  PutU(b, at, bits, 8);
}
double GetF64(const Bytes& b, std::size_t at) {
  const std::uint64_t bits = GetU(b, at, 8);
  double d;
  std::memcpy(&d, &bits, 8);
  return d;
}
void SealCrc(Bytes& b) { PutU(b, 168, Crc32(b.data(), 168), 4); }

// A state frame laid out as the contract's table: positions j + 0.1, velocities
// -(j + 1), torques 10 j (unless given).
Bytes StateBytes(std::uint32_t seq, std::uint64_t time_us, std::uint8_t mode = 0, std::uint8_t flags = 0,
                 double p0 = 0.1) {
  Bytes b(172, 0);
  b[0] = 'W';
  b[1] = 'A';
  b[2] = 'S';
  b[3] = '1';
  PutU(b, 4, 1, 2);
  PutU(b, 6, 172, 2);
  PutU(b, 8, seq, 4);
  PutU(b, 12, time_us, 8);
  b[20] = mode;
  b[21] = flags;
  for (int j = 0; j < 6; ++j) {
    PutF64(b, 24 + 8 * j, j == 0 ? p0 : j + 0.1);
    PutF64(b, 72 + 8 * j, -(j + 1.0));
    PutF64(b, 120 + 8 * j, 10.0 * j);
  }
  SealCrc(b);
  return b;
}

// ---------------------------------------------------------------- protocol

TEST(ArmBridgeProtocol, Crc32MatchesTheIeeeCheckValues) {
  const std::string check = "123456789";
  EXPECT_EQ(Crc32(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0xCBF43926u);
  EXPECT_EQ(Crc32(nullptr, 0), 0x00000000u);
  const std::string a = "a";
  EXPECT_EQ(Crc32(reinterpret_cast<const std::uint8_t*>(a.data()), a.size()), 0xE8B7BE43u);
  const std::string fox = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(Crc32(reinterpret_cast<const std::uint8_t*>(fox.data()), fox.size()), 0x414FA339u);
}

TEST(ArmBridgeProtocol, DecodesAHandBuiltStateFrame) {
  Bytes b(172, 0);
  const std::uint8_t head[] = {0x57, 0x41, 0x53, 0x31,  0x01, 0x00,  0xAC, 0x00,  0x78, 0x56, 0x34, 0x12,
                               0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,  0x01,  0x12,  0x00, 0x00};
  std::memcpy(b.data(), head, sizeof(head));
  const std::uint8_t one[] = {0, 0, 0, 0, 0, 0, 0xF0, 0x3F};         // 1.0
  const std::uint8_t minus_two[] = {0, 0, 0, 0, 0, 0, 0x00, 0xC0};   // -2.0
  const std::uint8_t half[] = {0, 0, 0, 0, 0, 0, 0xE0, 0x3F};        // 0.5
  std::memcpy(b.data() + 24, one, 8);            // position 0
  std::memcpy(b.data() + 24 + 40, half, 8);      // position 5
  std::memcpy(b.data() + 72 + 8, minus_two, 8);  // velocity 1
  std::memcpy(b.data() + 120 + 16, half, 8);     // torque 2
  std::memcpy(b.data() + 120 + 40, one, 8);      // torque 5
  SealCrc(b);
  StateFrame f;
  ASSERT_EQ(DecodeState(b.data(), b.size(), f), DecodeStatus::kOk);
  EXPECT_EQ(f.sequence, 0x12345678u);
  EXPECT_EQ(f.arm_time_us, 0x0102030405060708ull);
  EXPECT_EQ(f.mode, 1);
  EXPECT_EQ(f.flags, 0x12);
  EXPECT_EQ(f.position_rad, (hal::ArmVector{1.0, 0, 0, 0, 0, 0.5}));
  EXPECT_EQ(f.velocity_radps, (hal::ArmVector{0, -2.0, 0, 0, 0, 0}));
  EXPECT_EQ(f.torque_Nm, (hal::ArmVector{0, 0, 0.5, 0, 0, 1.0}));
}

TEST(ArmBridgeProtocol, RejectsSizeMagicVersionLengthAndCrcInThatOrder) {
  StateFrame f;
  const Bytes good = StateBytes(1, 1000);
  ASSERT_EQ(DecodeState(good.data(), good.size(), f), DecodeStatus::kOk);
  f.sequence = 99;
  EXPECT_EQ(DecodeState(good.data(), 171, f), DecodeStatus::kSize);
  Bytes longer = good;
  longer.push_back(0);
  EXPECT_EQ(DecodeState(longer.data(), longer.size(), f), DecodeStatus::kSize);
  EXPECT_EQ(DecodeState(good.data(), 0, f), DecodeStatus::kSize);

  Bytes magic = good;
  magic[2] = 'C';   // a command frame's "WAC1"
  SealCrc(magic);
  EXPECT_EQ(DecodeState(magic.data(), magic.size(), f), DecodeStatus::kMagic);
  Bytes version = good;
  PutU(version, 4, 2, 2);
  SealCrc(version);
  EXPECT_EQ(DecodeState(version.data(), version.size(), f), DecodeStatus::kVersion);
  Bytes length = good;
  PutU(length, 6, 171, 2);
  SealCrc(length);
  EXPECT_EQ(DecodeState(length.data(), length.size(), f), DecodeStatus::kLength);
  Bytes crc = good;
  crc[100] ^= 0x01;   // a flipped bit in the velocities, CRC not resealed
  EXPECT_EQ(DecodeState(crc.data(), crc.size(), f), DecodeStatus::kCrc);
  Bytes crc_field = good;
  crc_field[170] ^= 0x80;
  EXPECT_EQ(DecodeState(crc_field.data(), crc_field.size(), f), DecodeStatus::kCrc);
  EXPECT_EQ(f.sequence, 99u);   // untouched by rejects
  EXPECT_STREQ(ToString(DecodeStatus::kCrc), "CRC mismatch");
}

TEST(ArmBridgeProtocol, EncodesTheCommandFrameByTheTable) {
  CommandFrame c;
  c.sequence = 0x01020304;
  c.time_us = 0x1122334455667788ull;
  c.mode = kModeTorque;
  c.flags = kCommandHoldHere;
  c.position_rad[0] = 1.0;
  c.velocity_radps[5] = -2.0;
  c.torque_Nm[2] = 0.5;
  const auto a = EncodeCommand(c);
  const Bytes b(a.begin(), a.end());
  ASSERT_EQ(b.size(), 172u);
  const Bytes head = {0x57, 0x41, 0x43, 0x31,  0x01, 0x00,  0xAC, 0x00,  0x04, 0x03, 0x02, 0x01,
                      0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11,  0x01,  0x01,  0x00, 0x00};
  EXPECT_EQ(Bytes(b.begin(), b.begin() + 24), head);
  EXPECT_EQ(Bytes(b.begin() + 24, b.begin() + 32), (Bytes{0, 0, 0, 0, 0, 0, 0xF0, 0x3F}));
  EXPECT_EQ(Bytes(b.begin() + 112, b.begin() + 120), (Bytes{0, 0, 0, 0, 0, 0, 0x00, 0xC0}));
  EXPECT_EQ(Bytes(b.begin() + 136, b.begin() + 144), (Bytes{0, 0, 0, 0, 0, 0, 0xE0, 0x3F}));
  for (std::size_t i = 32; i < 168; ++i)
    if ((i < 112 || i >= 120) && (i < 136 || i >= 144)) {
      EXPECT_EQ(b[i], 0) << "byte " << i;
    }
  EXPECT_EQ(GetU(b, 168, 4), Crc32(b.data(), 168));
}

// ---------------------------------------------------------------- a fake arm

struct FakeArm {
  common::UdpSocket socket = common::UdpSocket::Bind({"127.0.0.1", 0});
  int port() const { return socket.port(); }
  void Send(int to_port, const Bytes& b) { ASSERT_TRUE(socket.SendTo({"127.0.0.1", to_port}, b.data(), b.size())); }
  // The next command frame, or an empty one after 5 s.
  Bytes Receive() {
    Bytes b(512);
    const long n = socket.Receive(b.data(), b.size(), 5.0);
    b.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return b;
  }
};

ArmBridgeDriver::Params TestParams(int command_port) {
  ArmBridgeDriver::Params p;
  p.command = {"127.0.0.1", command_port};
  p.stale_after_s = 5.0;
  return p;
}

// ---------------------------------------------------------------- driver

TEST(ArmBridgeDriver, ParamsValidateNamesTheField) {
  ArmBridgeDriver::Params p = TestParams(1);
  p.command.port = 70000;
  const std::string what = WhatThrown<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(what.find("command.port = 70000"), std::string::npos) << what;
  p = TestParams(1);
  p.stale_after_s = 0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = TestParams(1);
  p.state.host = "arm.local";
  const std::string host_error = WhatThrown<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(host_error.find("state"), std::string::npos) << host_error;
  EXPECT_NE(host_error.find("arm.local"), std::string::npos) << host_error;
}

TEST(ArmBridgeDriver, StartThrowsNamingAnEndpointInUse) {
  RobotClock clock;
  clock.Start();
  FakeArm taken;
  ArmBridgeDriver::Params p = TestParams(1);
  p.state = {"127.0.0.1", taken.port()};
  ArmBridgeDriver driver(p, clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_NE(what.find("127.0.0.1:" + std::to_string(taken.port())), std::string::npos) << what;
}

TEST(ArmBridgeDriver, TakesStateFramesCountsGapsAndRejects) {
  RobotClock clock;
  clock.Start();
  FakeArm arm;
  ArmBridgeDriver driver(TestParams(arm.port()), clock);
  driver.Start();
  ASSERT_GT(driver.state_port(), 0);
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);   // nothing yet, within stale_after_s
  EXPECT_FALSE(driver.Latest().has_value());

  arm.Send(driver.state_port(), StateBytes(1, 5000000));
  ASSERT_TRUE(WaitUntil([&] { return driver.Counters().frames == 1; }));
  const auto first = driver.Latest();
  ASSERT_TRUE(first.has_value());
  EXPECT_NEAR(first->t_s, first->t_arrival_s, 1e-9);   // the first sample sets the offset
  EXPECT_TRUE(first->position_mode);
  EXPECT_EQ(first->position_rad, (hal::ArmVector{0.1, 1.1, 2.1, 3.1, 4.1, 5.1}));
  EXPECT_EQ(first->velocity_radps, (hal::ArmVector{-1, -2, -3, -4, -5, -6}));
  EXPECT_EQ(first->torque_Nm, (hal::ArmVector{0, 10, 20, 30, 40, 50}));

  arm.Send(driver.state_port(), StateBytes(2, 5010000));
  arm.Send(driver.state_port(), StateBytes(5, 5040000));   // 3 and 4 lost: 2 gaps
  arm.Send(driver.state_port(), StateBytes(4, 5030000));   // late: dropped
  arm.Send(driver.state_port(), StateBytes(5, 5040000));   // repeated: dropped
  Bytes bad_crc = StateBytes(6, 5050000);
  bad_crc[30] ^= 0x40;
  arm.Send(driver.state_port(), bad_crc);
  Bytes bad_magic = StateBytes(6, 5050000);
  bad_magic[0] = 'X';
  SealCrc(bad_magic);
  arm.Send(driver.state_port(), bad_magic);
  Bytes short_frame = StateBytes(6, 5050000);
  short_frame.resize(100);
  arm.Send(driver.state_port(), short_frame);
  arm.Send(driver.state_port(), StateBytes(6, 5050000, 7));   // no such mode
  arm.Send(driver.state_port(), StateBytes(6, 5050000, 1, 0, 0.25));
  ASSERT_TRUE(WaitUntil([&] { return driver.Counters().frames == 4; })) << driver.Counters().frames << " frames, "
      << driver.Counters().dropped << " dropped, " << driver.Counters().malformed << " malformed";
  const auto c = driver.Counters();
  EXPECT_EQ(c.gaps, 2u);
  EXPECT_EQ(c.dropped, 2u);
  EXPECT_EQ(c.checksum_failures, 1u);
  EXPECT_EQ(c.malformed, 3u);
  EXPECT_EQ(c.bytes, 9u * 172u + 100u);
  const auto last = driver.Latest();
  ASSERT_TRUE(last.has_value());
  EXPECT_FALSE(last->position_mode);   // mode 1: torque
  EXPECT_DOUBLE_EQ(last->position_rad[0], 0.25);
  EXPECT_LE(last->t_s, last->t_arrival_s + 1e-9);   // the offset is the smallest delay seen

  std::optional<hal::ArmJointState> out;
  driver.Drain(out);
  ASSERT_TRUE(out.has_value());
  EXPECT_DOUBLE_EQ(out->position_rad[0], 0.25);
  std::optional<hal::ArmJointState> none;
  driver.Drain(none);   // nothing new since
  EXPECT_FALSE(none.has_value());
}

TEST(ArmBridgeDriver, TakesAnArmRestart) {
  RobotClock clock;
  clock.Start();
  FakeArm arm;
  ArmBridgeDriver driver(TestParams(arm.port()), clock);
  driver.Start();
  arm.Send(driver.state_port(), StateBytes(100, 9000000));
  ASSERT_TRUE(WaitUntil([&] { return driver.Counters().frames == 1; }));
  arm.Send(driver.state_port(), StateBytes(1, 1000, 0, 0, 0.5));   // sequence and time start again
  ASSERT_TRUE(WaitUntil([&] { return driver.Counters().frames == 2; }));
  EXPECT_EQ(driver.Counters().dropped, 0u);
  EXPECT_DOUBLE_EQ(driver.Latest()->position_rad[0], 0.5);
  EXPECT_NEAR(driver.Latest()->t_s, driver.Latest()->t_arrival_s, 1e-9);   // mapping restarted
}

TEST(ArmBridgeDriver, HealthFollowsTheFlags) {
  RobotClock clock;
  clock.Start();
  FakeArm arm;
  ArmBridgeDriver driver(TestParams(arm.port()), clock);
  driver.Start();
  struct Case {
    std::uint8_t flags;
    hal::DeviceHealth health;
    const char* detail;
  };
  const Case cases[] = {
      {kStateHolding, hal::DeviceHealth::kHolding, "holding"},
      {kStateEmergencyStop | kStateJointLimit, hal::DeviceHealth::kEmergencyStop, "emergency stop, joint limit"},
      {kStateTorqueLimit, hal::DeviceHealth::kFault, "torque limit"},
      {kStateFault | kStateHolding, hal::DeviceHealth::kFault, "holding, fault"},
      {0, hal::DeviceHealth::kOk, ""},
  };
  std::uint32_t seq = 1;
  for (const Case& k : cases) {
    arm.Send(driver.state_port(), StateBytes(seq, 1000 * seq, 0, k.flags));
    ASSERT_TRUE(WaitUntil([&] { return driver.Counters().frames == seq; }));
    const hal::DeviceStatus h = driver.Health(clock.Now());
    EXPECT_EQ(h.health, k.health) << int(k.flags);
    EXPECT_NE(h.detail.find(k.detail), std::string::npos) << h.detail;
    ++seq;
  }
}

TEST(ArmBridgeDriver, StaleWithoutStateFrames) {
  RobotClock clock;
  clock.Start();
  FakeArm arm;
  ArmBridgeDriver::Params p = TestParams(arm.port());
  p.stale_after_s = 0.05;
  ArmBridgeDriver driver(p, clock);
  driver.Start();
  ASSERT_TRUE(WaitUntil([&] { return driver.Health(clock.Now()).health == hal::DeviceHealth::kStale; }));
  EXPECT_NE(driver.Health(clock.Now()).detail.find("no state frame since start"), std::string::npos);
  driver.Stop();
  driver.Stop();
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kFault);   // stopped
}

TEST(ArmBridgeDriver, SendsOneCommandFramePerCall) {
  RobotClock clock;
  clock.Start();
  FakeArm arm;
  ArmBridgeDriver driver(TestParams(arm.port()), clock);
  driver.Start();
  hal::ArmCommand cmd;
  cmd.mode = hal::ArmMode::kTorque;
  cmd.position_rad = {0.5, 0, 0, 0, 0, -0.5};
  cmd.velocity_radps[1] = 0.25;
  cmd.torque_Nm[4] = -3.0;
  const auto before_us = static_cast<std::uint64_t>(clock.Now() * 1e6);
  driver.SetCommand(cmd);
  cmd.mode = hal::ArmMode::kJointPosition;
  driver.SetCommand(cmd);
  const auto after_us = static_cast<std::uint64_t>(clock.Now() * 1e6) + 1;
  const Bytes a = arm.Receive(), b = arm.Receive();
  ASSERT_EQ(a.size(), 172u);
  ASSERT_EQ(b.size(), 172u);
  EXPECT_EQ(Bytes(a.begin(), a.begin() + 8), (Bytes{'W', 'A', 'C', '1', 0x01, 0x00, 0xAC, 0x00}));
  EXPECT_EQ(GetU(a, 8, 4), 1u);
  EXPECT_EQ(GetU(b, 8, 4), 2u);
  EXPECT_GE(GetU(a, 12, 8), before_us);
  EXPECT_LE(GetU(a, 12, 8), GetU(b, 12, 8));
  EXPECT_LE(GetU(b, 12, 8), after_us);
  EXPECT_EQ(a[20], 1);   // torque
  EXPECT_EQ(b[20], 0);   // joint position
  EXPECT_EQ(a[21], 0);   // flags
  EXPECT_EQ(GetF64(a, 24), 0.5);
  EXPECT_EQ(GetF64(a, 24 + 40), -0.5);
  EXPECT_EQ(GetF64(a, 72 + 8), 0.25);
  EXPECT_EQ(GetF64(a, 120 + 32), -3.0);
  EXPECT_EQ(GetU(a, 168, 4), Crc32(a.data(), 168));
  EXPECT_EQ(driver.Counters().sent, 2u);
  // Nothing more: the driver never repeats a command on its own.
  Bytes extra(512);
  EXPECT_EQ(arm.socket.Receive(extra.data(), extra.size(), 0.1), 0);
}

TEST(ArmBridgeDriver, WithoutACommandEndpointCommandsAreDroppedAndSaid) {
  RobotClock clock;
  clock.Start();
  FakeArm arm;
  ArmBridgeDriver driver(TestParams(0), clock);
  driver.Start();
  driver.SetCommand(hal::ArmCommand{});
  EXPECT_EQ(driver.Counters().dropped, 1u);
  hal::DeviceStatus h = driver.Health(clock.Now());
  EXPECT_EQ(h.health, hal::DeviceHealth::kFault);
  EXPECT_NE(h.detail.find("no command endpoint"), std::string::npos) << h.detail;
  driver.SetCommandEndpoint({"127.0.0.1", arm.port()});
  driver.SetCommand(hal::ArmCommand{});
  const Bytes a = arm.Receive();
  ASSERT_EQ(a.size(), 172u);
  EXPECT_EQ(GetU(a, 8, 4), 2u);   // the sequence counts every frame built
  EXPECT_EQ(driver.Health(clock.Now()).health, hal::DeviceHealth::kOk);
}

}  // namespace
}  // namespace waco::drivers::arm_bridge
