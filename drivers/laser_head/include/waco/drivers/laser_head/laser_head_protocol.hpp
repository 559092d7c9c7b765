#pragma once
// The laser head's ASCII protocol (Dimetix-style; docs/hil_wire.md, "Laser
// head"): pure functions, bytes in and typed values out, no I/O.
//
// Three sensors share one serial line, addressed by a one-digit device id
// (0, 1, 2 = lds_0..2). Every request and answer line ends with CR LF.
//   request `sNg`  single measurement -> `gNg+dddddddd` (8 digits, 0.1 mm) or `gN@Ezzz`
//   request `sNc`  stop / clear       -> `gN?`
//
// Thread-safety: the free functions are pure; a LineSplitter belongs to one thread.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "waco/drivers/line_splitter.hpp"

namespace waco::drivers::laser_head {

inline constexpr std::string_view kLineEnd = "\r\n";
inline constexpr int kMaxDeviceId = 9;               // one digit on the wire
inline constexpr int kDistanceDigits = 8;            // gNg+dddddddd
inline constexpr double kDistanceUnitM = 1e-4;       // 0.1 mm
inline constexpr int kErrorDigits = 3;               // gN@Ezzz
inline constexpr std::size_t kMaxLineLength = 64;    // longer lines are garbage

// Error codes of `gN@Ezzz`.
inline constexpr int kErrorNoReturn = 255;           // no return / signal too weak
inline constexpr int kErrorSignalTooStrong = 256;
inline constexpr int kErrorTemperature = 252;        // out of temperature range
inline constexpr int kErrorInvalidCommand = 203;

// "no return", "signal too strong", ... ("error zzz" for codes not listed above).
std::string ErrorName(int code);
// True for the codes that are a measurement's outcome (no return, too strong),
// false for those that say the sensor or the request is wrong.
bool IsMeasurementOutcome(int code);

std::string FormatMeasure(int device_id);   // "sNg\r\n"
std::string FormatStop(int device_id);      // "sNc\r\n"

struct Answer {
  enum class Kind {
    kMalformed,   // not an answer (garbage, a cut line, a device id that is not a digit)
    kDistance,    // gNg+dddddddd
    kError,       // gN@Ezzz
    kStopped,     // gN?
  };
  Kind kind = Kind::kMalformed;
  int device_id = -1;
  double distance_m = 0.0;   // kDistance
  int error_code = 0;        // kError
};

// Parses one answer line without its CR LF.
Answer ParseAnswer(std::string_view line);

// The driver's line splitter (waco/drivers/line_splitter.hpp): lines end at LF
// and the CR before it is dropped (a line without its CR is taken too); empty
// lines are ignored; a line longer than `max_line_length` (without the CR) is
// counted and skipped up to the next LF.
class LineSplitter : public drivers::LineSplitter {
 public:
  explicit LineSplitter(std::size_t max_line_length = kMaxLineLength)
      : drivers::LineSplitter(max_line_length, Ending::kCrLf) {}
};

}  // namespace waco::drivers::laser_head
