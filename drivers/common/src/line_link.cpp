#include "waco/drivers/line_link.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace waco::drivers {

namespace {

constexpr double kFlushReadS = 0.01;   // Open: stale bytes on the line are read for this long
constexpr int kMaxFlushReads = 100;    // ... at most this many times

}  // namespace

LineLink::LineLink(const RobotClock& clock, LinkCounters& counters, const LineSplitter& splitter,
                   std::size_t read_chunk)
    : clock_(clock), counters_(counters), splitter_(splitter), buf_(read_chunk) {}

void LineLink::Open(const std::string& path, int baud) {
  stream_ = common::OpenSerial(path, baud);   // throws naming the path
  for (int i = 0; i < kMaxFlushReads; ++i)
    if (stream_.Read(buf_.data(), buf_.size(), kFlushReadS) <= 0) break;
  splitter_.Clear();
  lines_.clear();
  error_.clear();
}

bool LineLink::ReadSome(double timeout_s) {
  const long n = stream_.Read(buf_.data(), buf_.size(), timeout_s);
  if (n < 0) {
    error_ = stream_.error();
    return false;
  }
  if (n == 0) return true;
  counters_.bytes += static_cast<std::uint64_t>(n);
  const double t = clock_.Now();
  const std::uint64_t overflows = splitter_.overflows();
  std::vector<std::string> lines;
  splitter_.Feed(buf_.data(), static_cast<std::size_t>(n), lines);
  counters_.malformed += splitter_.overflows() - overflows;
  for (auto& l : lines) lines_.push_back({std::move(l), t});
  return true;
}

bool LineLink::Write(const std::string& bytes) {
  if (stream_.WriteAll(bytes.data(), bytes.size())) return true;
  error_ = stream_.error();
  return false;
}

}  // namespace waco::drivers
