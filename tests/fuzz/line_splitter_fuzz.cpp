// Fuzz target: the drivers' line splitter (drivers::LineSplitter), both endings.
// Input: byte 0 picks the maximum line length (1..64) and byte 1 the read size
// (1..32 bytes per Feed); the rest is the serial byte stream. Checked, for each
// ending: the lines do not depend on how the stream was cut into reads (one
// Feed of everything against reads of the picked size), no line is empty or
// holds a terminator, and none is longer than the maximum (header contract).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "waco/drivers/line_splitter.hpp"

namespace {

using waco::drivers::LineSplitter;

constexpr std::size_t kMaxLengthChoices = 64;
constexpr std::size_t kReadSizeChoices = 32;

[[noreturn]] void Fail(const char* what, const std::string& line) {
  std::fprintf(stderr, "fuzz: line splitter: %s (line of %zu bytes)\n", what, line.size());
  std::abort();
}

void CheckEnding(LineSplitter::Ending ending, std::size_t max_length, std::size_t read_size, const char* stream,
                 std::size_t n) {
  LineSplitter whole(max_length, ending), pieces(max_length, ending);
  std::vector<std::string> lines_whole, lines_pieces;
  whole.Feed(stream, n, lines_whole);
  for (std::size_t i = 0; i < n; i += read_size)
    pieces.Feed(stream + i, std::min(read_size, n - i), lines_pieces);
  if (lines_whole != lines_pieces || whole.overflows() != pieces.overflows() || whole.buffered() != pieces.buffered())
    Fail("the lines depend on the read boundaries", {});
  for (const std::string& line : lines_whole) {
    if (line.empty()) Fail("an empty line was delivered", line);
    if (line.size() > max_length) Fail("a line longer than the maximum was delivered", line);
    if (line.find('\n') != std::string::npos) Fail("a line holds an LF", line);
    if (ending == LineSplitter::Ending::kCr && line.find('\r') != std::string::npos) Fail("a line holds a CR", line);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  if (n < 2) return 0;
  const std::size_t max_length = 1 + data[0] % kMaxLengthChoices;
  const std::size_t read_size = 1 + data[1] % kReadSizeChoices;
  const char* stream = reinterpret_cast<const char*>(data + 2);
  CheckEnding(LineSplitter::Ending::kCr, max_length, read_size, stream, n - 2);
  CheckEnding(LineSplitter::Ending::kCrLf, max_length, read_size, stream, n - 2);
  return 0;
}
