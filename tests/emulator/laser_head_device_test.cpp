// The emulated laser head against lines written out from docs/hil_wire.md
// ("Laser head"): answer formats in 0.1 mm, no return, stop and invalid
// commands, requests coalesced into one simulated trigger, line endings,
// garbage.
#include "waco/emulator/laser_head_device.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace waco::emulator {
namespace {

std::string Send(LaserHeadDevice& dev, const std::string& text) {
  std::vector<std::uint8_t> out;
  dev.OnBytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), out);
  return std::string(out.begin(), out.end());
}

std::string Deliver(LaserHeadDevice& dev, std::uint32_t trigger_id, std::optional<double> r0,
                    std::optional<double> r1, std::optional<double> r2) {
  hal::LaserDistanceReading r;
  r.trigger_id = trigger_id;
  r.range_m = {r0, r1, r2};
  std::vector<std::uint8_t> out;
  dev.OnReading(r, out);
  return std::string(out.begin(), out.end());
}

TEST(LaserHeadDevice, FormatsDistancesInTenthsOfAMillimetre) {
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(0, 1.23456), "g0g+00012346\r\n");
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(1, 1.23454), "g1g+00012345\r\n");
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(2, 0.0), "g2g+00000000\r\n");
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(2, 0.35), "g2g+00003500\r\n");
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(0, 9999.9999), "g0g+99999999\r\n");
  // No return, and ranges that do not fit in 8 digits.
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(1, std::nullopt), "g1@E255\r\n");
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(1, 10000.0), "g1@E255\r\n");
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(1, 9999.99999), "g1@E255\r\n");   // rounds to 100000000
  EXPECT_EQ(LaserHeadDevice::FormatAnswer(1, -0.5), "g1@E255\r\n");
}

TEST(LaserHeadDevice, RequestsForSeveralSensorsAreCoalescedIntoOneTrigger) {
  LaserHeadDevice dev;
  EXPECT_EQ(Send(dev, "s0g\r\ns1g\r\ns2g\r\n"), "");   // measuring: no answer yet
  EXPECT_EQ(dev.TakeRequests(), (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(dev.TakeRequests().empty());
  dev.Bind({0, 1, 2}, 7);
  EXPECT_EQ(Deliver(dev, 6, 1.0, 1.0, 1.0), "");   // another trigger's reading
  EXPECT_EQ(Deliver(dev, 7, 1.23456, std::nullopt, 2.5), "g0g+00012346\r\ng1@E255\r\ng2g+00025000\r\n");
  EXPECT_EQ(Deliver(dev, 7, 1.0, 1.0, 1.0), "");   // each request answers once
  EXPECT_EQ(dev.counters().requests, 3u);
  EXPECT_EQ(dev.counters().answers, 3u);
  EXPECT_EQ(dev.counters().no_returns, 1u);
}

TEST(LaserHeadDevice, RequestsInSeparateBatchesAnswerTheirOwnTrigger) {
  LaserHeadDevice dev;
  Send(dev, "s1g\r\n");
  EXPECT_EQ(dev.TakeRequests(), (std::vector<int>{1}));
  dev.Bind({1}, 10);
  Send(dev, "s0g\r\n");
  EXPECT_EQ(dev.TakeRequests(), (std::vector<int>{0}));
  dev.Bind({0}, 11);
  EXPECT_EQ(Deliver(dev, 11, 0.5, 0.6, 0.7), "g0g+00005000\r\n");
  EXPECT_EQ(Deliver(dev, 10, 0.5, 0.6, 0.7), "g1g+00006000\r\n");
}

TEST(LaserHeadDevice, StopAnswersAndCancelsThePendingRequest) {
  LaserHeadDevice dev;
  Send(dev, "s1g\r\n");
  EXPECT_EQ(Send(dev, "s1c\r\n"), "g1?\r\n");
  EXPECT_TRUE(dev.TakeRequests().empty());
  // Cancelled between TakeRequests and Bind: Bind skips it.
  Send(dev, "s0g\r\ns2g\r\n");
  EXPECT_EQ(dev.TakeRequests(), (std::vector<int>{0, 2}));
  EXPECT_EQ(Send(dev, "s2c\r\n"), "g2?\r\n");
  dev.Bind({0, 2}, 3);
  EXPECT_EQ(Deliver(dev, 3, 1.0, 1.0, 1.0), "g0g+00010000\r\n");
  // Cancelled after Bind: no answer.
  Send(dev, "s0g\r\n");
  dev.Bind(dev.TakeRequests(), 4);
  Send(dev, "s0c\r\n");
  EXPECT_EQ(Deliver(dev, 4, 1.0, 1.0, 1.0), "");
  EXPECT_EQ(dev.counters().cancels, 3u);
}

TEST(LaserHeadDevice, ANewRequestSupersedesTheOneInFlight) {
  LaserHeadDevice dev;
  Send(dev, "s0g\r\n");
  dev.Bind(dev.TakeRequests(), 1);
  Send(dev, "s0g\r\n");
  dev.Bind(dev.TakeRequests(), 2);
  EXPECT_EQ(Deliver(dev, 1, 1.0, std::nullopt, std::nullopt), "");
  EXPECT_EQ(Deliver(dev, 2, 2.0, std::nullopt, std::nullopt), "g0g+00020000\r\n");
  EXPECT_EQ(dev.counters().superseded, 1u);
}

TEST(LaserHeadDevice, InvalidCommandsAndOtherIds) {
  LaserHeadDevice dev;
  EXPECT_EQ(Send(dev, "s0x\r\n"), "g0@E203\r\n");
  EXPECT_EQ(Send(dev, "s2\r\n"), "g2@E203\r\n");
  EXPECT_EQ(Send(dev, "s1gg\r\n"), "g1@E203\r\n");
  EXPECT_EQ(dev.counters().invalid, 3u);
  EXPECT_EQ(Send(dev, "s5g\r\ns9c\r\ns3x\r\n"), "");   // no sensor with these ids
  EXPECT_EQ(dev.counters().other_ids, 3u);
  EXPECT_EQ(Send(dev, "hello\r\ng0g+00001000\r\nsxg\r\n"), "");   // addressed to no sensor
  EXPECT_EQ(dev.counters().garbage, 3u);
  EXPECT_TRUE(dev.TakeRequests().empty());
}

TEST(LaserHeadDevice, ToleratesLoneLineEndsAndLinesSplitAcrossReads) {
  LaserHeadDevice dev;
  Send(dev, "s0g\r");
  Send(dev, "s1g\n");
  EXPECT_EQ(Send(dev, "s2"), "");
  EXPECT_EQ(Send(dev, "c\r"), "g2?\r\n");
  EXPECT_EQ(Send(dev, "\ns2g"), "");
  Send(dev, "\r\n");
  EXPECT_EQ(dev.TakeRequests(), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(dev.counters().lines, 4u);   // empty lines do not count
}

TEST(LaserHeadDevice, GarbageIsCountedAndTheParserResynchronizes) {
  LaserHeadDevice dev;
  std::string bytes(50, '\xFF');                 // an overlong binary run
  bytes += "\r\ns0g\r\n";
  bytes += std::string("s1\0g\r\n", 6);        // a line with a NUL
  EXPECT_EQ(Send(dev, bytes), "");
  EXPECT_EQ(dev.counters().garbage, 2u);
  EXPECT_EQ(dev.TakeRequests(), (std::vector<int>{0}));
  dev.Bind({0, 5, -1}, 1);   // out-of-range ids are skipped
  EXPECT_EQ(Deliver(dev, 1, 3.0, std::nullopt, std::nullopt), "g0g+00030000\r\n");
  std::vector<std::uint8_t> out;
  dev.OnBytes(nullptr, 0, out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace waco::emulator
