#include "compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <memory>
#include <stdexcept>

namespace waco::mcap {
namespace {

// LZ4 expands at most 255-fold (a match's length costs at least one byte per
// 255 bytes it repeats); the slack covers a frame's header and a short tail.
constexpr std::uint64_t kLz4MaxExpansion = 255;
constexpr std::uint64_t kLz4SlackBytes = 64 * 1024;

void CompressLz4(std::string_view in, std::string& out) {
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = in.size();
  const std::size_t bound = LZ4F_compressFrameBound(in.size(), &prefs);
  out.resize(bound);
  const std::size_t n = LZ4F_compressFrame(out.data(), bound, in.data(), in.size(), &prefs);
  if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
  out.resize(n);
}

void DecompressLz4(std::string_view in, std::uint64_t uncompressed_size, std::string& out) {
  if (uncompressed_size > in.size() * kLz4MaxExpansion + kLz4SlackBytes) {
    throw std::runtime_error("uncompressed_size " + std::to_string(uncompressed_size) + " is more than " +
                             std::to_string(in.size()) + " lz4 bytes can hold");
  }
  LZ4F_dctx* raw = nullptr;
  const std::size_t made = LZ4F_createDecompressionContext(&raw, LZ4F_VERSION);
  if (LZ4F_isError(made)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(made));
  std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> dctx(raw, &LZ4F_freeDecompressionContext);
  out.resize(uncompressed_size);
  std::size_t in_pos = 0, out_pos = 0;
  for (;;) {
    std::size_t in_n = in.size() - in_pos, out_n = out.size() - out_pos;
    const std::size_t hint = LZ4F_decompress(dctx.get(), out.data() + out_pos, &out_n, in.data() + in_pos, &in_n,
                                             nullptr);
    if (LZ4F_isError(hint)) throw std::runtime_error(std::string("lz4 data is corrupt: ") + LZ4F_getErrorName(hint));
    in_pos += in_n;
    out_pos += out_n;
    if (hint == 0) break;  // the frame is complete
    if (in_n == 0 && out_n == 0) {
      throw std::runtime_error(out_pos == out.size()
                                   ? "lz4 data decompresses to more than the chunk's uncompressed_size " +
                                         std::to_string(uncompressed_size)
                                   : "lz4 data ends before its frame does");
    }
  }
  if (in_pos != in.size()) throw std::runtime_error("lz4 data has bytes after its frame");
  if (out_pos != out.size()) {
    throw std::runtime_error("lz4 data decompresses to " + std::to_string(out_pos) +
                             " bytes, the chunk's uncompressed_size is " + std::to_string(uncompressed_size));
  }
}

void DecompressZstd(std::string_view in, std::uint64_t uncompressed_size, std::string& out) {
  // Checked before allocating: a corrupt size field must not take the memory.
  const unsigned long long declared = ZSTD_getFrameContentSize(in.data(), in.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw std::runtime_error("zstd data is corrupt: no zstd frame header");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != uncompressed_size) {
    throw std::runtime_error("the zstd frame holds " + std::to_string(declared) +
                             " bytes, the chunk's uncompressed_size is " + std::to_string(uncompressed_size));
  }
  out.resize(uncompressed_size);
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd data is corrupt: ") + ZSTD_getErrorName(n));
  if (n != uncompressed_size) {
    throw std::runtime_error("zstd data decompresses to " + std::to_string(n) +
                             " bytes, the chunk's uncompressed_size is " + std::to_string(uncompressed_size));
  }
}

}  // namespace

Compressor::Compressor(Compression compression, int zstd_level) : compression_(compression), zstd_level_(zstd_level) {
  if (compression_ == Compression::kZstd) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) throw std::runtime_error("zstd: cannot create a compression context (out of memory)");
  }
}

Compressor::~Compressor() { ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_)); }

std::string_view Compressor::Compress(std::string_view in) {
  switch (compression_) {
    case Compression::kNone: return in;
    case Compression::kLz4: CompressLz4(in, out_); return out_;
    case Compression::kZstd: {
      out_.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), out_.data(), out_.size(), in.data(),
                                              in.size(), zstd_level_);
      if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      out_.resize(n);
      return out_;
    }
  }
  throw std::logic_error("mcap::Compressor: unknown compression");
}

std::string_view Decompress(std::string_view compression, std::string_view in, std::uint64_t uncompressed_size,
                            std::string& buffer) {
  if (compression.empty()) {
    if (in.size() != uncompressed_size) {
      throw std::runtime_error("uncompressed records are " + std::to_string(in.size()) +
                               " bytes, the chunk's uncompressed_size is " + std::to_string(uncompressed_size));
    }
    return in;
  }
  if (compression == "zstd") {
    DecompressZstd(in, uncompressed_size, buffer);
  } else if (compression == "lz4") {
    DecompressLz4(in, uncompressed_size, buffer);
  } else {
    throw std::runtime_error("unsupported chunk compression '" + std::string(compression) + "' (zstd, lz4 or none)");
  }
  return buffer;
}

}  // namespace waco::mcap
