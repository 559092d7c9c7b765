#pragma once
// The serial line of a driver that speaks an ASCII protocol (the base's motor
// controller, the laser head; docs/hil_wire.md): the stream, the lines received
// on it, each stamped with its arrival on the robot clock, and why it failed.
//
// Open() opens the serial device (or the emulator's pseudo-terminal) and reads
// and drops what the line still holds: answers to an earlier session are not
// this one's. ReadSome() reads once (at most `read_chunk` bytes), splits the
// bytes into lines and queues the complete ones, stamped with the robot time
// right after that read; received bytes count in LinkCounters::bytes, overlong
// (discarded) lines in LinkCounters::malformed. What the lines mean, and the
// other counters, are the driver's.
//
// Threads: one at a time (Open before the driver's I/O thread runs, Close after
// it is joined). `clock` and `counters` must outlive the link.

#include <cstddef>
#include <deque>
#include <string>
#include <vector>

#include "waco/common/posix_io.hpp"
#include "waco/drivers/clock.hpp"
#include "waco/drivers/line_splitter.hpp"

namespace waco::drivers {

class LineLink {
 public:
  struct Line {
    std::string text;      // without its terminator
    double t_arrival_s;    // robot time of the read that completed it
  };

  LineLink(const RobotClock& clock, LinkCounters& counters, const LineSplitter& splitter, std::size_t read_chunk);

  // Opens `path` at `baud` (std::runtime_error naming the path), drops the bytes
  // the line still holds (reads of 0.01 s, at most 100), forgets any cut or
  // queued line and the last error.
  void Open(const std::string& path, int baud);
  void Close() { stream_.Close(); }

  // One read, waiting at most `timeout_s` (0: only what has arrived). False
  // when the line is gone (error() says why).
  bool ReadSome(double timeout_s);
  // Writes all of `bytes` (not counted); false when the line is gone (error()).
  bool Write(const std::string& bytes);

  // The complete lines received and not yet taken, oldest first.
  std::deque<Line>& lines() { return lines_; }
  // Why the last ReadSome or Write failed; "" since Open until one does.
  const std::string& error() const { return error_; }

 private:
  const RobotClock& clock_;
  LinkCounters& counters_;
  common::Stream stream_;
  LineSplitter splitter_;
  std::vector<char> buf_;   // one read's bytes (read_chunk)
  std::deque<Line> lines_;
  std::string error_;
};

}  // namespace waco::drivers
