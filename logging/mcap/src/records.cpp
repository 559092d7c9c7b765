#include "waco/mcap/records.hpp"

#include <cstdio>
#include <stdexcept>

namespace waco::mcap {
namespace {

constexpr std::uint32_t kReflectedPolynomial = 0xEDB88320u;
constexpr int kBitsPerByte = 8;
constexpr std::size_t kTableSize = 256;
constexpr std::size_t kSlices = 16;  // bytes per step of the sliced loop (16 KiB of tables)

// Slicing-by-16 tables: t[0] is the classic byte-at-a-time table, t[k][b] the
// CRC register after byte b followed by k zero bytes; one step folds 16 bytes.
struct CrcTables {
  std::uint32_t t[kSlices][kTableSize];
  CrcTables() {
    for (std::uint32_t b = 0; b < kTableSize; ++b) {
      std::uint32_t c = b;
      for (int k = 0; k < kBitsPerByte; ++k) c = (c & 1u) ? (c >> 1) ^ kReflectedPolynomial : c >> 1;
      t[0][b] = c;
    }
    for (std::size_t b = 0; b < kTableSize; ++b) {
      for (std::size_t k = 1; k < kSlices; ++k) t[k][b] = (t[k - 1][b] >> kBitsPerByte) ^ t[0][t[k - 1][b] & 0xFFu];
    }
  }
};

const CrcTables& Tables() {
  static const CrcTables tables;
  return tables;
}

// The table lookups for one little-endian 32-bit word that is `ahead` words
// (of four) before the end of a 16-byte step.
inline std::uint32_t Fold(const std::uint32_t (&t)[kSlices][kTableSize], std::uint32_t w, std::size_t ahead) {
  const std::size_t k = 4 * ahead;
  return t[k + 3][w & 0xFFu] ^ t[k + 2][(w >> 8) & 0xFFu] ^ t[k + 1][(w >> 16) & 0xFFu] ^ t[k][w >> 24];
}

}  // namespace

void Crc32::Update(const void* data, std::size_t n) {
  const auto& t = Tables().t;
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint32_t c = state_;
  while (n >= kSlices) {
    std::uint32_t w[4];
    for (int k = 0; k < 4; ++k) {
      w[k] = static_cast<std::uint32_t>(p[4 * k]) | static_cast<std::uint32_t>(p[4 * k + 1]) << 8 |
             static_cast<std::uint32_t>(p[4 * k + 2]) << 16 | static_cast<std::uint32_t>(p[4 * k + 3]) << 24;
    }
    w[0] ^= c;  // the register enters with the first four bytes
    c = Fold(t, w[0], 3) ^ Fold(t, w[1], 2) ^ Fold(t, w[2], 1) ^ Fold(t, w[3], 0);
    p += kSlices;
    n -= kSlices;
  }
  while (n-- > 0) c = (c >> kBitsPerByte) ^ t[0][(c ^ *p++) & 0xFFu];
  state_ = c;
}

std::uint32_t ComputeCrc32(std::string_view bytes) {
  Crc32 crc;
  crc.Update(bytes);
  return crc.Value();
}

std::string OpcodeName(std::uint8_t opcode) {
  static const char* const kNames[] = {"",          "Header",      "Footer",          "Schema",
                                       "Channel",   "Message",     "Chunk",           "MessageIndex",
                                       "ChunkIndex", "Attachment", "AttachmentIndex", "Statistics",
                                       "Metadata",  "MetadataIndex", "SummaryOffset", "DataEnd"};
  if (opcode >= 1 && opcode <= static_cast<std::uint8_t>(Opcode::kDataEnd)) return kNames[opcode];
  char text[16];
  std::snprintf(text, sizeof text, "opcode 0x%02X", opcode);
  return text;
}

std::string_view CompressionName(Compression c) {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    case Compression::kNone: return "";
  }
  throw std::invalid_argument("mcap::CompressionName: unknown enum value " + std::to_string(static_cast<int>(c)));
}

Compression ParseCompression(std::string_view name) {
  for (Compression c : {Compression::kZstd, Compression::kLz4, Compression::kNone}) {
    if (name == CompressionName(c)) return c;
  }
  throw std::invalid_argument("mcap: unknown chunk compression '" + std::string(name) +
                              "' (known: 'zstd', 'lz4', '' for none)");
}

}  // namespace waco::mcap
