#include "waco/mcap/records.hpp"

#include <isa-l/crc.h>

#include <cstdio>
#include <stdexcept>

namespace waco::mcap {

void Crc32::Update(const void* data, std::size_t n) {
  // ISA-L picks the fastest kernel the CPU has (carry-less multiply folding on
  // x86-64: several GB/s, against about 1.5 for a sliced table). It takes and
  // returns the finished value, as zlib's crc32 does.
  value_ = crc32_gzip_refl(value_, static_cast<const unsigned char*>(data), n);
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
