// Laser head cross-check: the driver's requests (drivers/laser_head) into the
// emulator's LaserHeadDevice (sim/emulator), the simulated readings back through
// the driver's LineSplitter and ParseAnswer (docs/hil_wire.md, "Laser head").
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "waco/drivers/laser_head/laser_head_protocol.hpp"
#include "waco/emulator/laser_head_device.hpp"

namespace waco {
namespace {

namespace lh = drivers::laser_head;

TEST(LaserHeadRoundTrip, RangesComeBackWithinHalfATenthOfAMillimetre) {
  emulator::LaserHeadDevice device;
  lh::LineSplitter splitter;
  // Each reading: ranges of lds_0..2 (nullopt: no return).
  const std::vector<std::array<std::optional<double>, 3>> readings = {
      {1.23456789, std::nullopt, 0.3},
      {0.0, 12.34564999, 9999.9999},
      {std::nullopt, 0.00005, 2.000049},
  };
  std::uint32_t trigger = 100;
  for (const auto& ranges : readings) {
    std::vector<std::uint8_t> out;
    for (int id = 0; id < 3; ++id) {
      const std::string request = lh::FormatMeasure(id);
      device.OnBytes(reinterpret_cast<const std::uint8_t*>(request.data()), request.size(), out);
    }
    EXPECT_TRUE(out.empty()) << "a measurement answers only after the reading";
    const std::vector<int> asked = device.TakeRequests();
    ASSERT_EQ(asked, (std::vector<int>{0, 1, 2}));
    device.Bind(asked, ++trigger);
    hal::LaserDistanceReading r;
    r.trigger_id = trigger;
    for (int id = 0; id < 3; ++id) r.range_m[id] = ranges[id];
    device.OnReading(r, out);
    std::vector<std::string> lines;
    splitter.Feed(reinterpret_cast<const char*>(out.data()), out.size(), lines);
    EXPECT_EQ(splitter.buffered(), 0u);
    ASSERT_EQ(lines.size(), 3u);
    for (int id = 0; id < 3; ++id) {
      const lh::Answer a = lh::ParseAnswer(lines[id]);
      ASSERT_EQ(a.device_id, id) << lines[id];
      if (ranges[id]) {
        ASSERT_EQ(a.kind, lh::Answer::Kind::kDistance) << lines[id];
        // 0.1 mm units, rounded to nearest.
        EXPECT_NEAR(a.distance_m, *ranges[id], 0.5 * lh::kDistanceUnitM + 1e-12) << lines[id];
      } else {
        ASSERT_EQ(a.kind, lh::Answer::Kind::kError) << lines[id];
        EXPECT_EQ(a.error_code, lh::kErrorNoReturn);
        EXPECT_TRUE(lh::IsMeasurementOutcome(a.error_code));
        EXPECT_EQ(lh::ErrorName(a.error_code), "no return");
      }
    }
  }
  EXPECT_EQ(device.counters().answers, 9u);
  EXPECT_EQ(device.counters().no_returns, 2u);
  EXPECT_EQ(splitter.overflows(), 0u);
}

// The stop request: `gN?`, read as kStopped for the same id.
TEST(LaserHeadRoundTrip, StopIsAcknowledged) {
  emulator::LaserHeadDevice device;
  lh::LineSplitter splitter;
  for (int id = 0; id < 3; ++id) {
    std::vector<std::uint8_t> out;
    const std::string request = lh::FormatStop(id);
    device.OnBytes(reinterpret_cast<const std::uint8_t*>(request.data()), request.size(), out);
    std::vector<std::string> lines;
    splitter.Feed(reinterpret_cast<const char*>(out.data()), out.size(), lines);
    ASSERT_EQ(lines.size(), 1u);
    const lh::Answer a = lh::ParseAnswer(lines[0]);
    EXPECT_EQ(a.kind, lh::Answer::Kind::kStopped) << lines[0];
    EXPECT_EQ(a.device_id, id);
  }
}

}  // namespace
}  // namespace waco
