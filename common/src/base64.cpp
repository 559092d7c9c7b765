#include "waco/common/base64.hpp"

#include <array>
#include <cstdint>
#include <cstring>

namespace waco::common {

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
constexpr int kBitsPerChar = 6;
constexpr unsigned kCharMask = 63;
constexpr unsigned kPairs = 1u << (2 * kBitsPerChar);   // two output characters per 12 input bits
constexpr std::uint8_t kNotBase64 = 0xff;

// Two characters per 12-bit value: one lookup writes two, halving the work
// on LiDAR sweeps (half a megabyte each).
struct PairTable {
  std::array<std::uint16_t, kPairs> pairs{};   // the two characters as they lie in memory
  PairTable() {
    for (unsigned v = 0; v < kPairs; ++v) {
      const char two[2] = {kAlphabet[v >> kBitsPerChar], kAlphabet[v & kCharMask]};
      std::memcpy(&pairs[v], two, sizeof(two));
    }
  }
};

struct DecodeTable {
  std::array<std::uint8_t, 256> value{};
  DecodeTable() {
    value.fill(kNotBase64);
    for (unsigned i = 0; i < 64; ++i) value[static_cast<unsigned char>(kAlphabet[i])] = static_cast<std::uint8_t>(i);
  }
};
}  // namespace

void AppendBase64(std::string_view in, std::string& out) {
  static const PairTable table;
  const std::size_t start = out.size();
  out.resize(start + (in.size() + 2) / 3 * 4);
  char* o = out.data() + start;
  const auto* p = reinterpret_cast<const unsigned char*>(in.data());
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3, o += 4) {
    const unsigned n = unsigned(p[i]) << 16 | unsigned(p[i + 1]) << 8 | unsigned(p[i + 2]);
    const std::uint16_t two[2] = {table.pairs[n >> 12], table.pairs[n & (kPairs - 1)]};
    std::memcpy(o, two, sizeof(two));
  }
  const std::size_t rest = in.size() - i;
  if (rest == 0) return;
  const unsigned n = unsigned(p[i]) << 16 | (rest == 2 ? unsigned(p[i + 1]) << 8 : 0u);
  o[0] = kAlphabet[n >> 18 & kCharMask];
  o[1] = kAlphabet[n >> 12 & kCharMask];
  o[2] = rest == 2 ? kAlphabet[n >> 6 & kCharMask] : '=';
  o[3] = '=';
}

std::string Base64(std::string_view bytes) {
  std::string out;
  AppendBase64(bytes, out);
  return out;
}

std::optional<std::string> DecodeBase64(std::string_view text, std::size_t* bad_at) {
  static const DecodeTable table;
  const auto fail = [&](std::size_t at) -> std::optional<std::string> {
    if (bad_at) *bad_at = at;
    return std::nullopt;
  };
  if (text.size() % 4 != 0) return fail(text.size());
  std::size_t pad = 0;
  if (!text.empty() && text.back() == '=') pad = text[text.size() - 2] == '=' ? 2 : 1;
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    unsigned n = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const std::size_t at = i + k;
      const bool padding = last && k >= 4 - pad;
      const std::uint8_t v = table.value[static_cast<unsigned char>(text[at])];
      if (padding ? text[at] != '=' : v == kNotBase64) return fail(at);
      n = n << kBitsPerChar | (padding ? 0u : v);
    }
    out.push_back(static_cast<char>(n >> 16));
    if (!(last && pad == 2)) out.push_back(static_cast<char>(n >> 8 & 0xff));
    if (!(last && pad >= 1)) out.push_back(static_cast<char>(n & 0xff));
  }
  return out;
}

}  // namespace waco::common
