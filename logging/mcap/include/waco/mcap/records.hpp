#pragma once
// The MCAP format's constants (mcap.dev/spec, major version 0): the magic, the
// record opcodes, the compression names, and the CRC-32 every checksum in the
// file uses. Shared by the writer, the reader and the tests of both.
//
// Byte order: every integer in a file is little-endian. A record is
// <opcode: uint8><content length: uint64><content>.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace waco::mcap {

// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n': at the start and at the end of a file.
inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
// Opcode byte + uint64 content length.
inline constexpr std::size_t kRecordPrefixBytes = 9;
// The Footer's content: summary_start, summary_offset_start (uint64), summary_crc (uint32).
inline constexpr std::size_t kFooterContentBytes = 20;

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
// "Header", "Chunk", ...; "opcode 0xNN" for others (errors name the record).
std::string OpcodeName(std::uint8_t opcode);

// The Statistics record (summary section): times are log times in ns.
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;  // channel id -> messages
};

// A Chunk Index record (summary section): where a chunk and its message indexes are.
struct ChunkIndex {
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::uint64_t chunk_start_offset = 0, chunk_length = 0;  // from the file's start; the whole record
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel id -> file offset
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

// Chunk compression. Names in the file: "zstd", "lz4" (the LZ4 frame format), "".
enum class Compression { kZstd, kLz4, kNone };
std::string_view CompressionName(Compression c);
// Throws std::invalid_argument naming the text and the known names.
Compression ParseCompression(std::string_view name);

// CRC-32 as MCAP uses it (IEEE 802.3: polynomial 0x04C11DB7 reflected, i.e.
// 0xEDB88320; initial value and final xor 0xFFFFFFFF; zlib's crc32). A value of
// 0 in a file means "not computed". Check value: Crc32("123456789") = 0xCBF43926.
class Crc32 {
 public:
  void Update(const void* data, std::size_t n);
  void Update(std::string_view bytes) { Update(bytes.data(), bytes.size()); }
  std::uint32_t Value() const { return value_; }

 private:
  std::uint32_t value_ = 0;   // the CRC of the bytes so far (0: none)
};
std::uint32_t ComputeCrc32(std::string_view bytes);

}  // namespace waco::mcap
