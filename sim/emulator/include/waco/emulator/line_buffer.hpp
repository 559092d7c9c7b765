#pragma once
// Request lines of the emulator's ASCII devices (the base's motor controller,
// the laser head; docs/hil_wire.md), assembled from the bytes the driver wrote.
// The emulator's own reading of the contract: it shares no code with drivers/.
//
// Feed() appends each complete, non-empty line (terminator removed) to `lines`,
// keeping a line cut across writes for the next Feed. A line that grows past
// `max_line_bytes` without a terminator is discarded up to the next terminator
// (and counted by the caller: Feed returns how many were).
//   kCrOrLf   a CR or an LF ends a line (CR LF: a line and an empty one); the laser head
//   kCr       a CR ends a line, an LF is ignored wherever it appears; the Roboteq
//
// Threads: one (the emulator loop's); not thread-safe.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace waco::emulator {

class LineBuffer {
 public:
  enum class Ending { kCrOrLf, kCr };

  LineBuffer(std::size_t max_line_bytes, Ending ending) : max_(max_line_bytes), ending_(ending) {}
  // The overlong lines discarded in data[0, n) (a line cut across Feeds counts
  // in the Feed that overflowed it).
  std::size_t Feed(const std::uint8_t* data, std::size_t n, std::vector<std::string>& lines);

  // True when every byte of `line` is printable ASCII (0x20..0x7E).
  static bool IsPrintable(const std::string& line);

 private:
  std::size_t max_;
  Ending ending_;
  std::string line_;
  bool discarding_ = false;   // inside an overlong line, until its end
};

}  // namespace waco::emulator
