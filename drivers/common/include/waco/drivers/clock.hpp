#pragma once
// Time for the drivers: the robot clock every hal reading is stamped on, and the
// mapping of a device's own clock onto it (docs/hil_wire.md, "Clocks").
//
// RobotClock: CLOCK_MONOTONIC (std::chrono::steady_clock) in seconds since
// Start(); 0 before. Thread-safe: Start() once before the I/O threads run, Now()
// from any thread.
//
// ClockMapper: device time -> robot time for one device. A device time is given
// as it arrives (already wrapped, in seconds); the mapper unwraps it (a value
// more than half a period below the last one has wrapped; 0 = no wrap), then
// returns `t_device + offset`, where `offset` is the smallest
// `t_arrival - t_device` over a sliding window: the minimum rejects transport
// delays (a late packet does not pull the mapping), the window lets the offset
// follow a device clock that drifts against the host's. One I/O thread per mapper.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>

namespace waco::drivers {

class RobotClock {
 public:
  void Start() { t0_ns_.store(NowNs(), std::memory_order_release); }
  bool started() const { return t0_ns_.load(std::memory_order_acquire) != 0; }
  double Now() const {
    const std::int64_t t0 = t0_ns_.load(std::memory_order_acquire);
    return t0 == 0 ? 0.0 : 1e-9 * static_cast<double>(NowNs() - t0);
  }

 private:
  static std::int64_t NowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  std::atomic<std::int64_t> t0_ns_{0};
};

class ClockMapper {
 public:
  struct Params {
    double wrap_period_s = 0.0;   // 3600 for the VLP-16, 86400 for the MTi's SampleTimeFine; 0: no wrap
    double window_s = 2.0;        // of arrivals the offset's minimum is taken over
  };
  explicit ClockMapper(const Params& params) : params_(params) {}

  // Robot time of a sample stamped `t_device_wrapped_s` that arrived at `t_arrival_s`.
  double ToRobot(double t_device_wrapped_s, double t_arrival_s);
  // The unwrapped device time of the last sample, the wraps seen, the offset in use.
  double last_device_s() const { return last_unwrapped_s_; }
  std::uint64_t wraps() const { return wraps_; }
  double offset_s() const { return window_.empty() ? 0.0 : window_.front().offset; }

 private:
  struct Entry {
    double t_arrival, offset;
  };
  Params params_;
  bool have_last_ = false;
  double last_wrapped_s_ = 0.0, last_unwrapped_s_ = 0.0;
  std::uint64_t wraps_ = 0;
  std::deque<Entry> window_;   // monotone: offsets increase from front to back (a min-queue)
};

// What every driver counts (atomic: the I/O thread writes, anyone reads).
struct LinkCounters {
  std::atomic<std::uint64_t> bytes{0};         // received
  std::atomic<std::uint64_t> frames{0};        // well-formed frames / packets / lines decoded
  std::atomic<std::uint64_t> checksum_failures{0};
  std::atomic<std::uint64_t> malformed{0};     // wrong size, bad flags, garbage skipped while resynchronizing
  std::atomic<std::uint64_t> dropped{0};       // well-formed but refused (stale sequence, unexpected answer)
  std::atomic<std::uint64_t> gaps{0};          // missing frames seen from a sequence or packet counter
  std::atomic<std::uint64_t> sent{0};          // frames / commands sent
};

// A plain copy for reports.
struct LinkCountersSnapshot {
  std::uint64_t bytes = 0, frames = 0, checksum_failures = 0, malformed = 0, dropped = 0, gaps = 0, sent = 0;
};
LinkCountersSnapshot Snapshot(const LinkCounters& c);

}  // namespace waco::drivers
