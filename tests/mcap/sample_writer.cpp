// The C++ side of the Node check (run_node_validate.sh).
//   mcap_sample_writer <dir> [messages]: writes the MCAP sample
//     (tests/mcap/sample.hpp) once per compression, DIR/sample_<zstd|lz4|none>.mcap
//     with DIR/sample_<...>.expected.json, {"topic": messages written};
//   mcap_sample_writer --read <file.mcap> <expected.json>: reads a file (one
//     the MCAP TypeScript writer made) with waco::mcap::Reader, every CRC
//     checked, and compares the messages per topic with expected.json and the
//     file's statistics; exit 1 on any difference.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "mcap/sample.hpp"
#include "waco/mcap/reader.hpp"
#include "waco/mcap/writer.hpp"

namespace {

using namespace waco::mcap;

int ReadAndCompare(const std::string& path, const std::string& expected_path) {
  std::ifstream in(expected_path);
  if (!in) throw std::runtime_error(expected_path + ": cannot open");
  const nlohmann::json expected = nlohmann::json::parse(in);
  Reader reader(path);
  std::map<std::string, std::uint64_t> counted;
  std::map<std::uint16_t, std::uint64_t> by_id;
  const ScanResult scan = reader.ForEachMessage([&](const MessageView& m) {
    ++counted[m.channel.topic];
    ++by_id[m.channel.id];
  });
  int differences = 0;
  auto differ = [&](const std::string& what) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), what.c_str());
    ++differences;
  };
  if (!reader.complete() || !reader.has_summary() || !reader.statistics()) differ("no footer, summary or statistics");
  if (scan.truncated || !scan.data_crc_checked) differ("truncated, or no data section CRC to check");
  for (const auto& [topic, n] : expected.items()) {
    if (counted[topic] != n.get<std::uint64_t>()) {
      differ("topic " + topic + ": read " + std::to_string(counted[topic]) + ", expected " + n.dump());
    }
  }
  if (counted.size() != expected.size()) differ("topics read differ from the expected topics");
  if (reader.statistics()) {
    for (const auto& [id, n] : reader.statistics()->channel_message_counts) {
      if (by_id[id] != n) differ("channel " + std::to_string(id) + ": read " + std::to_string(by_id[id]) +
                                 ", statistics say " + std::to_string(n));
    }
    if (reader.statistics()->message_count != scan.messages) differ("statistics message_count differs");
  }
  std::printf("{\"file\": \"%s\", \"library\": \"%s\", \"messages\": %llu, \"chunks\": %llu, \"ok\": %s}\n",
              path.c_str(), reader.library().c_str(), static_cast<unsigned long long>(scan.messages),
              static_cast<unsigned long long>(scan.chunks), differences == 0 ? "true" : "false");
  return differences == 0 ? 0 : 1;
}

int WriteSamples(const std::string& dir, std::uint64_t messages) {
  constexpr std::uint32_t kSeed = 7;
  {
    for (Compression c : {Compression::kZstd, Compression::kLz4, Compression::kNone}) {
      const std::string name = CompressionName(c).empty() ? "none" : std::string(CompressionName(c));
      Writer::Params p;
      p.compression = c;
      p.chunk_size_bytes = test::kSmallChunkBytes;
      Writer w(dir + "/sample_" + name + ".mcap", p);
      const test::Sample s = test::WriteSample(w, messages, kSeed);
      w.Close();
      std::ofstream out(dir + "/sample_" + name + ".expected.json");
      out << "{";
      const char* sep = "";
      for (const auto& [topic, n] : s.counts) {
        out << sep << "\"" << topic << "\": " << n;
        sep = ", ";
      }
      out << "}\n";
      if (!out) throw std::runtime_error(dir + ": cannot write the expected counts");
      std::printf("%s/sample_%s.mcap: %llu messages\n", dir.c_str(), name.c_str(),
                  static_cast<unsigned long long>(s.messages));
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 4 && std::string(argv[1]) == "--read") return ReadAndCompare(argv[2], argv[3]);
    if (argc == 2 || argc == 3) return WriteSamples(argv[1], argc == 3 ? std::strtoull(argv[2], nullptr, 10) : 5000);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_sample_writer: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: %s <dir> [messages] | --read <file.mcap> <expected.json>\n", argv[0]);
  return 2;
}
