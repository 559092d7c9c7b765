#include "waco/emulator/line_buffer.hpp"

namespace waco::emulator {
namespace {

constexpr char kCr = '\r';
constexpr char kLf = '\n';

}  // namespace

std::size_t LineBuffer::Feed(const std::uint8_t* data, std::size_t n, std::vector<std::string>& lines) {
  std::size_t overlong = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == kLf && ending_ == Ending::kCr) continue;
    if (c == kCr || c == kLf) {
      if (!discarding_ && !line_.empty()) lines.push_back(line_);
      discarding_ = false;
      line_.clear();
      continue;
    }
    if (discarding_) continue;
    if (line_.size() >= max_) {
      discarding_ = true;
      line_.clear();
      ++overlong;
      continue;
    }
    line_.push_back(c);
  }
  return overlong;
}

bool LineBuffer::IsPrintable(const std::string& line) {
  for (char c : line)
    if (c < 0x20 || c > 0x7E) return false;
  return true;
}

}  // namespace waco::emulator
