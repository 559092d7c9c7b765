#pragma once
// Chunk compression for MCAP: zstd (one frame per chunk), lz4 (the LZ4 frame
// format, as MCAP's "lz4" is), or none. Private to waco_mcap.
// Threads: a Compressor is used by one thread (the writer's I/O thread).
#include <cstdint>
#include <string>
#include <string_view>

#include "waco/mcap/records.hpp"

namespace waco::mcap {

class Compressor {
 public:
  Compressor(Compression compression, int zstd_level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  // The compressed bytes, valid until the next call; throws std::runtime_error.
  std::string_view Compress(std::string_view in);

 private:
  Compression compression_;
  int zstd_level_;
  void* zstd_ = nullptr;  // ZSTD_CCtx, reused between chunks
  std::string out_;
};

// Decompresses a chunk's records to exactly `uncompressed_size` bytes into
// `buffer` (reused between chunks) and returns them; uncompressed records are
// returned as they are, without a copy. Throws std::runtime_error saying what is
// wrong (unknown compression, corrupt data, a size other than the chunk's).
std::string_view Decompress(std::string_view compression, std::string_view in, std::uint64_t uncompressed_size,
                            std::string& buffer);

}  // namespace waco::mcap
