// The Xbus codec against byte arrays written out by hand from docs/hil_wire.md
// (FA FF MID LEN DATA CS, big-endian, the sum of every byte after FA is 0 mod 256).
#include "waco/drivers/xsens/xbus_protocol.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "waco/drivers/clock.hpp"

namespace waco::drivers::xsens {
namespace {

using Bytes = std::vector<std::uint8_t>;

// One MTData2 sample, every packet of the contract, in the contract's order:
// PacketCounter 7, SampleTimeFine 10000 ticks (1 s), Acceleration (0, 0, 9.81),
// RateOfTurn (1, -0.5, 0.25), StatusWord 3 (self-test ok, filter valid).
const Bytes kSamplePayload = {
    0x10, 0x20, 0x02, 0x00, 0x07,                                //
    0x10, 0x60, 0x04, 0x00, 0x00, 0x27, 0x10,                    //
    0x40, 0x20, 0x0C, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x41, 0x1C, 0xF5, 0xC3,  //
    0x80, 0x20, 0x0C, 0x3F, 0x80, 0x00, 0x00, 0xBF, 0x00, 0x00, 0x00, 0x3E, 0x80, 0x00, 0x00,  //
    0xE0, 0x20, 0x04, 0x00, 0x00, 0x00, 0x03};
Bytes SampleMessage() {
  Bytes m = {0xFA, 0xFF, 0x36, 0x31};   // 49 data bytes
  m.insert(m.end(), kSamplePayload.begin(), kSamplePayload.end());
  m.push_back(0x46);
  return m;
}
const Bytes kGoToConfigAck = {0xFA, 0xFF, 0x31, 0x00, 0xD0};
const Bytes kDeviceIdMessage = {0xFA, 0xFF, 0x01, 0x04, 0x03, 0x70, 0x00, 0x01, 0x88};

void Feed(XbusParser& p, const Bytes& b) { p.Feed(b.data(), b.size()); }
Bytes Cat(std::initializer_list<Bytes> parts) {
  Bytes all;
  for (const Bytes& b : parts) all.insert(all.end(), b.begin(), b.end());
  return all;
}
std::vector<Message> All(XbusParser& p) {
  std::vector<Message> out;
  Message m;
  while (p.Next(m)) out.push_back(m);
  return out;
}

TEST(XbusEncode, CommandsAreTheContractBytes) {
  EXPECT_EQ(EncodeGoToConfig(), (Bytes{0xFA, 0xFF, 0x30, 0x00, 0xD1}));
  EXPECT_EQ(EncodeReqDid(), (Bytes{0xFA, 0xFF, 0x00, 0x00, 0x01}));
  EXPECT_EQ(EncodeReqConfiguration(), (Bytes{0xFA, 0xFF, 0x0C, 0x00, 0xF5}));
  EXPECT_EQ(EncodeGoToMeasurement(), (Bytes{0xFA, 0xFF, 0x10, 0x00, 0xF1}));
}

TEST(XbusEncode, SetOutputConfigurationListsIdAndFrequencyBigEndian) {
  const Bytes expected = {0xFA, 0xFF, 0xC0, 0x14,                   //
                          0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF,  //
                          0x40, 0x20, 0x00, 0xFA, 0x80, 0x20, 0x00, 0xFA,  // 250 Hz
                          0xE0, 0x20, 0xFF, 0xFF, 0x9F};
  EXPECT_EQ(EncodeSetOutputConfiguration({{0x1020, 0xFFFF}, {0x1060, 0xFFFF}, {0x4020, 250}, {0x8020, 250},
                                          {0xE020, 0xFFFF}}),
            expected);
}

TEST(XbusEncode, LongDataUsesTheExtendedLength) {
  const Bytes data(300, 0x01);
  const Bytes m = EncodeMessage(0x36, data);
  ASSERT_EQ(m.size(), 6u + 300u + 1u);
  EXPECT_EQ(Bytes(m.begin(), m.begin() + 6), (Bytes{0xFA, 0xFF, 0x36, 0xFF, 0x01, 0x2C}));
  EXPECT_EQ(m.back(), 0x73);
  // 254 bytes is the longest standard length.
  EXPECT_EQ(EncodeMessage(0x36, Bytes(254, 0))[3], 254);
  EXPECT_EQ(EncodeMessage(0x36, Bytes(255, 0))[3], 0xFF);
  EXPECT_THROW(EncodeMessage(0x36, Bytes(70000, 0)), std::invalid_argument);
}

TEST(XbusParse, DeliversAMessageAndItsData) {
  XbusParser p;
  Feed(p, kDeviceIdMessage);
  const auto msgs = All(p);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].mid, kDeviceIdMessage[2]);
  EXPECT_EQ(msgs[0].data, (Bytes{0x03, 0x70, 0x00, 0x01}));
  EXPECT_EQ(DecodeDeviceId(msgs[0]), 0x03700001u);
  EXPECT_EQ(p.stats().messages, 1u);
  EXPECT_EQ(p.stats().skipped_bytes, 0u);
}

TEST(XbusParse, ResynchronizesOnFaFfAfterGarbage) {
  XbusParser p;
  // Garbage with a lone FA and an FA followed by another bus id.
  const Bytes garbage = {0x00, 0x13, 0xFA, 0x10, 0xFA, 0xFE, 0x37, 0x55};
  Feed(p, Cat({garbage, kGoToConfigAck, {0x01, 0x02}, kDeviceIdMessage}));
  const auto msgs = All(p);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].mid, 0x31);
  EXPECT_EQ(msgs[1].mid, 0x01);
  EXPECT_EQ(p.stats().skipped_bytes, garbage.size() + 2);
  EXPECT_EQ(p.stats().checksum_failures, 0u);
}

TEST(XbusParse, AFalsePreambleInGarbageDoesNotHideTheNextMessage) {
  XbusParser p;
  // FA FF 36 05 claims 5 data bytes: the real message's first bytes complete it,
  // its checksum fails, and the parser finds the real message one byte later.
  Feed(p, Cat({{0xFA, 0xFF, 0x36, 0x05}, SampleMessage(), kGoToConfigAck}));
  const auto msgs = All(p);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].mid, kMtData2);
  EXPECT_EQ(msgs[1].mid, kGoToConfigAck[2]);
  EXPECT_EQ(p.stats().checksum_failures, 1u);
  EXPECT_EQ(p.stats().skipped_bytes, 4u);
}

TEST(XbusParse, BadChecksumIsCountedAndSkipped) {
  XbusParser p;
  Bytes bad = kDeviceIdMessage;
  bad.back() ^= 0x01;
  Feed(p, Cat({bad, kGoToConfigAck}));
  const auto msgs = All(p);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].mid, 0x31);
  EXPECT_EQ(p.stats().checksum_failures, 1u);
  EXPECT_EQ(p.stats().skipped_bytes, bad.size());
}

TEST(XbusParse, MessagesCutAcrossFeedsWaitForTheRest) {
  XbusParser p;
  const Bytes stream = Cat({SampleMessage(), kDeviceIdMessage, SampleMessage()});
  Message m;
  std::vector<Message> msgs;
  for (std::uint8_t b : stream) {   // one byte at a time: every possible cut
    p.Feed(&b, 1);
    while (p.Next(m)) msgs.push_back(m);
  }
  ASSERT_EQ(msgs.size(), 3u);
  EXPECT_EQ(msgs[0].data, kSamplePayload);
  EXPECT_EQ(msgs[1].mid, 0x01);
  EXPECT_EQ(msgs[2].data, kSamplePayload);
  EXPECT_EQ(p.stats().skipped_bytes, 0u);
  EXPECT_EQ(p.buffered_bytes(), 0u);
}

TEST(XbusParse, ExtendedLengthMessageInThreeFeeds) {
  // FA FF 36 FF 01 2C, 300 data bytes 0x01, checksum 0x73 (by hand: 0xFF + 0x36
  // + 0xFF + 0x01 + 0x2C + 300 = 0x38D; 0x100 - 0x8D = 0x73).
  Bytes m = {0xFA, 0xFF, 0x36, 0xFF, 0x01, 0x2C};
  m.insert(m.end(), 300, 0x01);
  m.push_back(0x73);
  XbusParser p;
  Message out;
  p.Feed(m.data(), 5);
  EXPECT_FALSE(p.Next(out));
  p.Feed(m.data() + 5, 100);
  EXPECT_FALSE(p.Next(out));
  p.Feed(m.data() + 105, m.size() - 105);
  ASSERT_TRUE(p.Next(out));
  EXPECT_EQ(out.mid, 0x36);
  EXPECT_EQ(out.data, Bytes(300, 0x01));
}

TEST(XbusParse, ImpossibleExtendedLengthIsGarbage) {
  XbusParser p;   // max 2048 data bytes
  Feed(p, Cat({{0xFA, 0xFF, 0x36, 0xFF, 0x10, 0x00}, kGoToConfigAck}));   // claims 4096
  const auto msgs = All(p);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].mid, 0x31);
  EXPECT_EQ(p.stats().oversize_lengths, 1u);
  EXPECT_EQ(p.stats().skipped_bytes, 6u);
}

TEST(XbusParse, PreambleBytesInsideDataAreData) {
  XbusParser p;
  // DeviceID whose id is FA FF FA FF: 0xFF + 0x01 + 0x04 + 2 * (0xFA + 0xFF) = 0x4F6 -> CS 0x0A.
  Feed(p, {0xFA, 0xFF, 0x01, 0x04, 0xFA, 0xFF, 0xFA, 0xFF, 0x0A});
  const auto msgs = All(p);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(DecodeDeviceId(msgs[0]), 0xFAFFFAFFu);
}

TEST(XbusDecode, MtData2WithEveryContractPacket) {
  XbusParser p;
  Feed(p, SampleMessage());
  Message m;
  ASSERT_TRUE(p.Next(m));
  const auto d = DecodeMtData2(m);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->packet_counter, 7);
  EXPECT_EQ(d->sample_time_fine, 10000u);
  EXPECT_DOUBLE_EQ(SampleTimeFineToSeconds(*d->sample_time_fine), 1.0);
  ASSERT_TRUE(d->acceleration_mps2.has_value());
  EXPECT_EQ(*d->acceleration_mps2, (std::array<float, 3>{0.f, 0.f, 9.81f}));
  ASSERT_TRUE(d->rate_of_turn_radps.has_value());
  EXPECT_EQ(*d->rate_of_turn_radps, (std::array<float, 3>{1.f, -0.5f, 0.25f}));
  EXPECT_EQ(d->status_word, 3u);
  EXPECT_EQ(d->unknown_packets, 0);
}

TEST(XbusDecode, UnknownDataIdsAreSkippedBySize) {
  const Bytes payload = {
      0x20, 0x10, 0x10, 0x3F, 0x80, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,   // Quaternion, 16 bytes
      0x40, 0x20, 0x0C, 0, 0, 0, 0, 0, 0, 0, 0, 0x41, 0x1C, 0xF5, 0xC3,          // Acceleration
      0x08, 0x10, 0x04, 0x41, 0xC8, 0x00, 0x00,                                  // Temperature 25 C
      0x40, 0x23, 0x18,                                                          // Acceleration as double:
      0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,    // 24 bytes
      0x10, 0x20, 0x02, 0xFF, 0xFF};                                             // PacketCounter 65535
  const auto d = DecodeMtData2(payload.data(), payload.size());
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->unknown_packets, 3);
  EXPECT_EQ(d->packet_counter, 0xFFFF);
  ASSERT_TRUE(d->acceleration_mps2.has_value());
  EXPECT_FLOAT_EQ((*d->acceleration_mps2)[2], 9.81f);
  EXPECT_FALSE(d->rate_of_turn_radps.has_value());
  EXPECT_FALSE(d->sample_time_fine.has_value());
  EXPECT_FALSE(d->status_word.has_value());
}

TEST(XbusDecode, MalformedMtData2IsRefused) {
  // A packet running past the end.
  const Bytes past_end = {0x10, 0x20, 0x02, 0x00};
  EXPECT_FALSE(DecodeMtData2(past_end.data(), past_end.size()).has_value());
  // Trailing bytes shorter than a packet header.
  const Bytes trailing = {0x10, 0x20, 0x02, 0x00, 0x07, 0x10, 0x60};
  EXPECT_FALSE(DecodeMtData2(trailing.data(), trailing.size()).has_value());
  // A known id with a size other than the contract's.
  const Bytes wrong_size = {0x10, 0x60, 0x02, 0x00, 0x07};
  EXPECT_FALSE(DecodeMtData2(wrong_size.data(), wrong_size.size()).has_value());
  // Empty data is a sample with nothing in it.
  EXPECT_TRUE(DecodeMtData2(nullptr, 0).has_value());
}

TEST(XbusDecode, ErrorAnswerCarriesItsCode) {
  XbusParser p;
  Feed(p, {0xFA, 0xFF, 0x42, 0x01, 0x21, 0x9D, 0xFA, 0xFF, 0x42, 0x01, 0x04, 0xBA});
  const auto msgs = All(p);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(DecodeError(msgs[0]), 0x21);
  EXPECT_EQ(DecodeError(msgs[1]), 0x04);
  EXPECT_EQ(ErrorCodeName(0x21), "0x21 (invalid parameter)");
  EXPECT_EQ(ErrorCodeName(0x04), "0x04 (invalid message)");
  EXPECT_FALSE(DecodeError(Message{kError, {}}).has_value());
  EXPECT_FALSE(DecodeError(Message{xsens::kDeviceId, {0x21}}).has_value());
}

TEST(XbusDecode, OutputConfigurationEcho) {
  const Message echo{0xC1, {0x10, 0x20, 0xFF, 0xFF, 0x40, 0x20, 0x00, 0xFA}};
  const auto list = DecodeOutputConfiguration(echo);
  ASSERT_TRUE(list.has_value());
  EXPECT_EQ(*list, (std::vector<OutputConfig>{{0x1020, 0xFFFF}, {0x4020, 250}}));
  EXPECT_FALSE(DecodeOutputConfiguration(Message{0xC1, {0x10, 0x20, 0xFF}}).has_value());
}

TEST(XbusDecode, LegacyConfiguration) {
  Bytes data(118, 0);
  data[0] = 0x03, data[1] = 0x70, data[2] = 0x00, data[3] = 0x01;   // master device id
  data[4] = 0x01, data[5] = 0xCD;                                   // sampling period 461 / 115200 s
  data[6] = 0x00, data[7] = 0x00;                                   // output skip factor
  data[96] = 0x00, data[97] = 0x01;                                 // number of devices
  data[98] = 0x03, data[99] = 0x70, data[100] = 0x00, data[101] = 0x01;
  const auto c = DecodeConfiguration(Message{0x0D, data});
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->master_device_id, 0x03700001u);
  EXPECT_EQ(c->sampling_period_ticks, 461);
  EXPECT_NEAR(c->sampling_period_s(), 461.0 / 115200.0, 1e-12);
  EXPECT_EQ(c->number_of_devices, 1);
  EXPECT_EQ(c->device_id, 0x03700001u);
  data.pop_back();
  EXPECT_FALSE(DecodeConfiguration(Message{0x0D, data}).has_value());
}

TEST(XbusDecode, StatusWordFaults) {
  EXPECT_EQ(DescribeStatusFault(0x3), "");
  EXPECT_EQ(DescribeStatusFault(0x1), "");   // filter not valid is no fault
  EXPECT_EQ(DescribeStatusFault(0x2), "self-test failed (status word 0x00000002)");
  EXPECT_EQ(DescribeStatusFault(0x0503), "accelerometer clipping on x, z (status word 0x00000503)");
  EXPECT_EQ(DescribeStatusFault(0x1003), "gyroscope clipping on y (status word 0x00001003)");
  EXPECT_EQ(DescribeStatusFault(0x3802), "self-test failed; gyroscope clipping on x, y, z (status word 0x00003802)");
}

TEST(XbusTime, SampleTimeFineDayWrapThroughClockMapper) {
  // 250 Hz (40 ticks) from 0.01 s before the day's end: the device time wraps
  // from 863,999,980 ticks to 20. The robot receives every sample 2 ms after
  // it was taken, and its clock reads device time - 86399.5 s.
  ClockMapper mapper({kSampleTimeFineWrapS, 2.0});
  std::uint32_t ticks = kSampleTimeFineWrapTicks - 100;
  const double t0_robot_s = 0.5 - 0.01;
  for (int i = 0; i < 10; ++i) {
    const double t_robot_s = t0_robot_s + 0.004 * i;
    const double mapped_s = mapper.ToRobot(SampleTimeFineToSeconds(ticks), t_robot_s + 0.002);
    EXPECT_NEAR(mapped_s, t_robot_s + 0.002, 1e-9) << "sample " << i;   // constant delay: offset is it
    ticks = (ticks + 40) % kSampleTimeFineWrapTicks;
  }
  EXPECT_EQ(mapper.wraps(), 1u);
  EXPECT_NEAR(mapper.last_device_s(), 86400.0 - 0.01 + 9 * 0.004, 1e-9);
  EXPECT_DOUBLE_EQ(kSampleTimeFineWrapS, 86400.0);
}

TEST(XbusParse, ParamsAreValidated) {
  EXPECT_THROW(XbusParser(XbusParser::Params{0}), std::invalid_argument);
  EXPECT_THROW(XbusParser(XbusParser::Params{70000}), std::invalid_argument);
}

}  // namespace
}  // namespace waco::drivers::xsens
