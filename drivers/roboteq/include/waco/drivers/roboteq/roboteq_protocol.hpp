#pragma once
// The base motor controller's ASCII protocol (Roboteq-style), as docs/hil_wire.md
// ("Base") fixes it: pure functions, bytes in and typed values out, no I/O.
//
// Commands end with CR; answers end with CR. Waco's wiring: motor channel 1
// drives the left pair (front_left, rear_left), channel 2 the right pair; encoder
// inputs 1..4 are front_left, front_right, rear_left, rear_right (the hal's wheel
// order), counted positive when the wheel drives the robot forward.
//
// While echo is on (the controller's state at power-on) every command line is
// echoed back before its answer; ParseAnswer recognizes such lines (they start
// with a command prefix) as kEcho so that a caller can skip them.
//
// Thread-safety: the free functions are pure; a LineSplitter belongs to one thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "waco/drivers/line_splitter.hpp"

namespace waco::drivers::roboteq {

inline constexpr char kLineEnd = '\r';                  // ends every command and answer
inline constexpr int kMotorCommandLimit = 1000;         // `!G ch v`: v in -1000..1000 = full speed
inline constexpr int kLeftChannel = 1;                  // front_left + rear_left
inline constexpr int kRightChannel = 2;                 // front_right + rear_right
inline constexpr int kNumEncoderInputs = 4;             // `?C` answers C=a:b:c:d
inline constexpr std::size_t kMaxLineLength = 256;      // longer lines are garbage
inline constexpr double kMaxWatchdogS = 65.0;           // ^RWD takes 0..65000 ms

// Fault flags of `?FF` (bit numbers).
enum FaultBit : int {
  kOverheat = 0,
  kOvervoltage = 1,
  kUndervoltage = 2,
  kShortCircuit = 3,
  kEmergencyStop = 4,
  kMotorSensorFault = 5,
  kMosfetFailure = 6,
  kDefaultConfiguration = 7,
};
inline constexpr int kNumFaultBits = 8;

// --- commands (each returned line ends with CR) ---

// The motor command value for a wheel speed: round(1000 * w / max_wheel_speed),
// clamped to +-1000; 0 for a non-finite w. `max_wheel_speed_radps` must be > 0.
int MotorCommandValue(double velocity_radps, double max_wheel_speed_radps);
std::string FormatMotorCommand(int channel, int value);     // "!G 1 500\r"
std::string FormatEncoderQuery();                           // "?C\r" (all four inputs)
std::string FormatFaultQuery();                             // "?FF\r"
std::string FormatEchoOff();                                // "^ECHOF 1\r"
std::string FormatWatchdog(double watchdog_s);              // "^RWD 200\r" (ms, rounded; 0 = off)

// --- answers ---

struct Answer {
  enum class Kind {
    kMalformed,   // not an answer this driver knows (garbage, a cut line)
    kEcho,        // a command line echoed back (starts with ! ? ^ ~ %)
    kAck,         // "+"
    kNack,        // "-"
    kEncoders,    // "C=a:b:c:d" (count 4) or "C=x" (count 1)
    kSpeeds,      // "S=l:r" (count 2) or "S=x" (count 1), RPM
    kFaults,      // "FF=f", f 0..255
    kFirmware,    // "FID=..."
  };
  Kind kind = Kind::kMalformed;
  std::array<std::int64_t, kNumEncoderInputs> values{};   // kEncoders / kSpeeds, the first `count`
  int count = 0;
  std::uint8_t fault_flags = 0;                           // kFaults
  std::string text;                                       // kFirmware: what follows "FID="
};

// Parses one answer line without its CR (surrounding spaces are ignored).
Answer ParseAnswer(std::string_view line);

// "overheat, short circuit" for the set bits of a `?FF` answer ("" for 0).
std::string FaultNames(std::uint8_t flags);

// The driver's line splitter (waco/drivers/line_splitter.hpp): lines end at CR,
// LF bytes and empty lines are ignored, a line longer than `max_line_length` is
// counted and skipped up to the next CR.
class LineSplitter : public drivers::LineSplitter {
 public:
  explicit LineSplitter(std::size_t max_line_length = kMaxLineLength)
      : drivers::LineSplitter(max_line_length, Ending::kCr) {}
};

}  // namespace waco::drivers::roboteq
