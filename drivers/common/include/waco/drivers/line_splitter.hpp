#pragma once
// Splits the byte stream of an ASCII serial protocol into lines (docs/hil_wire.md:
// the base's controller ends lines with CR, the laser head with CR LF).
//
// Feed() appends every complete line, without its terminator, to `lines`; a
// line cut across reads is kept for the next Feed; empty lines are ignored. A
// line longer than the maximum is garbage: it is discarded, counted in
// overflows(), and everything up to the next terminator is skipped (resync).
//
// The two line endings the drivers need:
//   kCr     lines end at CR; an LF is dropped wherever it appears (Roboteq).
//           A line holds at most `max_line_length` bytes.
//   kCrLf   lines end at LF; a CR just before the LF is dropped (a line without
//           it is taken too; a CR anywhere else stays in the line). A line holds
//           at most `max_line_length` bytes plus that CR (Dimetix laser head).
//
// Threads: one splitter belongs to one thread (the driver's I/O thread).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace waco::drivers {

class LineSplitter {
 public:
  enum class Ending { kCr, kCrLf };

  LineSplitter(std::size_t max_line_length, Ending ending);
  // Appends the complete lines in data[0, n) (terminators removed) to `lines`.
  void Feed(const char* data, std::size_t n, std::vector<std::string>& lines);
  // Overlong lines discarded since construction (Clear does not reset it).
  std::uint64_t overflows() const { return overflows_; }
  // Bytes of the cut line kept for the next Feed.
  std::size_t buffered() const { return partial_.size(); }
  // Forgets the cut line and an overlong line being skipped.
  void Clear();

 private:
  void EndLine(std::vector<std::string>& lines);

  std::size_t max_buffered_;   // bytes of a line kept before it is overlong
  Ending ending_;
  std::string partial_;
  bool skipping_ = false;
  std::uint64_t overflows_ = 0;
};

}  // namespace waco::drivers
