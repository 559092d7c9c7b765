#pragma once
// An MCAP file reader (mcap.dev/spec) that checks everything it reads.
//
// Opening reads the magic, the Header and, when the file is complete, the
// Footer and the summary section (schemas, channels, Statistics, chunk
// indexes), verifying the summary CRC. ForEachMessage then reads the data
// section from the start, in file order: it decompresses every chunk (zstd,
// lz4, none), verifies each chunk's CRC and, at DataEnd, the data section's
// CRC, and calls back once per Message record.
//
// A truncated file (a run that was killed: no trailing magic) opens without a
// summary; ForEachMessage reads the complete records it finds, stops at the
// first incomplete one and reports `truncated` with where it stopped.
//
// Errors: anything malformed throws FormatError, whose message names the file,
// the byte offset of the record and the record (e.g. "run.mcap: byte 1234:
// Chunk: uncompressed CRC 0x... != 0x... recorded"); I/O failures throw
// std::runtime_error naming the file. Units: times in ns, offsets in bytes
// from the file's start. Threads: one Reader is used by one thread at a time.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "waco/mcap/records.hpp"
#include "waco/mcap/sink.hpp"

namespace waco::mcap {

class FormatError : public std::runtime_error {
 public:
  FormatError(const std::string& path, std::uint64_t offset, const std::string& record, const std::string& what);
  std::uint64_t offset() const { return offset_; }

 private:
  std::uint64_t offset_;
};

struct MessageView {
  const Channel& channel;
  const Schema* schema;  // nullptr when the channel has none (schema id 0)
  std::uint32_t sequence;
  std::uint64_t log_time_ns, publish_time_ns;
  std::string_view data;  // valid during the callback only
};

struct ScanResult {
  std::uint64_t messages = 0;   // Message records delivered
  std::uint64_t chunks = 0;     // Chunk records read (each CRC-checked)
  bool data_crc_checked = false;  // DataEnd carried a CRC and it matched
  bool truncated = false;       // the file ended before DataEnd
  std::uint64_t end_offset = 0; // where reading stopped (DataEnd, or the incomplete record)
  std::string truncation;       // what was incomplete, when truncated
};

class Reader {
 public:
  struct Params {
    // A record (or a chunk's uncompressed records) larger than this is refused
    // rather than allocated: a corrupt length must not exhaust memory.
    std::uint64_t max_record_bytes = 1ull << 32;  // 4 GiB
    void Validate() const;
  };

  explicit Reader(std::string path);
  Reader(std::string path, Params params);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& path() const { return path_; }
  std::uint64_t file_size() const { return file_size_; }
  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  // False for a truncated file (no footer); then the summary below is empty.
  bool complete() const { return complete_; }
  bool has_summary() const { return has_summary_; }
  // From the summary; after ForEachMessage also every schema/channel the data held.
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  const std::optional<Statistics>& statistics() const { return statistics_; }
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  // The channel with this topic, or nullptr.
  const Channel* FindChannel(std::string_view topic) const;

  ScanResult ForEachMessage(const std::function<void(const MessageView&)>& fn);

 private:
  struct Record;
  void ReadFooterAndSummary();
  void ParseSummary(std::uint64_t start, std::string_view bytes);
  bool ReadRecord(std::uint64_t offset, Record& out, std::string* incomplete);
  std::string_view ChunkRecords(const Record& r, std::uint64_t& start_time, std::uint64_t& end_time);
  void ReadChunk(const Record& r, const std::function<void(const MessageView&)>& fn, ScanResult& result);
  void Dispatch(std::uint64_t offset, std::uint8_t opcode, std::string_view content, const char* where,
                const std::function<void(const MessageView&)>& fn, ScanResult& result);
  void AddSchema(std::uint64_t offset, Schema s);
  void AddChannel(std::uint64_t offset, Channel c);
  void ReadAt(std::uint64_t offset, void* out, std::size_t n);
  [[noreturn]] void Fail(std::uint64_t offset, std::uint8_t opcode, const std::string& what) const;

  std::string path_;
  Params params_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_size_ = 0;
  std::string profile_, library_;
  std::uint64_t data_start_ = 0;  // the first record after the Header
  bool complete_ = false, has_summary_ = false;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::string chunk_buffer_;  // a chunk's decompressed records, reused
};

}  // namespace waco::mcap
