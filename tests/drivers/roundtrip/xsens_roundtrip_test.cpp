// Xsens MTi-100 cross-check: the driver's Xbus commands (drivers/xsens) into the
// emulator's MtiDevice (sim/emulator), its answers and samples back through the
// driver's parser and decoders (docs/hil_wire.md, "Xsens MTi-100").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "waco/drivers/clock.hpp"
#include "waco/drivers/xsens/xbus_protocol.hpp"
#include "waco/emulator/mti_device.hpp"

namespace waco {
namespace {

namespace xs = drivers::xsens;

const std::vector<xs::OutputConfig> kWacoOutputs = {
    {xs::kPacketCounterId, xs::kFrequencyEverySample}, {xs::kSampleTimeFineId, xs::kFrequencyEverySample},
    {xs::kAccelerationId, 250},                        {xs::kRateOfTurnId, 250},
    {xs::kStatusWordId, xs::kFrequencyEverySample}};

// What the device answers to `command`, as the driver's parser cuts it.
std::vector<xs::Message> Exchange(emulator::MtiDevice& device, xs::XbusParser& parser,
                                  const std::vector<std::uint8_t>& command) {
  std::vector<std::uint8_t> out;
  device.OnBytes(command.data(), command.size(), out);
  parser.Feed(out.data(), out.size());
  std::vector<xs::Message> messages;
  xs::Message m;
  while (parser.Next(m)) messages.push_back(m);
  EXPECT_EQ(parser.buffered_bytes(), 0u);
  return messages;
}

// The driver's configuration sequence, each answer the expected acknowledge.
void Configure(emulator::MtiDevice& device, xs::XbusParser& parser) {
  auto a = Exchange(device, parser, xs::EncodeGoToConfig());
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].mid, xs::kGoToConfigAck);
  EXPECT_TRUE(a[0].data.empty());

  a = Exchange(device, parser, xs::EncodeReqDid());
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(a[0].mid, xs::kDeviceId);
  EXPECT_EQ(xs::DecodeDeviceId(a[0]), std::optional<std::uint32_t>(0x03700001u));

  a = Exchange(device, parser, xs::EncodeSetOutputConfiguration(kWacoOutputs));
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(a[0].mid, xs::AckOf(xs::kSetOutputConfiguration));
  const auto echoed = xs::DecodeOutputConfiguration(a[0]);
  ASSERT_TRUE(echoed.has_value());
  EXPECT_EQ(*echoed, kWacoOutputs);

  a = Exchange(device, parser, xs::EncodeReqConfiguration());
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(a[0].mid, xs::kConfiguration);
  const auto config = xs::DecodeConfiguration(a[0]);
  ASSERT_TRUE(config.has_value());
  EXPECT_EQ(config->master_device_id, 0x03700001u);
  EXPECT_EQ(config->device_id, 0x03700001u);
  EXPECT_EQ(config->number_of_devices, 1u);
  EXPECT_EQ(config->output_skip_factor, 0u);
  // 1/250 s in 1/115200 s units: 460.8, rounded.
  EXPECT_EQ(config->sampling_period_ticks, 461u);
  EXPECT_NEAR(config->sampling_period_s(), 1.0 / 250.0, 0.5 / xs::kSamplingPeriodTickHz);

  a = Exchange(device, parser, xs::EncodeGoToMeasurement());
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].mid, xs::kGoToMeasurementAck);
  EXPECT_TRUE(device.measuring());
}

TEST(MtiRoundTrip, DriverConfigurationIsAcknowledged) {
  emulator::MtiDevice device{emulator::MtiDeviceParams{}};
  xs::XbusParser parser;
  Configure(device, parser);
  EXPECT_EQ(parser.stats().checksum_failures, 0u);
  EXPECT_EQ(parser.stats().skipped_bytes, 0u);
  EXPECT_EQ(device.counters().checksum_failures, 0u);
  EXPECT_EQ(device.counters().garbage_bytes, 0u);
  EXPECT_EQ(device.counters().errors_sent, 0u);
}

bool SameFloat(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Samples at 250 Hz (off the 0.1 ms tick grid) over the SampleTimeFine day wrap
// (device clock 86399.9 s + t: it wraps 0.1 s in) and over the PacketCounter
// wrap (65536 samples).
TEST(MtiRoundTrip, SamplesComeBackExactAcrossTheDayWrap) {
  emulator::MtiDeviceParams params;
  params.clock_offset_s = 86400.0 - 0.1;
  emulator::MtiDevice device{params};
  xs::XbusParser parser;
  Configure(device, parser);
  drivers::ClockMapper mapper(drivers::ClockMapper::Params{xs::kSampleTimeFineWrapS, 2.0});
  constexpr double kLatency_s = 0.0015;
  constexpr int kSamples = 65536 + 100;
  std::vector<std::uint8_t> out;
  xs::Message m;
  std::uint16_t previous_counter = 0;
  double previous_t = -1.0;
  for (int i = 0; i < kSamples; ++i) {
    hal::ImuSample s;
    s.t_s = i / 250.0 + 1.234e-5;
    s.specific_force_mps2 = {0.1 * std::sin(0.01 * i), -0.2 + 1e-7 * i, 9.80665 + 1e-3 * std::cos(0.003 * i)};
    s.angular_velocity_radps = {1e-4 * i, -0.123456789, 3.0 * std::sin(0.02 * i)};
    out.clear();
    device.OnSample(s, out);
    parser.Feed(out.data(), out.size());
    ASSERT_TRUE(parser.Next(m)) << "sample " << i;
    ASSERT_EQ(m.mid, xs::kMtData2);
    ASSERT_FALSE(parser.Next(m));
    const auto d = xs::DecodeMtData2(m);
    ASSERT_TRUE(d.has_value()) << "sample " << i;
    ASSERT_TRUE(d->packet_counter && d->sample_time_fine && d->acceleration_mps2 && d->rate_of_turn_radps &&
                d->status_word);
    EXPECT_EQ(d->unknown_packets, 0);
    // Float32 on the wire: exactly the float of each double.
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(SameFloat((*d->acceleration_mps2)[k], static_cast<float>(s.specific_force_mps2[k])))
          << "sample " << i << " axis " << k;
      ASSERT_TRUE(SameFloat((*d->rate_of_turn_radps)[k], static_cast<float>(s.angular_velocity_radps[k])))
          << "sample " << i << " axis " << k;
    }
    EXPECT_EQ(*d->status_word, xs::kStatusSelfTestOk | xs::kStatusFilterValid);
    EXPECT_EQ(xs::DescribeStatusFault(*d->status_word), "");
    // Counter: 0, 1, ... modulo 2^16.
    if (i == 0) {
      EXPECT_EQ(*d->packet_counter, 0u);
    } else {
      ASSERT_EQ(static_cast<std::uint16_t>(*d->packet_counter - previous_counter), 1u) << "sample " << i;
    }
    previous_counter = *d->packet_counter;
    // SampleTimeFine: the device clock (t + offset, modulo a day) to half a tick.
    ASSERT_LT(*d->sample_time_fine, xs::kSampleTimeFineWrapTicks);
    const double device_s = std::fmod(s.t_s + params.clock_offset_s, xs::kSampleTimeFineWrapS);
    ASSERT_NEAR(xs::SampleTimeFineToSeconds(*d->sample_time_fine), device_s, 0.5 / xs::kSampleTimeFineHz + 1e-9)
        << "sample " << i;
    // Mapped onto the robot clock (arrival = t + latency): monotone, and the
    // sample time to two half ticks (this one's and the offset's).
    const double t = mapper.ToRobot(xs::SampleTimeFineToSeconds(*d->sample_time_fine), s.t_s + kLatency_s);
    ASSERT_GT(t, previous_t) << "sample " << i;
    ASSERT_NEAR(t, s.t_s + kLatency_s, 1.0 / xs::kSampleTimeFineHz + 1e-9) << "sample " << i;
    previous_t = t;
  }
  EXPECT_EQ(mapper.wraps(), 1u);
  EXPECT_EQ(previous_counter, static_cast<std::uint16_t>(kSamples - 1));
  EXPECT_EQ(parser.stats().checksum_failures, 0u);
  EXPECT_EQ(parser.stats().skipped_bytes, 0u);
}

// 400 Hz (the rate) does not fall on the simulated IMU's 250 Hz: the
// device refuses it with Error 0x21, and the driver reads the code.
TEST(MtiRoundTrip, UnsupportedRateIsRefusedWithInvalidParameter) {
  emulator::MtiDevice device{emulator::MtiDeviceParams{}};
  xs::XbusParser parser;
  ASSERT_EQ(Exchange(device, parser, xs::EncodeGoToConfig()).size(), 1u);
  std::vector<xs::OutputConfig> at400 = kWacoOutputs;
  at400[2].frequency_hz = 400;
  at400[3].frequency_hz = 400;
  const auto a = Exchange(device, parser, xs::EncodeSetOutputConfiguration(at400));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].mid, xs::kError);
  EXPECT_EQ(xs::DecodeError(a[0]), std::optional<std::uint8_t>(xs::kErrorInvalidParameter));
  EXPECT_EQ(xs::ErrorCodeName(*xs::DecodeError(a[0])), "0x21 (invalid parameter)");
  EXPECT_FALSE(xs::DecodeOutputConfiguration(a[0]).has_value());
  // The configuration is unchanged; the driver's 250 Hz one is then accepted.
  const auto b = Exchange(device, parser, xs::EncodeSetOutputConfiguration(kWacoOutputs));
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].mid, xs::kSetOutputConfigurationAck);
}

}  // namespace
}  // namespace waco
