#pragma once
// A deterministic MCAP sample for the tests and the Node check: `kChannels`
// channels over three schemas (one channel without a schema), messages of
// seeded random sizes and contents at 1 ms steps of log time, interleaved the
// way a run interleaves its streams, in small chunks so that a file has many.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "waco/mcap/sink.hpp"
#include "waco/mcap/writer.hpp"

namespace waco::mcap::test {

// A file in this test process's own temporary folder.
inline std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("waco_mcap_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void Spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline constexpr int kChannels = 14;
inline constexpr std::uint64_t kStepNs = 1'000'000;  // 1 ms of log time per message
inline constexpr std::uint64_t kSmallChunkBytes = 16 * 1024;

// Remembers every call (a second sink beside the writer: what was sent).
struct RecordingSink : MessageSink {
  struct Message {
    std::uint16_t channel;
    std::uint32_t sequence;
    std::uint64_t log_ns, publish_ns;
    std::string data;
  };
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<Message> messages;
  void AddSchema(const Schema& s) override { schemas.push_back(s); }
  void AddChannel(const Channel& c) override { channels.push_back(c); }
  void Write(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_ns, std::uint64_t publish_ns,
             std::string_view data) override {
    messages.push_back({channel, sequence, log_ns, publish_ns, std::string(data)});
  }
};

struct Sample {
  std::map<std::string, std::uint64_t> counts;  // topic -> messages written
  std::uint64_t first_ns = 0, last_ns = 0;
  std::uint64_t messages = 0;
};

// Writes `messages` messages through a Bus into `sink` (the caller closes it).
// `also` (optional) is attached too.
inline Sample WriteSample(MessageSink& sink, std::uint64_t messages, std::uint32_t seed,
                          MessageSink* also = nullptr) {
  Bus bus;
  bus.Attach(&sink);
  if (also != nullptr) bus.Attach(also);
  const std::uint16_t schemas[3] = {
      bus.AddSchema("foxglove.Log", "jsonschema", R"({"type":"object"})"),
      bus.AddSchema("waco.Imu", "jsonschema", R"({"type":"object","properties":{"t_s":{"type":"number"}}})"),
      bus.AddSchema("waco.Raw", "", "")};
  std::uint16_t ids[kChannels];
  for (int c = 0; c < kChannels; ++c) {
    const std::uint16_t schema = c == kChannels - 1 ? 0 : schemas[c % 3];
    ids[c] = bus.AddChannel(schema, "/sample/topic_" + std::to_string(c), c % 3 == 2 ? "x-raw" : "json",
                            {{"index", std::to_string(c)}});
  }
  std::mt19937 rng(seed);
  // Channel c carries a share proportional to c + 1, so counts differ per channel.
  std::vector<double> weights;
  for (int c = 0; c < kChannels; ++c) weights.push_back(c + 1.0);
  std::discrete_distribution<int> channel_of(weights.begin(), weights.end());
  std::uniform_int_distribution<int> size_of(0, 700);
  std::uniform_int_distribution<int> byte_of(0, 255);
  Sample sample;
  for (std::uint64_t i = 0; i < messages; ++i) {
    const int c = channel_of(rng);
    std::string data(static_cast<std::size_t>(size_of(rng)), '\0');
    for (char& b : data) b = static_cast<char>(byte_of(rng) % 16 + 'a');  // compressible, like JSON text
    const std::uint64_t t_ns = (i + 1) * kStepNs;
    bus.Write(ids[c], t_ns, t_ns, data);
    ++sample.counts["/sample/topic_" + std::to_string(c)];
  }
  sample.messages = messages;
  sample.first_ns = messages > 0 ? kStepNs : 0;
  sample.last_ns = messages * kStepNs;
  return sample;
}

}  // namespace waco::mcap::test
