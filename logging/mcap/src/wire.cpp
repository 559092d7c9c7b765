#include "wire.hpp"

#include <limits>

namespace waco::mcap::wire {
namespace {

constexpr int kBitsPerByte = 8;
constexpr std::uint64_t kMaxLength32 = std::numeric_limits<std::uint32_t>::max();

}  // namespace

void ByteWriter::Le(std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) out_.push_back(static_cast<char>((v >> (kBitsPerByte * i)) & 0xFFu));
}

void ByteWriter::Patch(std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) out_[at + i] = static_cast<char>((v >> (kBitsPerByte * i)) & 0xFFu);
}

void ByteWriter::String(std::string_view s) {
  if (s.size() > kMaxLength32) {
    throw std::length_error("mcap: a string of " + std::to_string(s.size()) + " bytes exceeds the uint32 length");
  }
  U32(static_cast<std::uint32_t>(s.size()));
  Bytes(s);
}

void ByteWriter::StringMap(const std::map<std::string, std::string>& m) {
  const std::size_t at = BeginLength32();
  for (const auto& [key, value] : m) {
    String(key);
    String(value);
  }
  EndLength32(at);
}

void ByteWriter::IdMap(const std::map<std::uint16_t, std::uint64_t>& m) {
  const std::size_t at = BeginLength32();
  for (const auto& [id, value] : m) {
    U16(id);
    U64(value);
  }
  EndLength32(at);
}

std::size_t ByteWriter::BeginRecord(Opcode op) {
  U8(static_cast<std::uint8_t>(op));
  const std::size_t at = out_.size();
  U64(0);
  return at;
}

void ByteWriter::EndRecord(std::size_t length_at) { Patch(length_at, out_.size() - length_at - 8, 8); }

std::size_t ByteWriter::BeginLength32() {
  const std::size_t at = out_.size();
  U32(0);
  return at;
}

void ByteWriter::EndLength32(std::size_t length_at) {
  const std::uint64_t n = out_.size() - length_at - 4;
  if (n > kMaxLength32) {
    throw std::length_error("mcap: a map or array of " + std::to_string(n) + " bytes exceeds the uint32 length");
  }
  Patch(length_at, n, 4);
}

std::uint64_t ByteReader::Le(int n, const char* field) {
  const std::string_view b = Bytes(static_cast<std::size_t>(n), field);
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << kBitsPerByte) | static_cast<std::uint8_t>(b[i]);
  return v;
}

std::string_view ByteReader::Bytes(std::size_t n, const char* field) {
  if (n > remaining()) {
    throw ShortRead(std::string("field '") + field + "' needs " + std::to_string(n) + " bytes at content byte " +
                    std::to_string(pos_) + ", only " + std::to_string(remaining()) + " left");
  }
  const std::string_view b = in_.substr(pos_, n);
  pos_ += n;
  return b;
}

std::map<std::string, std::string> ByteReader::StringMap(const char* field) {
  ByteReader inner(Bytes(U32(field), field));
  std::map<std::string, std::string> m;
  while (inner.remaining() > 0) {
    std::string key = inner.String(field);
    m[std::move(key)] = inner.String(field);
  }
  return m;
}

std::map<std::uint16_t, std::uint64_t> ByteReader::IdMap(const char* field) {
  ByteReader inner(Bytes(U32(field), field));
  std::map<std::uint16_t, std::uint64_t> m;
  while (inner.remaining() > 0) {
    const std::uint16_t id = inner.U16(field);
    m[id] = inner.U64(field);
  }
  return m;
}

void PutHeader(ByteWriter& w, std::string_view profile, std::string_view library) {
  const std::size_t at = w.BeginRecord(Opcode::kHeader);
  w.String(profile);
  w.String(library);
  w.EndRecord(at);
}

void PutSchema(ByteWriter& w, const Schema& s) {
  const std::size_t at = w.BeginRecord(Opcode::kSchema);
  w.U16(s.id);
  w.String(s.name);
  w.String(s.encoding);
  w.String(s.data);  // uint32 length-prefixed bytes: the same layout as a String
  w.EndRecord(at);
}

void PutChannel(ByteWriter& w, const Channel& c) {
  const std::size_t at = w.BeginRecord(Opcode::kChannel);
  w.U16(c.id);
  w.U16(c.schema_id);
  w.String(c.topic);
  w.String(c.message_encoding);
  w.StringMap(c.metadata);
  w.EndRecord(at);
}

void PutMessage(ByteWriter& w, std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                std::uint64_t publish_time, std::string_view data) {
  const std::size_t at = w.BeginRecord(Opcode::kMessage);
  w.U16(channel_id);
  w.U32(sequence);
  w.U64(log_time);
  w.U64(publish_time);
  w.Bytes(data);
  w.EndRecord(at);
}

void PutMessageIndex(ByteWriter& w, std::uint16_t channel_id, const std::vector<IndexEntry>& entries) {
  const std::size_t at = w.BeginRecord(Opcode::kMessageIndex);
  w.U16(channel_id);
  const std::size_t array_at = w.BeginLength32();
  for (const auto& [log_time, offset] : entries) {
    w.U64(log_time);
    w.U64(offset);
  }
  w.EndLength32(array_at);
  w.EndRecord(at);
}

void PutChunkIndex(ByteWriter& w, const ChunkIndex& c) {
  const std::size_t at = w.BeginRecord(Opcode::kChunkIndex);
  w.U64(c.message_start_time);
  w.U64(c.message_end_time);
  w.U64(c.chunk_start_offset);
  w.U64(c.chunk_length);
  w.IdMap(c.message_index_offsets);
  w.U64(c.message_index_length);
  w.String(c.compression);
  w.U64(c.compressed_size);
  w.U64(c.uncompressed_size);
  w.EndRecord(at);
}

void PutStatistics(ByteWriter& w, const Statistics& s) {
  const std::size_t at = w.BeginRecord(Opcode::kStatistics);
  w.U64(s.message_count);
  w.U16(s.schema_count);
  w.U32(s.channel_count);
  w.U32(s.attachment_count);
  w.U32(s.metadata_count);
  w.U32(s.chunk_count);
  w.U64(s.message_start_time);
  w.U64(s.message_end_time);
  w.IdMap(s.channel_message_counts);
  w.EndRecord(at);
}

void PutSummaryOffset(ByteWriter& w, Opcode group, std::uint64_t start, std::uint64_t length) {
  const std::size_t at = w.BeginRecord(Opcode::kSummaryOffset);
  w.U8(static_cast<std::uint8_t>(group));
  w.U64(start);
  w.U64(length);
  w.EndRecord(at);
}

void PutDataEnd(ByteWriter& w, std::uint32_t data_section_crc) {
  const std::size_t at = w.BeginRecord(Opcode::kDataEnd);
  w.U32(data_section_crc);
  w.EndRecord(at);
}

void PutFooterUpToCrc(ByteWriter& w, std::uint64_t summary_start, std::uint64_t summary_offset_start) {
  w.U8(static_cast<std::uint8_t>(Opcode::kFooter));
  w.U64(kFooterContentBytes);
  w.U64(summary_start);
  w.U64(summary_offset_start);
}

Schema GetSchema(ByteReader& r) {
  Schema s;
  s.id = r.U16("id");
  s.name = r.String("name");
  s.encoding = r.String("encoding");
  s.data = r.String("data");
  return s;
}

Channel GetChannel(ByteReader& r) {
  Channel c;
  c.id = r.U16("id");
  c.schema_id = r.U16("schema_id");
  c.topic = r.String("topic");
  c.message_encoding = r.String("message_encoding");
  c.metadata = r.StringMap("metadata");
  return c;
}

ChunkIndex GetChunkIndex(ByteReader& r) {
  ChunkIndex c;
  c.message_start_time = r.U64("message_start_time");
  c.message_end_time = r.U64("message_end_time");
  c.chunk_start_offset = r.U64("chunk_start_offset");
  c.chunk_length = r.U64("chunk_length");
  c.message_index_offsets = r.IdMap("message_index_offsets");
  c.message_index_length = r.U64("message_index_length");
  c.compression = r.String("compression");
  c.compressed_size = r.U64("compressed_size");
  c.uncompressed_size = r.U64("uncompressed_size");
  return c;
}

Statistics GetStatistics(ByteReader& r) {
  Statistics s;
  s.message_count = r.U64("message_count");
  s.schema_count = r.U16("schema_count");
  s.channel_count = r.U32("channel_count");
  s.attachment_count = r.U32("attachment_count");
  s.metadata_count = r.U32("metadata_count");
  s.chunk_count = r.U32("chunk_count");
  s.message_start_time = r.U64("message_start_time");
  s.message_end_time = r.U64("message_end_time");
  s.channel_message_counts = r.IdMap("channel_message_counts");
  return s;
}

}  // namespace waco::mcap::wire
