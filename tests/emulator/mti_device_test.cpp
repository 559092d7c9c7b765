// The emulator's MTi-100 against messages written out by hand from the contract
// (docs/hil_wire.md, "Xsens MTi-100"): FA FF MID LEN DATA CS, big-endian, the
// sum of every byte after FA (CS included) 0 mod 256.
#include "waco/emulator/mti_device.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace waco::emulator {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes Concat(std::initializer_list<Bytes> parts) {
  Bytes all;
  for (const Bytes& p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}

Bytes Feed(MtiDevice& d, const Bytes& in) {
  Bytes out;
  d.OnBytes(in.data(), in.size(), out);
  return out;
}

// The checksum rule, applied to an answer: the sum after FA is 0 mod 256.
bool ChecksumHolds(const Bytes& m) {
  unsigned sum = 0;
  for (std::size_t i = 1; i < m.size(); ++i) sum += m[i];
  return (sum & 0xFF) == 0;
}

const Bytes kGoToConfig{0xFA, 0xFF, 0x30, 0x00, 0xD1};
const Bytes kGoToConfigAck{0xFA, 0xFF, 0x31, 0x00, 0xD0};
const Bytes kReqDid{0xFA, 0xFF, 0x00, 0x00, 0x01};
const Bytes kDeviceId{0xFA, 0xFF, 0x01, 0x04, 0x03, 0x70, 0x00, 0x01, 0x88};
const Bytes kGoToMeasurement{0xFA, 0xFF, 0x10, 0x00, 0xF1};
const Bytes kGoToMeasurementAck{0xFA, 0xFF, 0x11, 0x00, 0xF0};
const Bytes kReqConfiguration{0xFA, 0xFF, 0x0C, 0x00, 0xF5};
// All five packets: counter, time, status with every sample (0xFFFF), acceleration
// and rate of turn at 250 Hz (0x00FA).
const Bytes kSetOutput{0xFA, 0xFF, 0xC0, 0x14, 0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF, 0x40,
                       0x20, 0x00, 0xFA, 0x80, 0x20, 0x00, 0xFA, 0xE0, 0x20, 0xFF, 0xFF, 0x9F};
const Bytes kSetOutputAck{0xFA, 0xFF, 0xC1, 0x14, 0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF, 0x40,
                          0x20, 0x00, 0xFA, 0x80, 0x20, 0x00, 0xFA, 0xE0, 0x20, 0xFF, 0xFF, 0x9E};
const Bytes kErrorInvalidParameter{0xFA, 0xFF, 0x42, 0x01, 0x21, 0x9D};
const Bytes kErrorInvalidMessage{0xFA, 0xFF, 0x42, 0x01, 0x04, 0xBA};

hal::ImuSample Sample(double t_s) {
  hal::ImuSample s;
  s.t_s = t_s;
  s.specific_force_mps2 = {0.0, 0.0, 9.81};
  s.angular_velocity_radps = {0.1, -0.2, 0.0};
  return s;
}

TEST(MtiDevice, GoToConfigIsAcknowledged) {
  MtiDevice d(MtiDeviceParams{});
  EXPECT_FALSE(d.measuring());
  EXPECT_EQ(Feed(d, kGoToConfig), kGoToConfigAck);
  EXPECT_EQ(d.counters().messages, 1u);
}

TEST(MtiDevice, IdentityRequests) {
  MtiDevice d(MtiDeviceParams{});
  EXPECT_EQ(Feed(d, kReqDid), kDeviceId);
  // ReqProductCode FA FF 1C 00 E5 -> 0x1D "MTi-100-2A8G4".
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0x1C, 0x00, 0xE5}),
            (Bytes{0xFA, 0xFF, 0x1D, 0x0D, 'M', 'T', 'i', '-', '1', '0', '0', '-', '2', 'A', '8', 'G', '4', 0xBC}));
  // ReqFWRev FA FF 12 00 EF -> 0x13 1.8.2.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0x12, 0x00, 0xEF}), (Bytes{0xFA, 0xFF, 0x13, 0x03, 0x01, 0x08, 0x02, 0xE0}));
  // WakeUp FA FF 3E 00 C3 -> WakeUpAck 0x3F.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0x3E, 0x00, 0xC3}), (Bytes{0xFA, 0xFF, 0x3F, 0x00, 0xC2}));
}

TEST(MtiDevice, FullHandshakeThenStreams) {
  MtiDevice d(MtiDeviceParams{});
  // The driver's sequence in one write.
  const Bytes in = Concat({kGoToConfig, kReqDid, kSetOutput, kReqConfiguration, kGoToMeasurement});
  const Bytes out = Feed(d, in);
  EXPECT_EQ(d.counters().messages, 5u);
  EXPECT_TRUE(d.measuring());
  std::size_t at = 0;
  auto take = [&](std::size_t n) {
    Bytes b(out.begin() + static_cast<std::ptrdiff_t>(at), out.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
    return b;
  };
  ASSERT_EQ(out.size(), 5u + 9u + 25u + (5u + 118u) + 5u);
  EXPECT_EQ(take(5), kGoToConfigAck);
  EXPECT_EQ(take(9), kDeviceId);
  EXPECT_EQ(take(25), kSetOutputAck);
  const Bytes config = take(123);
  EXPECT_EQ(take(5), kGoToMeasurementAck);
  // Configuration: FA FF 0D 76 (118 bytes), legacy layout.
  EXPECT_EQ(config[0], 0xFA);
  EXPECT_EQ(config[1], 0xFF);
  EXPECT_EQ(config[2], 0x0D);
  EXPECT_EQ(config[3], 0x76);
  EXPECT_TRUE(ChecksumHolds(config));
  const std::uint8_t* c = config.data() + 4;
  EXPECT_EQ(Bytes(c, c + 4), (Bytes{0x03, 0x70, 0x00, 0x01}));   // master device id
  EXPECT_EQ(Bytes(c + 4, c + 6), (Bytes{0x01, 0xCD}));           // 115200 / 250 = 460.8 -> 461
  EXPECT_EQ(Bytes(c + 6, c + 8), (Bytes{0x00, 0x00}));           // output skip factor
  for (int i = 8; i < 96; ++i) EXPECT_EQ(c[i], 0) << "byte " << i;   // sync-in, date, time, reserved
  EXPECT_EQ(Bytes(c + 96, c + 98), (Bytes{0x00, 0x01}));         // one device
  EXPECT_EQ(Bytes(c + 98, c + 102), (Bytes{0x03, 0x70, 0x00, 0x01}));
  EXPECT_EQ(Bytes(c + 102, c + 104), (Bytes{0x00, 0x31}));       // 49 MTData2 bytes per sample
  for (int i = 110; i < 118; ++i) EXPECT_EQ(c[i], 0) << "byte " << i;

  // MTData2 at t = 0: counter 0, SampleTimeFine 86390 s x 10 kHz = 863,900,000 =
  // 0x337E1160, acceleration (0, 0, 9.81), rate of turn (0.1, -0.2, 0), status 3.
  Bytes sample;
  d.OnSample(Sample(0.0), sample);
  const Bytes expected{0xFA, 0xFF, 0x36, 0x31,
                       0x10, 0x20, 0x02, 0x00, 0x00,
                       0x10, 0x60, 0x04, 0x33, 0x7E, 0x11, 0x60,
                       0x40, 0x20, 0x0C, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x41, 0x1C, 0xF5, 0xC3,
                       0x80, 0x20, 0x0C, 0x3D, 0xCC, 0xCC, 0xCD, 0xBE, 0x4C, 0xCC, 0xCD, 0x00, 0x00, 0x00, 0x00,
                       0xE0, 0x20, 0x04, 0x00, 0x00, 0x00, 0x03,
                       0x59};
  EXPECT_EQ(sample, expected);
  // Second sample, 4 ms later: counter 1, 863,900,040 = 0x337E1188.
  sample.clear();
  d.OnSample(Sample(0.004), sample);
  ASSERT_EQ(sample.size(), expected.size());
  EXPECT_EQ(Bytes(sample.begin() + 7, sample.begin() + 9), (Bytes{0x00, 0x01}));
  EXPECT_EQ(Bytes(sample.begin() + 12, sample.begin() + 16), (Bytes{0x33, 0x7E, 0x11, 0x88}));
  EXPECT_TRUE(ChecksumHolds(sample));
  EXPECT_EQ(d.counters().samples_sent, 2u);
  // GoToConfig stops the stream.
  EXPECT_EQ(Feed(d, kGoToConfig), kGoToConfigAck);
  sample.clear();
  d.OnSample(Sample(0.008), sample);
  EXPECT_TRUE(sample.empty());
}

TEST(MtiDevice, NoStreamInConfigState) {
  MtiDevice d(MtiDeviceParams{});
  Bytes out;
  d.OnSample(Sample(0.0), out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(d.counters().samples_sent, 0u);
}

TEST(MtiDevice, SampleTimeFineWrapsAfterADay) {
  MtiDevice d(MtiDeviceParams{});
  Feed(d, kGoToMeasurement);
  Bytes out;
  // 86390 + 9.9999 s = 86399.9999 s -> 863,999,999 = 0x337F97FF; 86400.0001 s -> 1.
  d.OnSample(Sample(9.9999), out);
  EXPECT_EQ(Bytes(out.begin() + 12, out.begin() + 16), (Bytes{0x33, 0x7F, 0x97, 0xFF}));
  out.clear();
  d.OnSample(Sample(10.0001), out);
  EXPECT_EQ(Bytes(out.begin() + 12, out.begin() + 16), (Bytes{0x00, 0x00, 0x00, 0x01}));
}

TEST(MtiDevice, PacketCounterWraps) {
  MtiDevice d(MtiDeviceParams{});
  Feed(d, kGoToMeasurement);
  Bytes out;
  for (int i = 0; i < 65536; ++i) {
    out.clear();
    d.OnSample(Sample(i * 0.004), out);
  }
  EXPECT_EQ(Bytes(out.begin() + 7, out.begin() + 9), (Bytes{0xFF, 0xFF}));
  out.clear();
  d.OnSample(Sample(65536 * 0.004), out);
  EXPECT_EQ(Bytes(out.begin() + 7, out.begin() + 9), (Bytes{0x00, 0x00}));
}

TEST(MtiDevice, ConfiguredSubsetInContractOrder) {
  MtiDevice d(MtiDeviceParams{});
  // Acceleration at 250 Hz listed before the packet counter: FA FF C0 08 40 20 00 FA 10 20 FF FF B1.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x08, 0x40, 0x20, 0x00, 0xFA, 0x10, 0x20, 0xFF, 0xFF, 0xB1}),
            (Bytes{0xFA, 0xFF, 0xC1, 0x08, 0x40, 0x20, 0x00, 0xFA, 0x10, 0x20, 0xFF, 0xFF, 0xB0}));
  Feed(d, kGoToMeasurement);
  Bytes out;
  d.OnSample(Sample(0.0), out);
  EXPECT_EQ(out, (Bytes{0xFA, 0xFF, 0x36, 0x14, 0x10, 0x20, 0x02, 0x00, 0x00, 0x40, 0x20, 0x0C, 0x00, 0x00,
                        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x41, 0x1C, 0xF5, 0xC3, 0x04}));
}

TEST(MtiDevice, BadOutputConfigurationIsRefused) {
  MtiDevice d(MtiDeviceParams{});
  // Acceleration at 400 Hz (0x0190): invalid parameter.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x08, 0x40, 0x20, 0x01, 0x90, 0x10, 0x20, 0xFF, 0xFF, 0x1A}),
            kErrorInvalidParameter);
  // Acceleration "with every sample" (0xFFFF): only counter, time and status may.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x04, 0x40, 0x20, 0xFF, 0xFF, 0xDF}), kErrorInvalidParameter);
  // Quaternion 0x2010: not served.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x04, 0x20, 0x10, 0x00, 0xFA, 0x13}), kErrorInvalidParameter);
  // Acceleration in NED (0x4024): not served.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x04, 0x40, 0x24, 0x00, 0xFA, 0xDF}), kErrorInvalidParameter);
  // The packet counter twice.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x08, 0x10, 0x20, 0xFF, 0xFF, 0x10, 0x20, 0xFF, 0xFF, 0xDD}),
            kErrorInvalidParameter);
  // Three data bytes: not a list of (id, frequency).
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x03, 0x10, 0x20, 0xFF, 0x0F}), kErrorInvalidMessage);
  EXPECT_EQ(d.counters().errors_sent, 6u);
  // The configuration is unchanged: all five packets (49 bytes) stream.
  Feed(d, kGoToMeasurement);
  Bytes out;
  d.OnSample(Sample(0.0), out);
  EXPECT_EQ(out.size(), 5u + 49u);
}

TEST(MtiDevice, EmptySetOutputConfigurationReportsTheCurrentOne) {
  MtiDevice d(MtiDeviceParams{});
  Feed(d, kSetOutput);
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x00, 0x41}), kSetOutputAck);
}

TEST(MtiDevice, UnknownMidIsAnInvalidMessage) {
  MtiDevice d(MtiDeviceParams{});
  // SetBaudrate 0x18 is not served: FA FF 18 01 0D DB.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0x18, 0x01, 0x0D, 0xDB}), kErrorInvalidMessage);
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0x77, 0x00, 0x8A}), kErrorInvalidMessage);
  EXPECT_EQ(d.counters().errors_sent, 2u);
}

TEST(MtiDevice, ConfigMessagesRefusedWhileMeasuring) {
  MtiDevice d(MtiDeviceParams{});
  Feed(d, kGoToMeasurement);
  EXPECT_EQ(Feed(d, kSetOutput), kErrorInvalidMessage);
  EXPECT_EQ(Feed(d, kReqConfiguration), kErrorInvalidMessage);
  EXPECT_EQ(Feed(d, kReqDid), kDeviceId);
  EXPECT_TRUE(d.measuring());
}

TEST(MtiDevice, ResetReturnsToConfigAndRestartsTheCounter) {
  MtiDevice d(MtiDeviceParams{});
  Feed(d, kGoToMeasurement);
  Bytes out;
  d.OnSample(Sample(0.0), out);
  d.OnSample(Sample(0.004), out);
  // Reset FA FF 40 00 C1 -> FA FF 41 00 C0.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0x40, 0x00, 0xC1}), (Bytes{0xFA, 0xFF, 0x41, 0x00, 0xC0}));
  EXPECT_FALSE(d.measuring());
  Feed(d, kGoToMeasurement);
  out.clear();
  d.OnSample(Sample(0.008), out);
  EXPECT_EQ(Bytes(out.begin() + 7, out.begin() + 9), (Bytes{0x00, 0x00}));
}

TEST(MtiDevice, MessageSplitAcrossCalls) {
  MtiDevice d(MtiDeviceParams{});
  Bytes out;
  const Bytes in = Concat({kGoToConfig, kReqDid});
  for (std::size_t i = 0; i < in.size(); ++i) {
    d.OnBytes(&in[i], 1, out);
    if (i < 4) {
      EXPECT_TRUE(out.empty()) << "after byte " << i;
    }
  }
  EXPECT_EQ(out, Concat({kGoToConfigAck, kDeviceId}));
  EXPECT_EQ(d.counters().garbage_bytes, 0u);
}

TEST(MtiDevice, ExtendedLength) {
  MtiDevice d(MtiDeviceParams{});
  // MID 0x50 with 256 zero bytes: FA FF 50 FF 01 00 <256 x 00> CS, CS = 0x100 -
  // (0xFF + 0x50 + 0xFF + 0x01) mod 256 = 0xB1. Unknown MID: Error 0x04.
  Bytes m{0xFA, 0xFF, 0x50, 0xFF, 0x01, 0x00};
  m.insert(m.end(), 256, 0x00);
  m.push_back(0xB1);
  Bytes out;
  d.OnBytes(m.data(), 5, out);   // cut inside the extended length
  d.OnBytes(m.data() + 5, 100, out);
  EXPECT_TRUE(out.empty());
  d.OnBytes(m.data() + 105, m.size() - 105, out);
  EXPECT_EQ(out, kErrorInvalidMessage);
  EXPECT_EQ(d.counters().messages, 1u);
  EXPECT_EQ(d.counters().checksum_failures, 0u);
  // The short form in the extended encoding: GoToConfig as FA FF 30 FF 00 00 D2.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0x30, 0xFF, 0x00, 0x00, 0xD2}), kGoToConfigAck);
}

TEST(MtiDevice, ImpossibleExtendedLengthIsGarbage) {
  MtiDevice d(MtiDeviceParams{});
  // FA FF 50 FF FF FF: 65535 bytes, more than any MT message: a false preamble.
  const Bytes out = Feed(d, Concat({{0xFA, 0xFF, 0x50, 0xFF, 0xFF, 0xFF}, kGoToConfig}));
  EXPECT_EQ(out, kGoToConfigAck);
  EXPECT_EQ(d.counters().garbage_bytes, 6u);
}

TEST(MtiDevice, GarbageBeforeAMessageIsSkipped) {
  MtiDevice d(MtiDeviceParams{});
  // 00 11 FA 22: an FA not followed by FF is no preamble.
  EXPECT_EQ(Feed(d, Concat({{0x00, 0x11, 0xFA, 0x22}, kGoToConfig, {0x55}, kReqDid})),
            Concat({kGoToConfigAck, kDeviceId}));
  EXPECT_EQ(d.counters().garbage_bytes, 5u);
  EXPECT_EQ(d.counters().messages, 2u);
  // A lone FA at the end of a read may start a message.
  Bytes out;
  d.OnBytes(kGoToConfig.data(), 1, out);
  d.OnBytes(kGoToConfig.data() + 1, kGoToConfig.size() - 1, out);
  EXPECT_EQ(out, kGoToConfigAck);
}

TEST(MtiDevice, BadChecksumIsIgnoredAndCounted) {
  MtiDevice d(MtiDeviceParams{});
  const Bytes bad{0xFA, 0xFF, 0x30, 0x00, 0xD2};
  EXPECT_TRUE(Feed(d, bad).empty());
  EXPECT_EQ(d.counters().checksum_failures, 1u);
  EXPECT_EQ(d.counters().messages, 0u);
  // A corrupted length (0x30 instead of 0x00) swallows what follows until its
  // "checksum" fails; the parser then finds the messages inside it.
  const Bytes corrupted{0xFA, 0xFF, 0x30, 0x30, 0xD1};
  Bytes in = corrupted;
  for (int i = 0; i < 12; ++i) in.insert(in.end(), kGoToConfig.begin(), kGoToConfig.end());
  const Bytes out = Feed(d, in);
  EXPECT_EQ(d.counters().checksum_failures, 2u);
  Bytes twelve_acks;
  for (int i = 0; i < 12; ++i) twelve_acks.insert(twelve_acks.end(), kGoToConfigAck.begin(), kGoToConfigAck.end());
  EXPECT_EQ(out, twelve_acks);
}

TEST(MtiDevice, ParamsValidateNameTheField) {
  MtiDeviceParams p;
  p.imu_rate_hz = 250.5;
  try {
    MtiDevice d(p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("imu_rate_hz"), std::string::npos) << e.what();
  }
  p = MtiDeviceParams{};
  p.clock_offset_s = -1.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(MtiDevice, OtherRateAcceptsOnlyThatRate) {
  MtiDeviceParams p;
  p.imu_rate_hz = 400.0;
  MtiDevice d(p);
  // 400 Hz = 0x0190: accepted now; 250 Hz refused.
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x04, 0x80, 0x20, 0x01, 0x90, 0x0C}),
            (Bytes{0xFA, 0xFF, 0xC1, 0x04, 0x80, 0x20, 0x01, 0x90, 0x0B}));
  EXPECT_EQ(Feed(d, {0xFA, 0xFF, 0xC0, 0x04, 0x80, 0x20, 0x00, 0xFA, 0xA3}), kErrorInvalidParameter);
}

}  // namespace
}  // namespace waco::emulator
