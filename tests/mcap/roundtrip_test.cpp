// Writer -> Reader round trips for each compression, the summary against what
// was sent, chunk indexes pointing at their chunks, corrupted bytes caught by
// the CRCs with errors naming file, offset and record, truncated and killed
// files, I/O errors raised by Write/Close, and parameter validation.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "mcap/sample.hpp"
#include "waco/mcap/reader.hpp"
#include "waco/mcap/writer.hpp"

namespace waco::mcap {
namespace {

using test::RecordingSink;

// Removes this process's temporary folder (test::TempPath) when the tests end.
class RemoveTempFolder : public ::testing::Environment {
 public:
  void TearDown() override { std::filesystem::remove_all(std::filesystem::path(test::TempPath("x")).parent_path()); }
};
const ::testing::Environment* const kRemoveTempFolder = ::testing::AddGlobalTestEnvironment(new RemoveTempFolder);

constexpr std::uint64_t kMessages = 3000;
constexpr std::uint32_t kSeed = 2021;

using test::Slurp;
using test::TempPath;
using test::Spit;

Writer::Params SmallChunks(Compression c) {
  Writer::Params p;
  p.compression = c;
  p.chunk_size_bytes = test::kSmallChunkBytes;
  return p;
}

// Writes the sample; returns what was sent.
RecordingSink WriteSampleFile(const std::string& path, const Writer::Params& p) {
  RecordingSink sent;
  Writer w(path, p);
  test::WriteSample(w, kMessages, kSeed, &sent);
  w.Close();
  return sent;
}

std::vector<RecordingSink::Message> ReadAll(Reader& r, ScanResult* result = nullptr) {
  std::vector<RecordingSink::Message> got;
  const ScanResult s = r.ForEachMessage([&](const MessageView& m) {
    got.push_back({m.channel.id, m.sequence, m.log_time_ns, m.publish_time_ns, std::string(m.data)});
  });
  if (result != nullptr) *result = s;
  return got;
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, ReadsBackEveryMessageAndTheSummary) {
  const std::string path = TempPath("rt_" + std::to_string(static_cast<int>(GetParam())) + ".mcap");
  const RecordingSink sent = WriteSampleFile(path, SmallChunks(GetParam()));
  Reader r(path);
  ASSERT_TRUE(r.complete());
  ASSERT_TRUE(r.has_summary());
  EXPECT_EQ(r.library(), "waco-twin");
  ASSERT_EQ(r.channels().size(), static_cast<std::size_t>(test::kChannels));
  EXPECT_EQ(r.schemas().size(), 3u);
  ASSERT_TRUE(r.statistics().has_value());
  const Statistics& st = *r.statistics();
  EXPECT_EQ(st.message_count, kMessages);
  EXPECT_EQ(st.channel_count, static_cast<std::uint32_t>(test::kChannels));
  EXPECT_EQ(st.message_start_time, test::kStepNs);
  EXPECT_EQ(st.message_end_time, kMessages * test::kStepNs);
  EXPECT_GT(st.chunk_count, 5u);
  EXPECT_EQ(st.chunk_count, r.chunk_indexes().size());
  std::map<std::uint16_t, std::uint64_t> sent_counts;
  for (const auto& m : sent.messages) ++sent_counts[m.channel];
  for (const auto& [id, n] : sent_counts) EXPECT_EQ(st.channel_message_counts.at(id), n) << "channel " << id;
  ScanResult scan;
  const auto got = ReadAll(r, &scan);
  EXPECT_FALSE(scan.truncated);
  EXPECT_TRUE(scan.data_crc_checked);
  EXPECT_EQ(scan.chunks, st.chunk_count);
  EXPECT_EQ(scan.messages, kMessages);
  ASSERT_EQ(got.size(), sent.messages.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].channel, sent.messages[i].channel) << i;
    ASSERT_EQ(got[i].sequence, sent.messages[i].sequence) << i;
    ASSERT_EQ(got[i].log_ns, sent.messages[i].log_ns) << i;
    ASSERT_EQ(got[i].publish_ns, sent.messages[i].publish_ns) << i;
    ASSERT_EQ(got[i].data, sent.messages[i].data) << i;
  }
  ASSERT_NE(r.FindChannel("/sample/topic_3"), nullptr);
  EXPECT_EQ(r.FindChannel("/sample/topic_3")->metadata.at("index"), "3");
}

TEST_P(McapRoundTrip, ChunkIndexesPointAtTheirChunksAndMessageIndexes) {
  const std::string path = TempPath("idx_" + std::to_string(static_cast<int>(GetParam())) + ".mcap");
  WriteSampleFile(path, SmallChunks(GetParam()));
  const std::string b = Slurp(path);
  Reader r(path);
  std::uint64_t previous_end = 0;
  for (const ChunkIndex& ci : r.chunk_indexes()) {
    ASSERT_LT(ci.chunk_start_offset + ci.chunk_length, b.size());
    EXPECT_EQ(static_cast<std::uint8_t>(b[ci.chunk_start_offset]), 0x06);
    EXPECT_EQ(ci.compression, std::string(CompressionName(GetParam())));
    EXPECT_GE(ci.message_start_time, previous_end);
    previous_end = ci.message_end_time;
    std::uint64_t indexes_bytes = 0;
    for (const auto& [channel, at] : ci.message_index_offsets) {
      ASSERT_LT(at, b.size());
      EXPECT_EQ(static_cast<std::uint8_t>(b[at]), 0x07);
      EXPECT_EQ(static_cast<std::uint8_t>(b[at + 9]) | static_cast<std::uint8_t>(b[at + 10]) << 8, channel);
      EXPECT_GE(at, ci.chunk_start_offset + ci.chunk_length);
      std::uint64_t len = 0;
      for (int i = 7; i >= 0; --i) len = (len << 8) | static_cast<std::uint8_t>(b[at + 1 + i]);
      indexes_bytes += 9 + len;
    }
    EXPECT_EQ(indexes_bytes, ci.message_index_length);
  }
}

// The same calls give the same bytes (the runs' determinism check compares run.mcap):
// nothing in the file depends on wall time or on the writer thread's timing.
TEST_P(McapRoundTrip, TheSameMessagesGiveTheSameBytes) {
  const std::string a = TempPath("same_a.mcap"), b = TempPath("same_b.mcap");
  WriteSampleFile(a, SmallChunks(GetParam()));
  Writer::Params slow_queue = SmallChunks(GetParam());
  slow_queue.queue_chunks = 1;  // other hand-over timing, same file
  WriteSampleFile(b, slow_queue);
  EXPECT_EQ(Slurp(a), Slurp(b));
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::kZstd, Compression::kLz4, Compression::kNone),
                         [](const auto& info) {
                           const auto name = CompressionName(info.param);
                           return name.empty() ? std::string("none") : std::string(name);
                         });

// Expects `fn` to throw a FormatError whose message holds every one of `parts`.
template <class Fn>
void ExpectFormatError(Fn&& fn, const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no FormatError";
  } catch (const FormatError& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST(McapCorruption, AFlippedByteInAChunkFailsItsCrcNamingFileOffsetAndRecord) {
  const std::string path = TempPath("corrupt_chunk.mcap");
  WriteSampleFile(path, SmallChunks(Compression::kNone));
  std::string b = Slurp(path);
  const ChunkIndex ci = Reader(path).chunk_indexes().at(2);
  b[ci.chunk_start_offset + ci.chunk_length - 5] ^= 0x01;  // inside the last message's data
  Spit(path, b);
  Reader r(path);  // the summary is intact
  ExpectFormatError([&] { ReadAll(r); },
                    {path, "byte " + std::to_string(ci.chunk_start_offset), "Chunk", "uncompressed CRC", "corrupt"});
}

TEST(McapCorruption, AFlippedByteInCompressedDataIsRefused) {
  for (Compression c : {Compression::kZstd, Compression::kLz4}) {
    const std::string path = TempPath("corrupt_" + std::string(CompressionName(c)) + ".mcap");
    WriteSampleFile(path, SmallChunks(c));
    std::string b = Slurp(path);
    const ChunkIndex ci = Reader(path).chunk_indexes().at(1);
    b[ci.chunk_start_offset + ci.chunk_length - ci.compressed_size / 2] ^= 0x20;
    Spit(path, b);
    Reader r(path);
    ExpectFormatError([&] { ReadAll(r); }, {path, "byte " + std::to_string(ci.chunk_start_offset), "Chunk"});
  }
}

TEST(McapCorruption, AFlippedByteOutsideChunksFailsTheDataSectionCrc) {
  const std::string path = TempPath("corrupt_index.mcap");
  WriteSampleFile(path, SmallChunks(Compression::kZstd));
  std::string b = Slurp(path);
  const ChunkIndex ci = Reader(path).chunk_indexes().at(0);
  const std::uint64_t index_at = ci.message_index_offsets.begin()->second;
  b[index_at + 9 + 2 + 4 + 8 + 1] ^= 0x01;  // the first entry's offset, which no reader of messages needs
  Spit(path, b);
  Reader r(path);
  ExpectFormatError([&] { ReadAll(r); }, {path, "DataEnd", "data section CRC"});
}

TEST(McapCorruption, AFlippedByteInTheSummaryFailsTheSummaryCrcOnOpen) {
  const std::string path = TempPath("corrupt_summary.mcap");
  WriteSampleFile(path, SmallChunks(Compression::kLz4));
  std::string b = Slurp(path);
  b[b.size() - 8 - 29 - 40] ^= 0x04;  // in the summary offsets
  Spit(path, b);
  ExpectFormatError([&] { Reader r(path); }, {path, "Footer", "summary CRC"});
}

// Whatever damage a file takes (a flipped byte, a cut, eight bytes of 0xFF
// such as a huge length), the reader either refuses it with an error or reads
// it; and every message it hands out before refusing is one that was written.
TEST(McapCorruption, RandomDamageIsRefusedOrReadNeverMisread) {
  for (Compression c : {Compression::kZstd, Compression::kLz4, Compression::kNone}) {
    const std::string path = TempPath("damage_src.mcap");
    Writer::Params p = SmallChunks(c);
    p.chunk_size_bytes = 4096;
    RecordingSink sent;
    {
      Writer w(path, p);
      test::WriteSample(w, 400, kSeed, &sent);
      w.Close();
    }
    const std::string original = Slurp(path);
    std::mt19937 rng(404);
    constexpr int kTrials = 150;
    int refused = 0, read = 0;
    for (int trial = 0; trial < kTrials; ++trial) {
      std::string b = original;
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng);
      if (trial % 3 == 0) b[at] = static_cast<char>(b[at] ^ (1 + rng() % 255));
      if (trial % 3 == 1) b.resize(at);
      if (trial % 3 == 2) b.replace(at, std::min<std::size_t>(8, b.size() - at), 8, '\xFF');
      const std::string damaged = TempPath("damaged.mcap");
      Spit(damaged, b);
      std::vector<RecordingSink::Message> got;
      try {
        Reader r(damaged);
        r.ForEachMessage([&](const MessageView& m) {
          got.push_back({m.channel.id, m.sequence, m.log_time_ns, m.publish_time_ns, std::string(m.data)});
        });
        ++read;
      } catch (const std::runtime_error&) {  // FormatError, or a read past the end
        ++refused;
      }
      ASSERT_LE(got.size(), sent.messages.size());
      for (std::size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].data, sent.messages[i].data) << "trial " << trial << " at byte " << at << ", message " << i;
        ASSERT_EQ(got[i].log_ns, sent.messages[i].log_ns) << "trial " << trial;
        ASSERT_EQ(got[i].channel, sent.messages[i].channel) << "trial " << trial;
      }
    }
    EXPECT_EQ(refused + read, kTrials);
    EXPECT_GT(refused, kTrials / 2) << CompressionName(c);  // most damage is caught, not read around
  }
}

TEST(McapCorruption, NotAnMcapFile) {
  const std::string path = TempPath("not.mcap");
  Spit(path, "PLY\nformat binary_little_endian 1.0\n");
  ExpectFormatError([&] { Reader r(path); }, {path, "byte 0", "bad magic"});
  EXPECT_THROW(Reader(TempPath("missing.mcap")), std::runtime_error);
}

TEST(McapTruncation, CompleteChunksOfACutFileAreRead) {
  const std::string path = TempPath("full.mcap");
  const RecordingSink sent = WriteSampleFile(path, SmallChunks(Compression::kZstd));
  const std::string b = Slurp(path);
  const std::vector<ChunkIndex> chunks = Reader(path).chunk_indexes();
  const std::size_t k = chunks.size() / 2;
  std::size_t before = 0;  // messages in chunks 0..k-1 (log times rise with the file)
  for (const auto& m : sent.messages) before += m.log_ns <= chunks[k - 1].message_end_time ? 1 : 0;
  for (const std::uint64_t cut : {chunks[k].chunk_start_offset, chunks[k].chunk_start_offset + 3,
                                  chunks[k].chunk_start_offset + chunks[k].chunk_length / 2}) {
    const std::string cut_path = TempPath("cut_" + std::to_string(cut) + ".mcap");
    Spit(cut_path, b.substr(0, cut));
    Reader r(cut_path);
    EXPECT_FALSE(r.complete());
    EXPECT_FALSE(r.has_summary());
    ScanResult scan;
    const auto got = ReadAll(r, &scan);
    EXPECT_TRUE(scan.truncated) << cut;
    EXPECT_NE(scan.truncation.find("cut off"), std::string::npos) << scan.truncation;
    EXPECT_EQ(scan.chunks, k);
    ASSERT_EQ(got.size(), before) << "cut at " << cut;
    for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].data, sent.messages[i].data);
  }
}

TEST(McapTruncation, AKilledWriterLeavesItsWrittenChunksReadable) {
  const std::string path = TempPath("killed.mcap");
  constexpr std::uint64_t kEnoughBytes = 4 * test::kSmallChunkBytes;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Writes until the writer's thread has put several chunks in the file, then dies mid-run.
    Writer w(path, SmallChunks(Compression::kLz4));
    Bus bus;
    bus.Attach(&w);
    const std::uint16_t ch = bus.AddChannel(0, "/killed", "x-raw");
    for (std::uint64_t i = 0; i < 10'000'000; ++i) {
      bus.Write(ch, i * test::kStepNs, i * test::kStepNs, std::string(100, static_cast<char>('a' + i % 26)));
      struct stat st {};
      if (i % 64 == 0 && ::stat(path.c_str(), &st) == 0 && static_cast<std::uint64_t>(st.st_size) > kEnoughBytes) {
        ::raise(SIGKILL);
      }
    }
    ::_exit(3);  // never reached the size: the parent's checks fail
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
  Reader r(path);
  EXPECT_FALSE(r.complete());
  ScanResult scan;
  const auto got = ReadAll(r, &scan);
  EXPECT_TRUE(scan.truncated);
  EXPECT_GE(scan.chunks, 1u);
  ASSERT_GT(got.size(), 0u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].sequence, i);  // a prefix of what was written, nothing skipped
    ASSERT_EQ(got[i].data, std::string(100, static_cast<char>('a' + i % 26)));
  }
}

TEST(McapErrors, ADiskFullIsRaisedByWriteOrCloseNamingTheFile) {
  Writer w("/dev/full", SmallChunks(Compression::kNone));
  Bus bus;
  bus.Attach(&w);
  std::string error;
  try {  // the header's write may have failed already: then AddChannel raises it
    const std::uint16_t ch = bus.AddChannel(0, "/x", "x-raw");
    for (int i = 0; i < 100'000; ++i) bus.Write(ch, i, i, std::string(200, 'x'));
    w.Close();
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("/dev/full"), std::string::npos) << error;
  EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
  EXPECT_THROW(w.Close(), std::runtime_error);  // and again: the file is not good
}

TEST(McapErrors, CannotCreateTheFile) {
  try {
    Writer w("/nonexistent_dir_waco/run.mcap");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_waco/run.mcap"), std::string::npos) << e.what();
  }
}

TEST(McapErrors, WriterRefusesBadParamsAndUnknownIds) {
  Writer::Params p;
  for (int level : {kZstdMinLevel - 1, kZstdMaxLevel + 1}) {
    p.zstd_level = level;
    EXPECT_THROW(p.Validate(), std::invalid_argument) << level;
  }
  for (int level : {kZstdMinLevel, 0, kZstdMaxLevel}) {   // zstd's fast levels, its default (0), its slowest
    p.zstd_level = level;
    EXPECT_NO_THROW(p.Validate()) << level;
  }
  p = {};
  p.chunk_size_bytes = 0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = {};
  p.max_chunk_span_s = -1;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = {};
  p.queue_chunks = 0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  Writer w(TempPath("ids.mcap"));
  EXPECT_THROW(w.Write(1, 0, 0, 0, "x"), std::invalid_argument);
  EXPECT_THROW(w.AddChannel({1, 5, "/x", "json", {}}), std::invalid_argument);
  EXPECT_THROW(w.AddSchema({0, "s", "", ""}), std::invalid_argument);
  w.AddSchema({1, "s", "jsonschema", "{}"});
  w.AddSchema({1, "s", "jsonschema", "{}"});  // the same again: fine
  EXPECT_THROW(w.AddSchema({1, "t", "jsonschema", "{}"}), std::invalid_argument);
  w.Close();
  EXPECT_THROW(w.AddSchema({2, "s", "", ""}), std::logic_error);
}

TEST(McapChunking, AChunkClosesAfterItsLogTimeSpan) {
  const std::string path = TempPath("span.mcap");
  Writer::Params p;
  p.max_chunk_span_s = 0.5;
  {
    Writer w(path, p);
    Bus bus;
    bus.Attach(&w);
    const std::uint16_t ch = bus.AddChannel(0, "/slow", "x-raw");
    for (int i = 0; i <= 40; ++i) bus.Write(ch, ToNanoseconds(0.1 * i), ToNanoseconds(0.1 * i), "tick");
    EXPECT_EQ(w.chunks_handed_over(), 6u);  // the seventh is still open
    w.Close();
    EXPECT_EQ(w.chunks_handed_over(), 7u);
    EXPECT_EQ(w.message_count(), 41u);
  }
  Reader r(path);
  // 4.0 s of messages at 0.1 s in chunks spanning >= 0.5 s: 6 messages per chunk.
  EXPECT_EQ(r.statistics()->chunk_count, 7u);
  for (const ChunkIndex& ci : r.chunk_indexes()) EXPECT_LE(ci.message_end_time - ci.message_start_time, 500'000'000u);
}

}  // namespace
}  // namespace waco::mcap
