#include "waco/drivers/line_splitter.hpp"

namespace waco::drivers {

namespace {

constexpr char kCr = '\r';
constexpr char kLf = '\n';

}  // namespace

LineSplitter::LineSplitter(std::size_t max_line_length, Ending ending)
    : max_buffered_(ending == Ending::kCrLf ? max_line_length + 1 : max_line_length),   // + 1: the CR before the LF
      ending_(ending) {}

void LineSplitter::Feed(const char* data, std::size_t n, std::vector<std::string>& lines) {
  const char terminator = ending_ == Ending::kCr ? kCr : kLf;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = data[i];
    if (c == terminator) {
      EndLine(lines);
      continue;
    }
    if (ending_ == Ending::kCr && c == kLf) continue;
    if (skipping_) continue;
    if (partial_.size() >= max_buffered_) {
      ++overflows_;
      partial_.clear();
      skipping_ = true;
      continue;
    }
    partial_.push_back(c);
  }
}

void LineSplitter::EndLine(std::vector<std::string>& lines) {
  if (ending_ == Ending::kCrLf && !partial_.empty()) {
    if (partial_.back() == kCr) {
      partial_.pop_back();
    } else if (partial_.size() == max_buffered_) {   // the byte kept for the CR is not one: one byte too long
      ++overflows_;
      skipping_ = true;
    }
  }
  if (!skipping_ && !partial_.empty()) lines.push_back(partial_);
  partial_.clear();
  skipping_ = false;
}

void LineSplitter::Clear() {
  partial_.clear();
  skipping_ = false;
}

}  // namespace waco::drivers
