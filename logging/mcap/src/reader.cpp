#include "waco/mcap/reader.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <limits>

#include "compression.hpp"
#include "wire.hpp"

namespace waco::mcap {
namespace {

constexpr std::size_t kFooterRecordBytes = kRecordPrefixBytes + kFooterContentBytes;
// Message: channel_id (2), sequence (4), log_time (8), publish_time (8), then data.
constexpr std::size_t kMessageFixedBytes = 2 + 4 + 8 + 8;
constexpr std::size_t kMessageLogTimeAt = 2 + 4;  // after channel_id and sequence
// The Footer bytes the summary CRC covers: opcode, length, summary_start, summary_offset_start.
constexpr std::size_t kFooterCrcCoveredBytes = kRecordPrefixBytes + 8 + 8;

std::string Hex32(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", v);
  return text;
}

std::uint64_t Le64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

bool IsAllowedInDataSection(std::uint8_t op) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::kChunkIndex:
    case Opcode::kAttachmentIndex:
    case Opcode::kStatistics:
    case Opcode::kMetadataIndex:
    case Opcode::kSummaryOffset:
    case Opcode::kHeader:
    case Opcode::kFooter: return false;
    default: return true;
  }
}

}  // namespace

FormatError::FormatError(const std::string& path, std::uint64_t offset, const std::string& record,
                         const std::string& what)
    : std::runtime_error(path + ": byte " + std::to_string(offset) + ": " + record + ": " + what), offset_(offset) {}

struct Reader::Record {
  std::uint64_t offset = 0;
  std::uint8_t opcode = 0;
  std::string content;
};

void Reader::Params::Validate() const {
  if (max_record_bytes == 0) throw std::invalid_argument("mcap::Reader::Params: max_record_bytes must be > 0");
}

Reader::Reader(std::string path) : Reader(std::move(path), Params{}) {}

Reader::Reader(std::string path, Params params) : path_(std::move(path)), params_(params) {
  params_.Validate();
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0) {
    throw std::runtime_error(path_ + ": cannot open the MCAP file: " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) throw std::runtime_error(path_ + ": not a regular file");
  file_ = std::fopen(path_.c_str(), "rb");
  if (file_ == nullptr) throw std::runtime_error(path_ + ": cannot open the MCAP file: " + std::strerror(errno));
  file_size_ = static_cast<std::uint64_t>(st.st_size);
  try {
    unsigned char magic[kMagic.size()];
    if (file_size_ < kMagic.size()) Fail(0, 0, "the file is " + std::to_string(file_size_) + " bytes, no MCAP magic");
    ReadAt(0, magic, sizeof magic);
    if (std::memcmp(magic, kMagic.data(), kMagic.size()) != 0) Fail(0, 0, "not an MCAP file (bad magic)");
    ReadFooterAndSummary();
    Record header;
    std::string incomplete;
    if (!ReadRecord(kMagic.size(), header, &incomplete)) Fail(kMagic.size(), 1, "incomplete: " + incomplete);
    if (header.opcode != static_cast<std::uint8_t>(Opcode::kHeader)) {
      Fail(kMagic.size(), header.opcode, "the first record must be a Header");
    }
    wire::ByteReader r(header.content);
    profile_ = r.String("profile");
    library_ = r.String("library");
    data_start_ = kMagic.size() + kRecordPrefixBytes + header.content.size();
  } catch (const wire::ShortRead& e) {
    std::fclose(file_);
    throw FormatError(path_, kMagic.size(), "Header", e.what());
  } catch (...) {
    std::fclose(file_);
    throw;
  }
}

Reader::~Reader() {
  if (file_ != nullptr) std::fclose(file_);
}

void Reader::Fail(std::uint64_t offset, std::uint8_t opcode, const std::string& what) const {
  throw FormatError(path_, offset, opcode == 0 ? "file" : OpcodeName(opcode), what);
}

void Reader::ReadAt(std::uint64_t offset, void* out, std::size_t n) {
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(out, 1, n, file_) != n) {
    const char* why = std::ferror(file_) ? std::strerror(errno) : "end of file";
    throw std::runtime_error(path_ + ": cannot read " + std::to_string(n) + " bytes at byte " +
                             std::to_string(offset) + ": " + why);
  }
}

const Channel* Reader::FindChannel(std::string_view topic) const {
  for (const auto& [id, c] : channels_) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
}

void Reader::ReadFooterAndSummary() {
  const std::uint64_t min_complete = kMagic.size() * 2 + kRecordPrefixBytes + kFooterRecordBytes;
  if (file_size_ < min_complete) return;  // too short to hold a footer: truncated
  unsigned char tail[kFooterRecordBytes + kMagic.size()];
  const std::uint64_t footer_at = file_size_ - sizeof tail;
  ReadAt(footer_at, tail, sizeof tail);
  if (std::memcmp(tail + kFooterRecordBytes, kMagic.data(), kMagic.size()) != 0) return;  // truncated
  const std::uint64_t length = Le64(tail + 1);
  if (tail[0] != static_cast<std::uint8_t>(Opcode::kFooter) || length != kFooterContentBytes) {
    Fail(footer_at, tail[0], "the trailing magic is not preceded by a Footer of 20 bytes");
  }
  complete_ = true;
  const std::uint64_t summary_start = Le64(tail + kRecordPrefixBytes);
  const std::uint64_t summary_offset_start = Le64(tail + kRecordPrefixBytes + 8);
  std::uint32_t summary_crc = 0;
  for (int i = 3; i >= 0; --i) summary_crc = (summary_crc << 8) | tail[kRecordPrefixBytes + 16 + i];
  if (summary_start == 0) return;
  if (summary_start < kMagic.size() || summary_start > footer_at ||
      (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_at))) {
    Fail(footer_at, tail[0], "summary_start " + std::to_string(summary_start) + " / summary_offset_start " +
                                 std::to_string(summary_offset_start) + " outside the file's summary area");
  }
  const std::uint64_t bytes_n = footer_at - summary_start;
  if (bytes_n > params_.max_record_bytes) Fail(summary_start, 0, "summary section too large");
  std::string bytes(bytes_n + kFooterCrcCoveredBytes, '\0');
  ReadAt(summary_start, bytes.data(), bytes.size());
  if (summary_crc != 0 && ComputeCrc32(bytes) != summary_crc) {
    Fail(footer_at, tail[0], "summary CRC " + Hex32(ComputeCrc32(bytes)) + " != " + Hex32(summary_crc) +
                                 " recorded (the summary section is corrupt)");
  }
  bytes.resize(bytes_n);
  ParseSummary(summary_start, bytes);
  has_summary_ = true;
}

void Reader::ParseSummary(std::uint64_t start, std::string_view bytes) {
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::uint64_t at = start + pos;
    if (bytes.size() - pos < kRecordPrefixBytes) Fail(at, 0, "a summary record's prefix runs into the Footer");
    const auto op = static_cast<std::uint8_t>(bytes[pos]);
    const std::uint64_t length = Le64(reinterpret_cast<const unsigned char*>(bytes.data() + pos + 1));
    if (length > bytes.size() - pos - kRecordPrefixBytes) Fail(at, op, "content runs into the Footer");
    wire::ByteReader r(bytes.substr(pos + kRecordPrefixBytes, length));
    try {
      switch (static_cast<Opcode>(op)) {
        case Opcode::kSchema: AddSchema(at, wire::GetSchema(r)); break;
        case Opcode::kChannel: AddChannel(at, wire::GetChannel(r)); break;
        case Opcode::kStatistics:
          if (statistics_) Fail(at, op, "a second Statistics record");
          statistics_ = wire::GetStatistics(r);
          break;
        case Opcode::kChunkIndex: chunk_indexes_.push_back(wire::GetChunkIndex(r)); break;
        case Opcode::kSummaryOffset: {
          r.U8("group_opcode");
          const std::uint64_t group_start = r.U64("group_start"), group_length = r.U64("group_length");
          if (group_start < start || group_start + group_length > start + bytes.size()) {
            Fail(at, op, "group " + std::to_string(group_start) + "+" + std::to_string(group_length) +
                             " outside the summary section");
          }
          break;
        }
        case Opcode::kAttachmentIndex:
        case Opcode::kMetadataIndex: break;
        default:
          if (op >= 1 && op <= static_cast<std::uint8_t>(Opcode::kDataEnd)) {
            Fail(at, op, "not allowed in the summary section");
          }
          break;  // unknown opcodes are skipped, as the spec asks
      }
    } catch (const wire::ShortRead& e) {
      Fail(at, op, e.what());
    }
    pos += kRecordPrefixBytes + length;
  }
}

void Reader::AddSchema(std::uint64_t offset, Schema s) {
  if (s.id == 0) return;  // "invalid and should be ignored by readers"
  const auto [it, added] = schemas_.emplace(s.id, s);
  if (!added && (it->second.name != s.name || it->second.encoding != s.encoding || it->second.data != s.data)) {
    Fail(offset, static_cast<std::uint8_t>(Opcode::kSchema),
         "schema id " + std::to_string(s.id) + " ('" + s.name + "') differs from an earlier record of the same id");
  }
}

void Reader::AddChannel(std::uint64_t offset, Channel c) {
  constexpr auto op = static_cast<std::uint8_t>(Opcode::kChannel);
  if (c.schema_id != 0 && schemas_.count(c.schema_id) == 0) {
    Fail(offset, op, "channel '" + c.topic + "' refers to schema id " + std::to_string(c.schema_id) +
                         ", which no earlier Schema record defines");
  }
  const auto [it, added] = channels_.emplace(c.id, c);
  const Channel& old = it->second;
  if (!added && (old.topic != c.topic || old.schema_id != c.schema_id ||
                 old.message_encoding != c.message_encoding || old.metadata != c.metadata)) {
    Fail(offset, op, "channel id " + std::to_string(c.id) + " ('" + c.topic +
                         "') differs from an earlier record of the same id ('" + old.topic + "')");
  }
}

bool Reader::ReadRecord(std::uint64_t offset, Record& out, std::string* incomplete) {
  const std::uint64_t limit = file_size_ - (complete_ ? kFooterRecordBytes + kMagic.size() : 0);
  auto short_of = [&](const std::string& what) {
    if (complete_) Fail(offset, out.opcode, what + " runs past the data section");
    *incomplete = what + " at byte " + std::to_string(offset) + " is cut off by the end of the file (" +
                  std::to_string(file_size_) + " bytes)";
    return false;
  };
  out.offset = offset;
  out.opcode = 0;
  if (offset + kRecordPrefixBytes > limit) return short_of("a record's prefix");
  unsigned char prefix[kRecordPrefixBytes];
  ReadAt(offset, prefix, sizeof prefix);
  out.opcode = prefix[0];
  const std::uint64_t length = Le64(prefix + 1);
  if (length > limit - offset - kRecordPrefixBytes) {
    return short_of(OpcodeName(out.opcode) + " of " + std::to_string(length) + " bytes");
  }
  if (length > params_.max_record_bytes) {
    Fail(offset, out.opcode, "content length " + std::to_string(length) + " exceeds max_record_bytes " +
                                 std::to_string(params_.max_record_bytes));
  }
  out.content.resize(length);
  ReadAt(offset + kRecordPrefixBytes, out.content.data(), length);
  return true;
}

ScanResult Reader::ForEachMessage(const std::function<void(const MessageView&)>& fn) {
  ScanResult result;
  Crc32 crc;
  {
    std::string head(data_start_, '\0');
    ReadAt(0, head.data(), head.size());
    crc.Update(head);
  }
  std::uint64_t offset = data_start_;
  Record r;
  for (;;) {
    if (!ReadRecord(offset, r, &result.truncation)) {
      result.truncated = true;
      break;
    }
    if (r.opcode == static_cast<std::uint8_t>(Opcode::kDataEnd)) {
      wire::ByteReader dr(r.content);
      std::uint32_t recorded = 0;
      try {
        recorded = dr.U32("data_section_crc");
      } catch (const wire::ShortRead& e) {
        Fail(offset, r.opcode, e.what());
      }
      if (recorded != 0 && recorded != crc.Value()) {
        Fail(offset, r.opcode, "data section CRC " + Hex32(crc.Value()) + " != " + Hex32(recorded) +
                                   " recorded (a byte before this record is corrupt)");
      }
      result.data_crc_checked = recorded != 0;
      break;
    }
    crc.Update(reinterpret_cast<const char*>(&r.opcode), 1);
    unsigned char length[8];
    for (int i = 0; i < 8; ++i) length[i] = static_cast<unsigned char>((r.content.size() >> (8 * i)) & 0xFFu);
    crc.Update(length, sizeof length);
    crc.Update(r.content);
    if (!IsAllowedInDataSection(r.opcode)) Fail(offset, r.opcode, "not allowed in the data section");
    if (r.opcode == static_cast<std::uint8_t>(Opcode::kChunk)) {
      ReadChunk(r, fn, result);
    } else {
      Dispatch(offset, r.opcode, r.content, "", fn, result);
    }
    offset += kRecordPrefixBytes + r.content.size();
  }
  result.end_offset = offset;
  if (!complete_ && !result.truncated) {
    result.truncated = true;
    result.truncation = "the file has no Footer (it ends after DataEnd, at byte " + std::to_string(file_size_) + ")";
  }
  return result;
}

void Reader::Dispatch(std::uint64_t offset, std::uint8_t opcode, std::string_view content, const char* where,
                      const std::function<void(const MessageView&)>& fn, ScanResult& result) {
  wire::ByteReader r(content);
  try {
    switch (static_cast<Opcode>(opcode)) {
      case Opcode::kSchema: AddSchema(offset, wire::GetSchema(r)); return;
      case Opcode::kChannel: AddChannel(offset, wire::GetChannel(r)); return;
      case Opcode::kMessage: {
        if (content.size() < kMessageFixedBytes) r.Bytes(kMessageFixedBytes, "channel_id..publish_time");
        const std::uint16_t channel_id = r.U16("channel_id");
        const std::uint32_t sequence = r.U32("sequence");
        const std::uint64_t log_time = r.U64("log_time"), publish_time = r.U64("publish_time");
        const auto channel = channels_.find(channel_id);
        if (channel == channels_.end()) {
          Fail(offset, opcode, std::string(where) + "channel id " + std::to_string(channel_id) +
                                   " has no earlier Channel record");
        }
        const auto schema = schemas_.find(channel->second.schema_id);
        const MessageView view{channel->second, schema == schemas_.end() ? nullptr : &schema->second, sequence,
                               log_time, publish_time, r.Rest()};
        ++result.messages;
        fn(view);
        return;
      }
      default: return;  // MessageIndex, Attachment, Metadata and unknown records: not needed to replay
    }
  } catch (const wire::ShortRead& e) {
    Fail(offset, opcode, std::string(where) + e.what());
  }
}

std::string_view Reader::ChunkRecords(const Record& rec, std::uint64_t& start_time, std::uint64_t& end_time) {
  wire::ByteReader r(rec.content);
  try {
    start_time = r.U64("message_start_time");
    end_time = r.U64("message_end_time");
    const std::uint64_t uncompressed_size = r.U64("uncompressed_size");
    const std::uint32_t recorded_crc = r.U32("uncompressed_crc");
    const std::string compression = r.String("compression");
    const std::uint64_t records_n = r.U64("records");
    if (records_n != r.remaining()) {
      Fail(rec.offset, rec.opcode, "records field of " + std::to_string(records_n) + " bytes, the record holds " +
                                       std::to_string(r.remaining()));
    }
    if (uncompressed_size > params_.max_record_bytes) {
      Fail(rec.offset, rec.opcode, "uncompressed_size " + std::to_string(uncompressed_size) +
                                       " exceeds max_record_bytes");
    }
    const std::string_view records = Decompress(compression, r.Rest(), uncompressed_size, chunk_buffer_);
    const std::uint32_t crc = ComputeCrc32(records);
    if (recorded_crc != 0 && crc != recorded_crc) {
      Fail(rec.offset, rec.opcode, "uncompressed CRC " + Hex32(crc) + " != " + Hex32(recorded_crc) +
                                       " recorded (the chunk is corrupt)");
    }
    return records;
  } catch (const wire::ShortRead& e) {
    Fail(rec.offset, rec.opcode, e.what());
  } catch (const FormatError&) {
    throw;
  } catch (const std::runtime_error& e) {  // from Decompress
    Fail(rec.offset, rec.opcode, e.what());
  }
}

void Reader::ReadChunk(const Record& rec, const std::function<void(const MessageView&)>& fn, ScanResult& result) {
  std::uint64_t start_time = 0, end_time = 0;
  const std::string_view records = ChunkRecords(rec, start_time, end_time);
  ++result.chunks;
  auto is = [](std::uint8_t op, Opcode o) { return op == static_cast<std::uint8_t>(o); };
  std::size_t pos = 0;
  while (pos < records.size()) {
    const std::string where = "record at uncompressed byte " + std::to_string(pos) + ": ";
    if (records.size() - pos < kRecordPrefixBytes) Fail(rec.offset, rec.opcode, where + "prefix cut off");
    const auto op = static_cast<std::uint8_t>(records[pos]);
    const std::uint64_t length = Le64(reinterpret_cast<const unsigned char*>(records.data() + pos + 1));
    if (length > records.size() - pos - kRecordPrefixBytes) {
      Fail(rec.offset, rec.opcode, where + OpcodeName(op) + " runs past the chunk's end");
    }
    // Schema, Channel, Message; unknown opcodes (above the spec's) are skipped.
    const bool allowed = is(op, Opcode::kSchema) || is(op, Opcode::kChannel) || is(op, Opcode::kMessage) ||
                         op > static_cast<std::uint8_t>(Opcode::kDataEnd);
    if (!allowed) Fail(rec.offset, rec.opcode, where + OpcodeName(op) + " is not allowed inside a chunk");
    const std::string_view content(records.data() + pos + kRecordPrefixBytes, length);
    if (is(op, Opcode::kMessage) && content.size() >= kMessageFixedBytes) {
      const auto* fields = reinterpret_cast<const unsigned char*>(content.data());
      const std::uint64_t log_time = Le64(fields + kMessageLogTimeAt);
      if (log_time < start_time || log_time > end_time) {
        Fail(rec.offset, rec.opcode, where + "Message log_time " + std::to_string(log_time) +
                                         " outside the chunk's " + std::to_string(start_time) + ".." +
                                         std::to_string(end_time));
      }
    }
    Dispatch(rec.offset, op, content, where.c_str(), fn, result);
    pos += kRecordPrefixBytes + length;
  }
}

}  // namespace waco::mcap
