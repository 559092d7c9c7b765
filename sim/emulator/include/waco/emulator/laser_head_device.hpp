#pragma once
// The laser head as the device emulator serves it: three Dimetix-style distance
// sensors, ids 0..2 (= lds_0..2), sharing one serial line (docs/hil_wire.md,
// "Laser head"). A pure state machine: no I/O, no clock.
//
// Protocol: a request line ends with CR LF (a lone CR or LF also ends it; empty
// lines are ignored). `sNg` asks sensor N for one measurement; `sNc` stops it
// (answer `gN?`, its pending request is cancelled); anything else addressed to
// sensor 0..2 is answered `gN@E203`. Lines for other ids (3..9) are ignored, as
// no device on the line answers them; lines that address no sensor, lines with
// non-printable bytes and lines longer than kMaxLineBytes are counted and
// ignored. Answers end with CR LF.
//
// Measurements, and who does what: a request does not answer by itself. The
// emulator loop calls TakeRequests() after OnBytes, triggers one simulated
// measurement of the head for the returned sensors, and calls Bind() with the
// trigger id it got; when the simulated reading (after the head's latency)
// comes out of the simulator, the loop passes it to OnReading(), which answers
// every sensor bound to that trigger id: `gNg+dddddddd` (0.1 mm, 8 digits,
// rounded to nearest) or `gN@E255` (no return, or a range that is negative or
// does not fit 8 digits). A sensor asked again before its answer went out answers once, from
// the newest request (the older one is superseded).
//
// Threads: one (the emulator loop's); not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "waco/emulator/line_buffer.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::emulator {

class LaserHeadDevice {
 public:
  static constexpr std::size_t kMaxLineBytes = 32;   // no valid request is longer
  static constexpr double kUnitsPerM = 1e4;          // answers in 0.1 mm
  static constexpr std::uint32_t kMaxDistanceUnits = 99999999;   // 8 digits
  static constexpr int kErrorNoReturn = 255;
  static constexpr int kErrorInvalidCommand = 203;

  LaserHeadDevice() = default;

  // Bytes from the driver; the answers to stop and invalid commands are appended
  // to `out` at once. Any bytes are accepted; never throws.
  void OnBytes(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out);

  // Sensors (ids 0..2, ascending) asked to measure since the last call; each is
  // then waiting for Bind().
  std::vector<int> TakeRequests();
  // The simulated measurement triggered for `sensors` has id `sim_trigger_id`;
  // sensors no longer waiting for a Bind (cancelled, asked again) are skipped.
  void Bind(const std::vector<int>& sensors, std::uint32_t sim_trigger_id);

  // A simulated reading arrived: answers each sensor bound to r.trigger_id
  // (ascending id), appended to `out`; range_m[i] nullopt = no return.
  void OnReading(const hal::LaserDistanceReading& r, std::vector<std::uint8_t>& out);

  // The answer line (with CR LF) for sensor `id` and a range (nullopt = no
  // return): pure, exposed for tests and the loop's diagnostics.
  static std::string FormatAnswer(int id, const std::optional<double>& range_m);
  // The distance in 0.1 mm (rounded to nearest), nullopt when the answer is
  // E255: no return, not finite, negative, or more than 8 digits.
  static std::optional<std::uint32_t> DistanceUnits(const std::optional<double>& range_m);

  struct Counters {
    std::uint64_t lines = 0;         // complete, non-empty lines
    std::uint64_t requests = 0;      // sNg for sensors 0..2
    std::uint64_t superseded = 0;    // requests replaced by a newer one before answering
    std::uint64_t cancels = 0;       // sNc for sensors 0..2
    std::uint64_t invalid = 0;       // answered gN@E203
    std::uint64_t other_ids = 0;     // addressed to ids without a sensor (ignored)
    std::uint64_t garbage = 0;       // overlong, non-printable, or addressed to no sensor
    std::uint64_t answers = 0;       // measurement answers sent (distances and errors)
    std::uint64_t no_returns = 0;    // of which gN@E255
  };
  const Counters& counters() const { return counters_; }

 private:
  enum class State : std::uint8_t { kIdle, kRequested, kTaken, kBound };
  struct Sensor {
    State state = State::kIdle;
    std::uint32_t trigger_id = 0;
  };
  void TakeLine(const std::string& line, std::vector<std::uint8_t>& out);

  std::array<Sensor, hal::kNumLaserSensors> sensors_{};
  LineBuffer lines_{kMaxLineBytes, LineBuffer::Ending::kCrOrLf};
  Counters counters_;
};

}  // namespace waco::emulator
