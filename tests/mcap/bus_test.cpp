// The Bus: 1-based ids, fan-out to every sink, per-channel counts and
// sequences, late-attached sinks told the schemas and channels so far; its
// recording thread: the same calls in the same order (the same file bytes) as
// inline, Post's deferred encoders, back-pressure, errors kept, Drain.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <thread>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcap/sample.hpp"
#include "waco/mcap/sink.hpp"
#include "waco/mcap/writer.hpp"

namespace waco::mcap {
namespace {

using test::RecordingSink;

TEST(McapBus, AssignsOneBasedIdsAndCountsPerChannel) {
  Bus bus;
  RecordingSink a, b;
  bus.Attach(&a);
  EXPECT_EQ(bus.AddSchema("foxglove.Log", "jsonschema", "{}"), 1);
  EXPECT_EQ(bus.AddSchema("waco.Imu", "jsonschema", "{}"), 2);
  EXPECT_EQ(bus.AddChannel(1, "/log", "json"), 1);
  EXPECT_EQ(bus.AddChannel(2, "/imu", "json", {{"frame_id", "imu"}}), 2);
  EXPECT_EQ(bus.AddChannel(0, "/raw", "x-raw"), 3);
  bus.Write(2, 10, 11, "a");
  bus.Write(2, 20, 21, "b");
  bus.Write(1, 30, 30, "c");
  bus.Attach(&b);  // late: told everything registered so far, none of the messages
  bus.Write(2, 40, 41, "d");
  EXPECT_EQ(bus.Count(1), 1u);
  EXPECT_EQ(bus.Count(2), 3u);
  EXPECT_EQ(bus.Count(3), 0u);
  ASSERT_EQ(a.messages.size(), 4u);
  EXPECT_EQ(a.messages[0].sequence, 0u);
  EXPECT_EQ(a.messages[1].sequence, 1u);
  EXPECT_EQ(a.messages[2].sequence, 0u);  // per channel
  EXPECT_EQ(a.messages[3].sequence, 2u);
  EXPECT_EQ(a.messages[1].log_ns, 20u);
  EXPECT_EQ(a.messages[1].publish_ns, 21u);
  EXPECT_EQ(a.messages[1].data, "b");
  ASSERT_EQ(b.schemas.size(), 2u);
  ASSERT_EQ(b.channels.size(), 3u);
  EXPECT_EQ(b.channels[1].topic, "/imu");
  EXPECT_EQ(b.channels[1].schema_id, 2);
  EXPECT_EQ(b.channels[1].metadata.at("frame_id"), "imu");
  ASSERT_EQ(b.messages.size(), 1u);
  EXPECT_EQ(b.messages[0].sequence, 2u);
  EXPECT_EQ(bus.channels().size(), 3u);
  EXPECT_EQ(bus.schemas()[1].name, "waco.Imu");
}

TEST(McapBus, RefusesUnknownIdsAndDoubleAttach) {
  Bus bus;
  RecordingSink a;
  bus.Attach(&a);
  EXPECT_THROW(bus.Attach(&a), std::invalid_argument);
  EXPECT_THROW(bus.Attach(nullptr), std::invalid_argument);
  EXPECT_THROW(bus.AddChannel(1, "/x", "json"), std::invalid_argument);  // no schema 1 yet
  EXPECT_THROW(bus.Write(1, 0, 0, ""), std::invalid_argument);
  EXPECT_THROW(bus.Write(0, 0, 0, ""), std::invalid_argument);
  EXPECT_THROW(bus.Count(1), std::out_of_range);
  try {
    bus.Write(7, 0, 0, "");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("channel id 7"), std::string::npos) << e.what();
  }
}

TEST(McapBus, ToNanosecondsRoundsAndClamps) {
  EXPECT_EQ(ToNanoseconds(1.5), 1'500'000'000u);
  EXPECT_EQ(ToNanoseconds(0.0000000014), 1u);
  EXPECT_EQ(ToNanoseconds(-3.0), 0u);
  EXPECT_EQ(ToNanoseconds(1e30), std::numeric_limits<std::uint64_t>::max());
  EXPECT_THROW(ToNanoseconds(std::nan("")), std::invalid_argument);
}

// A seeded mix of every Bus call (a late Attach, schemas and channels between
// messages, Write and Post) into `bus`, with `sink` attached first and `late` later.
void DriveMixed(Bus& bus, MessageSink& sink, MessageSink& late, std::uint32_t seed) {
  constexpr int kMessages = 3000;
  constexpr int kLateAt = 1000, kNewChannelAt = 2000;
  bus.Attach(&sink);
  const std::uint16_t schema = bus.AddSchema("waco.Test", "jsonschema", R"({"type":"object"})");
  std::vector<std::uint16_t> ids = {bus.AddChannel(schema, "/a", "json"), bus.AddChannel(0, "/b", "x-raw")};
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> size_of(0, 300);
  std::map<std::uint16_t, std::uint64_t> posted;
  for (int i = 0; i < kMessages; ++i) {
    if (i == kLateAt) bus.Attach(&late);
    if (i == kNewChannelAt) ids.push_back(bus.AddChannel(bus.AddSchema("waco.Late", "jsonschema", "{}"), "/c", "json"));
    const std::uint16_t id = ids[static_cast<std::size_t>(rng()) % ids.size()];
    const std::string text(static_cast<std::size_t>(size_of(rng)), static_cast<char>('a' + i % 26));
    const auto t_ns = static_cast<std::uint64_t>(i) * test::kStepNs;
    if (i % 2 == 0) {
      bus.Write(id, t_ns, t_ns + 1, text);
    } else {
      bus.Post(id, t_ns, t_ns + 1, [text, i] { return text + std::to_string(i); }, text.size());
    }
    ASSERT_EQ(bus.Count(id), ++posted[id]) << "Count is the producer's, right at once";
  }
}

void ExpectSameCalls(const test::RecordingSink& a, const test::RecordingSink& b) {
  ASSERT_EQ(a.schemas.size(), b.schemas.size());
  ASSERT_EQ(a.channels.size(), b.channels.size());
  for (std::size_t i = 0; i < a.channels.size(); ++i) EXPECT_EQ(a.channels[i].topic, b.channels[i].topic) << i;
  ASSERT_EQ(a.messages.size(), b.messages.size());
  for (std::size_t i = 0; i < a.messages.size(); ++i) {
    EXPECT_EQ(a.messages[i].channel, b.messages[i].channel) << i;
    EXPECT_EQ(a.messages[i].sequence, b.messages[i].sequence) << i;
    EXPECT_EQ(a.messages[i].log_ns, b.messages[i].log_ns) << i;
    EXPECT_EQ(a.messages[i].publish_ns, b.messages[i].publish_ns) << i;
    ASSERT_EQ(a.messages[i].data, b.messages[i].data) << i;
  }
}

TEST(McapBusThread, KeepsOrderSequencesAndLateAttachLikeInline) {
  RecordingSink inline_sink, inline_late, thread_sink, thread_late;
  Bus inline_bus;
  DriveMixed(inline_bus, inline_sink, inline_late, 7);
  Bus threaded(Bus::Params{true, 4096});   // a small queue: the producer also blocks
  EXPECT_TRUE(threaded.threaded());
  DriveMixed(threaded, thread_sink, thread_late, 7);
  for (std::uint16_t id = 1; id <= 3; ++id) EXPECT_EQ(threaded.Count(id), inline_bus.Count(id)) << id;
  threaded.Drain();
  ExpectSameCalls(inline_sink, thread_sink);
  ExpectSameCalls(inline_late, thread_late);
  EXPECT_EQ(thread_late.schemas.size(), 2u) << "the late sink is told the schemas before it, then the new one";
  EXPECT_LT(thread_late.messages.size(), thread_sink.messages.size());
  EXPECT_EQ(threaded.stats().errors, 0u);
  EXPECT_GT(threaded.stats().calls, 3000u);
  EXPECT_EQ(inline_bus.stats().calls, 0u) << "inline: no thread, nothing counted";
}

TEST(McapBusThread, WritesTheSameFileBytesAsInline) {
  Writer::Params wp;
  wp.chunk_size_bytes = test::kSmallChunkBytes;
  const std::string inline_path = test::TempPath("bus_inline.mcap"), thread_path = test::TempPath("bus_thread.mcap");
  RecordingSink spare_a, spare_b;
  {
    Writer w(inline_path, wp);
    Bus bus;
    DriveMixed(bus, w, spare_a, 11);
    w.Close();
  }
  {
    Writer w(thread_path, wp);
    Bus bus(Bus::Params{true, 1u << 16});
    DriveMixed(bus, w, spare_b, 11);
    bus.Drain();
    w.Close();
    EXPECT_GT(w.chunks_handed_over(), 10u);
    EXPECT_GE(w.thread_busy_s(), 0.0);
  }
  const std::string a = test::Slurp(inline_path), b = test::Slurp(thread_path);
  EXPECT_GT(a.size(), 100'000u);
  EXPECT_TRUE(a == b) << "inline " << a.size() << " bytes, threaded " << b.size();
}

// Sleeps in every Write: a sink slower than its producer.
struct SlowSink : RecordingSink {
  void Write(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_ns, std::uint64_t publish_ns,
             std::string_view data) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    RecordingSink::Write(channel, sequence, log_ns, publish_ns, data);
  }
};

TEST(McapBusThread, BlocksWhenTheQueueIsFullAndCountsTheWait) {
  constexpr std::size_t kLimit = 2000, kHeld = 500;
  constexpr int kPosts = 30;
  SlowSink slow;
  Bus bus(Bus::Params{true, kLimit});
  bus.Attach(&slow);
  const std::uint16_t id = bus.AddChannel(0, "/slow", "x-raw");
  for (int i = 0; i < kPosts; ++i) bus.Post(id, i, i, [i] { return std::to_string(i); }, kHeld);
  EXPECT_EQ(bus.Count(id), static_cast<std::uint64_t>(kPosts));
  const Bus::Stats st = bus.stats();
  EXPECT_GT(st.post_blocked_s, 0.0) << "30 x 2 ms of sink behind a queue of 3 posts";
  EXPECT_LE(st.queue_bytes_peak, kLimit);
  bus.Drain();
  ASSERT_EQ(slow.messages.size(), static_cast<std::size_t>(kPosts));
  for (int i = 0; i < kPosts; ++i) EXPECT_EQ(slow.messages[i].data, std::to_string(i));
}

TEST(McapBusThread, DrainWaitsForEveryCallAndStopTurnsInline) {
  SlowSink slow;
  Bus bus(Bus::Params{true, 64u << 20});
  bus.Attach(&slow);
  const std::uint16_t id = bus.AddChannel(0, "/slow", "x-raw");
  constexpr int kWrites = 20;
  for (int i = 0; i < kWrites; ++i) bus.Write(id, i, i, "m" + std::to_string(i));
  bus.Drain();
  EXPECT_EQ(slow.messages.size(), static_cast<std::size_t>(kWrites)) << "Drain returned before the sink had them";
  bus.Stop();
  bus.Stop();   // idempotent
  EXPECT_FALSE(bus.threaded());
  EXPECT_GT(bus.stats().thread_busy_s, 0.0) << "the thread's figures outlive it";
  bus.Write(id, 99, 99, "after");
  ASSERT_EQ(slow.messages.size(), static_cast<std::size_t>(kWrites + 1)) << "after Stop: inline, at once";
  EXPECT_EQ(slow.messages.back().sequence, static_cast<std::uint32_t>(kWrites));
}

// Throws on every message of channel `bad`.
struct ThrowingSink : RecordingSink {
  std::uint16_t bad = 0;
  void Write(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_ns, std::uint64_t publish_ns,
             std::string_view data) override {
    if (channel == bad) throw std::runtime_error("disk full on channel " + std::to_string(channel));
    RecordingSink::Write(channel, sequence, log_ns, publish_ns, data);
  }
};

TEST(McapBusThread, KeepsErrorsOfEncodersAndSinksAndGoesOn) {
  ThrowingSink throwing;
  RecordingSink other;
  Bus bus(Bus::Params{true, 1u << 20});
  bus.Attach(&throwing);
  bus.Attach(&other);
  const std::uint16_t good = bus.AddChannel(0, "/good", "x-raw");
  throwing.bad = bus.AddChannel(0, "/bad", "x-raw");
  bus.Post(good, 1, 1, []() -> std::string { throw std::runtime_error("encoder: NaN in field t_s"); });
  bus.Write(throwing.bad, 2, 2, "x");
  bus.Write(good, 3, 3, "y");
  bus.Drain();
  const Bus::Stats st = bus.stats();
  EXPECT_EQ(st.errors, 2u);
  EXPECT_EQ(st.first_error, "encoder: NaN in field t_s");
  ASSERT_EQ(other.messages.size(), 2u) << "the other sink gets /bad; nobody gets the message never made";
  EXPECT_EQ(other.messages[0].channel, throwing.bad);
  ASSERT_EQ(throwing.messages.size(), 1u);
  EXPECT_EQ(throwing.messages[0].data, "y");
  EXPECT_EQ(throwing.messages[0].sequence, 1u) << "sequences are the producer's: the failed post took 0";
  // Inline, errors propagate to the caller as they always did.
  Bus inline_bus;
  inline_bus.Attach(&other);
  const std::uint16_t id = inline_bus.AddChannel(0, "/x", "x-raw");
  EXPECT_THROW(inline_bus.Post(id, 0, 0, []() -> std::string { throw std::runtime_error("bad"); }), std::runtime_error);
  EXPECT_THROW(bus.Post(good, 0, 0, nullptr), std::invalid_argument);
  EXPECT_THROW(bus.Post(77, 0, 0, [] { return std::string(); }), std::invalid_argument) << "unknown ids: at once";
  EXPECT_THROW(Bus(Bus::Params{true, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace waco::mcap
