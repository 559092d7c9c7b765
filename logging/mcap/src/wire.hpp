#pragma once
// MCAP serialization (spec, "Serialization"): little-endian integers,
// uint32-length-prefixed strings, maps and arrays, uint64-prefixed byte
// fields; and the records the writer emits. Private to waco_mcap.
#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "waco/mcap/records.hpp"
#include "waco/mcap/sink.hpp"

namespace waco::mcap::wire {

// Appends to a byte string.
class ByteWriter {
 public:
  explicit ByteWriter(std::string& out) : out_(out) {}
  void U8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U16(std::uint16_t v) { Le(v, 2); }
  void U32(std::uint32_t v) { Le(v, 4); }
  void U64(std::uint64_t v) { Le(v, 8); }
  void Bytes(std::string_view b) { out_.append(b.data(), b.size()); }
  void String(std::string_view s);           // uint32 length + bytes
  void StringMap(const std::map<std::string, std::string>& m);
  void IdMap(const std::map<std::uint16_t, std::uint64_t>& m);  // Map<uint16, uint64>
  // Starts a record; returns the position of its length field for EndRecord.
  std::size_t BeginRecord(Opcode op);
  void EndRecord(std::size_t length_at);
  // A uint32 byte length to fill in later (Array, Map).
  std::size_t BeginLength32();
  void EndLength32(std::size_t length_at);
  std::size_t size() const { return out_.size(); }

 private:
  void Le(std::uint64_t v, int n);
  void Patch(std::size_t at, std::uint64_t v, int n);
  std::string& out_;
};

// Thrown by ByteReader when a field runs past the end of what it reads.
class ShortRead : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads fields from a record's content; throws ShortRead naming the field.
class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}
  std::uint8_t U8(const char* field) { return static_cast<std::uint8_t>(Le(1, field)); }
  std::uint16_t U16(const char* field) { return static_cast<std::uint16_t>(Le(2, field)); }
  std::uint32_t U32(const char* field) { return static_cast<std::uint32_t>(Le(4, field)); }
  std::uint64_t U64(const char* field) { return Le(8, field); }
  std::string_view Bytes(std::size_t n, const char* field);
  std::string String(const char* field) { return std::string(Bytes(U32(field), field)); }
  std::map<std::string, std::string> StringMap(const char* field);
  std::map<std::uint16_t, std::uint64_t> IdMap(const char* field);  // Map<uint16, uint64>
  std::string_view Rest() { return Bytes(remaining(), "rest"); }
  std::size_t remaining() const { return in_.size() - pos_; }
  std::size_t position() const { return pos_; }

 private:
  std::uint64_t Le(int n, const char* field);
  std::string_view in_;
  std::size_t pos_ = 0;
};

// One entry of a MessageIndex: (log_time, offset in the uncompressed chunk).
using IndexEntry = std::pair<std::uint64_t, std::uint64_t>;


void PutHeader(ByteWriter& w, std::string_view profile, std::string_view library);
void PutSchema(ByteWriter& w, const Schema& s);
void PutChannel(ByteWriter& w, const Channel& c);
void PutMessage(ByteWriter& w, std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                std::uint64_t publish_time, std::string_view data);
void PutMessageIndex(ByteWriter& w, std::uint16_t channel_id, const std::vector<IndexEntry>& entries);
void PutChunkIndex(ByteWriter& w, const ChunkIndex& c);
void PutStatistics(ByteWriter& w, const Statistics& s);
void PutSummaryOffset(ByteWriter& w, Opcode group, std::uint64_t start, std::uint64_t length);
void PutDataEnd(ByteWriter& w, std::uint32_t data_section_crc);
// The Footer without its last field (the summary CRC covers these bytes).
void PutFooterUpToCrc(ByteWriter& w, std::uint64_t summary_start, std::uint64_t summary_offset_start);

Schema GetSchema(ByteReader& r);
Channel GetChannel(ByteReader& r);
ChunkIndex GetChunkIndex(ByteReader& r);
Statistics GetStatistics(ByteReader& r);

}  // namespace waco::mcap::wire
