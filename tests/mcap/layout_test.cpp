// The writer's bytes against the MCAP specification's record layouts
// (mcap.dev/spec): opcodes, content lengths, field order and widths, little
// endian, the CRC-32 definition and which bytes each CRC covers. The file is
// parsed here with the test's own decoder, not with the module's reader.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "mcap/sample.hpp"
#include "waco/mcap/records.hpp"
#include "waco/mcap/writer.hpp"

namespace waco::mcap {
namespace {

using test::Slurp;
using test::TempPath;

// Little-endian encoders for the expected bytes.
std::string Le(std::uint64_t v, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  return out;
}
std::string Str(const std::string& s) { return Le(s.size(), 4) + s; }
std::string Rec(std::uint8_t op, const std::string& content) {
  return std::string(1, static_cast<char>(op)) + Le(content.size(), 8) + content;
}
const std::string kMagicBytes("\x89MCAP0\r\n", 8);

// A cursor over the file, failing the test when it runs out.
struct Cursor {
  const std::string& b;
  std::size_t pos = 0;
  std::uint64_t U(int n) {
    EXPECT_LE(pos + n, b.size());
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(b[pos + i]);
    pos += n;
    return v;
  }
  std::string S() {
    const auto n = static_cast<std::size_t>(U(4));
    std::string s = b.substr(pos, n);
    pos += n;
    return s;
  }
  // Reads a record prefix; returns the content length and checks the opcode.
  std::uint64_t Record(Opcode op) {
    EXPECT_EQ(static_cast<int>(U(1)), static_cast<int>(op)) << "at byte " << pos - 1;
    return U(8);
  }
};

TEST(McapCrc32, MatchesTheIeeeCheckValueAndIsIncremental) {
  EXPECT_EQ(ComputeCrc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(ComputeCrc32(""), 0u);
  EXPECT_EQ(ComputeCrc32("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
  const std::string text = "MCAP chunks are checked with the same CRC as zlib, byte by byte.";
  for (std::size_t split = 0; split <= text.size(); split += 7) {
    Crc32 crc;
    crc.Update(text.substr(0, split));
    crc.Update(text.substr(split));
    EXPECT_EQ(crc.Value(), ComputeCrc32(text)) << "split at " << split;
  }
}

// The CRC-32 bit by bit, straight from its definition (reflected 0xEDB88320).
std::uint32_t BitwiseCrc32(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

TEST(McapCrc32, EqualsTheBitwiseDefinitionAtEveryLengthAndAlignment) {
  std::mt19937 rng(24);
  std::string bytes(300, '\0');
  for (char& b : bytes) b = static_cast<char>(rng() & 0xFFu);
  for (std::size_t start = 0; start < 5; ++start) {
    for (std::size_t n = 0; n + start <= bytes.size(); n += 1 + n / 8) {
      const std::string piece = bytes.substr(start, n);
      ASSERT_EQ(ComputeCrc32(piece), BitwiseCrc32(piece)) << "start " << start << " length " << n;
    }
  }
}

TEST(McapLayout, EmptyFileIsExactlyTheSpecifiedBytes) {
  const std::string path = TempPath("empty.mcap");
  Writer::Params p;
  p.compression = Compression::kNone;
  p.profile = "x-test";
  { Writer w(path, p); w.Close(); }
  const std::string header = Rec(0x01, Str("x-test") + Str("waco-twin"));
  const std::string data = kMagicBytes + header;
  const std::string data_end = Rec(0x0F, Le(ComputeCrc32(data), 4));
  // Statistics: message_count u64, schema_count u16, channel_count, attachment_count,
  // metadata_count, chunk_count u32, message start/end u64, channel_message_counts map.
  const std::string stats = Rec(0x0B, Le(0, 8) + Le(0, 2) + Le(0, 4) + Le(0, 4) + Le(0, 4) + Le(0, 4) + Le(0, 8) +
                                           Le(0, 8) + Le(0, 4));
  EXPECT_EQ(stats.size(), 9u + 46u);
  const std::uint64_t summary_start = data.size() + data_end.size();
  const std::string summary_offset = Rec(0x0E, std::string(1, '\x0B') + Le(summary_start, 8) + Le(stats.size(), 8));
  const std::uint64_t summary_offset_start = summary_start + stats.size();
  const std::string footer_head = std::string(1, '\x02') + Le(20, 8) + Le(summary_start, 8) +
                                  Le(summary_offset_start, 8);
  const std::string summary_crc = Le(ComputeCrc32(stats + summary_offset + footer_head), 4);
  const std::string expected = data + data_end + stats + summary_offset + footer_head + summary_crc + kMagicBytes;
  EXPECT_EQ(Slurp(path), expected);
}

TEST(McapLayout, ChunkMessagesIndexesAndSummaryFollowTheSpec) {
  const std::string path = TempPath("small.mcap");
  Writer::Params p;
  p.compression = Compression::kNone;
  {
    Writer w(path, p);
    w.AddSchema({1, "waco.Imu", "jsonschema", "{}"});
    w.AddChannel({1, 1, "/imu", "json", {{"frame_id", "imu"}}});
    w.AddChannel({2, 0, "/raw", "x-raw", {}});
    w.Write(1, 0, 100, 101, "abc");
    w.Write(2, 7, 150, 150, "");
    w.Write(1, 1, 200, 190, "de");
    w.Close();
  }
  const std::string b = Slurp(path);
  Cursor c{b};
  ASSERT_EQ(b.substr(0, 8), kMagicBytes);
  c.pos = 8;
  c.pos += c.Record(Opcode::kHeader);
  // The chunk.
  const std::size_t chunk_at = c.pos;
  const std::uint64_t chunk_len = c.Record(Opcode::kChunk);
  EXPECT_EQ(c.U(8), 100u);  // message_start_time
  EXPECT_EQ(c.U(8), 200u);  // message_end_time
  const std::uint64_t uncompressed = c.U(8);
  const auto crc = static_cast<std::uint32_t>(c.U(4));
  EXPECT_EQ(c.S(), "");  // compression: none
  EXPECT_EQ(c.U(8), uncompressed);  // records length (== uncompressed: none)
  const std::string records = b.substr(c.pos, uncompressed);
  EXPECT_EQ(crc, ComputeCrc32(records));
  EXPECT_EQ(chunk_len, 8 + 8 + 8 + 4 + 4 + 8 + uncompressed);
  // Inside: Schema, Channel, Channel, Message x3 (field order as in the spec).
  const std::string schema = Rec(0x03, Le(1, 2) + Str("waco.Imu") + Str("jsonschema") + Str("{}"));
  const std::string ch1 = Rec(0x04, Le(1, 2) + Le(1, 2) + Str("/imu") + Str("json") +
                                        Le(4 + 8 + 4 + 3, 4) + Str("frame_id") + Str("imu"));
  const std::string ch2 = Rec(0x04, Le(2, 2) + Le(0, 2) + Str("/raw") + Str("x-raw") + Le(0, 4));
  const std::string m1 = Rec(0x05, Le(1, 2) + Le(0, 4) + Le(100, 8) + Le(101, 8) + "abc");
  const std::string m2 = Rec(0x05, Le(2, 2) + Le(7, 4) + Le(150, 8) + Le(150, 8));
  const std::string m3 = Rec(0x05, Le(1, 2) + Le(1, 4) + Le(200, 8) + Le(190, 8) + "de");
  EXPECT_EQ(records, schema + ch1 + ch2 + m1 + m2 + m3);
  c.pos += uncompressed;
  EXPECT_EQ(c.pos, chunk_at + 9 + chunk_len);
  // One MessageIndex per channel, in channel order: (log_time, offset in the records).
  const std::size_t index1_at = c.pos;
  const std::size_t m1_at = schema.size() + ch1.size() + ch2.size();
  const std::string idx1 = Rec(0x07, Le(1, 2) + Le(32, 4) + Le(100, 8) + Le(m1_at, 8) + Le(200, 8) +
                                         Le(m1_at + m1.size() + m2.size(), 8));
  const std::string idx2 = Rec(0x07, Le(2, 2) + Le(16, 4) + Le(150, 8) + Le(m1_at + m1.size(), 8));
  EXPECT_EQ(b.substr(c.pos, idx1.size() + idx2.size()), idx1 + idx2);
  c.pos += idx1.size() + idx2.size();
  // DataEnd: the CRC of every byte before it, magic included.
  const std::size_t data_end_at = c.pos;
  EXPECT_EQ(c.Record(Opcode::kDataEnd), 4u);
  EXPECT_EQ(c.U(4), ComputeCrc32(b.substr(0, data_end_at)));
  // Summary: schemas, channels, statistics, chunk indexes, then the summary offsets.
  const std::size_t summary_start = c.pos;
  EXPECT_EQ(b.substr(c.pos, schema.size() + ch1.size() + ch2.size()), schema + ch1 + ch2);
  c.pos += schema.size() + ch1.size() + ch2.size();
  const std::size_t stats_at = c.pos;
  const std::string stats = Rec(0x0B, Le(3, 8) + Le(1, 2) + Le(2, 4) + Le(0, 4) + Le(0, 4) + Le(1, 4) + Le(100, 8) +
                                           Le(200, 8) + Le(20, 4) + Le(1, 2) + Le(2, 8) + Le(2, 2) + Le(1, 8));
  EXPECT_EQ(b.substr(c.pos, stats.size()), stats);
  c.pos += stats.size();
  const std::size_t chunk_index_at = c.pos;
  const std::string chunk_index =
      Rec(0x08, Le(100, 8) + Le(200, 8) + Le(chunk_at, 8) + Le(9 + chunk_len, 8) + Le(20, 4) + Le(1, 2) +
                    Le(index1_at, 8) + Le(2, 2) + Le(index1_at + idx1.size(), 8) + Le(idx1.size() + idx2.size(), 8) +
                    Str("") + Le(uncompressed, 8) + Le(uncompressed, 8));
  EXPECT_EQ(b.substr(c.pos, chunk_index.size()), chunk_index);
  c.pos += chunk_index.size();
  const std::size_t summary_offset_start = c.pos;
  auto group = [&](std::uint8_t op, std::size_t start, std::size_t len) {
    return Rec(0x0E, std::string(1, static_cast<char>(op)) + Le(start, 8) + Le(len, 8));
  };
  const std::string offsets = group(0x03, summary_start, schema.size()) +
                              group(0x04, summary_start + schema.size(), ch1.size() + ch2.size()) +
                              group(0x0B, stats_at, stats.size()) + group(0x08, chunk_index_at, chunk_index.size());
  EXPECT_EQ(b.substr(c.pos, offsets.size()), offsets);
  c.pos += offsets.size();
  // Footer: summary_start, summary_offset_start, the CRC from summary_start through
  // summary_offset_start's field; then the magic, and nothing else.
  const std::size_t footer_at = c.pos;
  EXPECT_EQ(c.Record(Opcode::kFooter), 20u);
  EXPECT_EQ(c.U(8), summary_start);
  EXPECT_EQ(c.U(8), summary_offset_start);
  EXPECT_EQ(c.U(4), ComputeCrc32(b.substr(summary_start, footer_at + 1 + 8 + 16 - summary_start)));
  EXPECT_EQ(b.substr(c.pos), kMagicBytes);
}

TEST(McapLayout, OpcodeAndCompressionNames) {
  EXPECT_EQ(OpcodeName(0x06), "Chunk");
  EXPECT_EQ(OpcodeName(0x0F), "DataEnd");
  EXPECT_EQ(OpcodeName(0x81), "opcode 0x81");
  EXPECT_EQ(ParseCompression("lz4"), Compression::kLz4);
  EXPECT_EQ(ParseCompression(""), Compression::kNone);
  EXPECT_THROW(ParseCompression("gzip"), std::invalid_argument);
}

}  // namespace
}  // namespace waco::mcap
