#include "waco/drivers/roboteq/roboteq_protocol.hpp"

#include <charconv>
#include <cmath>

namespace waco::drivers::roboteq {

namespace {

constexpr std::string_view kEchoPrefixes = "!?^~%";   // command prefixes: a line starting with one is an echo
constexpr const char* kFaultNames[kNumFaultBits] = {
    "overheat", "overvoltage", "undervoltage", "short circuit",
    "emergency stop", "motor/sensor fault", "MOSFET failure", "default configuration"};

std::string_view Trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

bool ParseInt(std::string_view s, std::int64_t& v) {
  if (s.empty()) return false;
  if (s.front() == '+') {   // from_chars takes no '+'
    s.remove_prefix(1);
    if (s.empty() || s.front() == '-') return false;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// "a:b:..." into at most `max` integers; false on anything else.
bool ParseList(std::string_view s, std::array<std::int64_t, kNumEncoderInputs>& out, int max, int& count) {
  count = 0;
  while (true) {
    const std::size_t colon = s.find(':');
    if (count == max || !ParseInt(s.substr(0, colon), out[count])) return false;
    ++count;
    if (colon == std::string_view::npos) return true;
    s.remove_prefix(colon + 1);
  }
}

bool StartsWith(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

}  // namespace

int MotorCommandValue(double velocity_radps, double max_wheel_speed_radps) {
  if (!std::isfinite(velocity_radps) || !(max_wheel_speed_radps > 0)) return 0;
  const double v = std::round(kMotorCommandLimit * velocity_radps / max_wheel_speed_radps);
  if (v > kMotorCommandLimit) return kMotorCommandLimit;
  if (v < -kMotorCommandLimit) return -kMotorCommandLimit;
  return static_cast<int>(v);
}

std::string FormatMotorCommand(int channel, int value) {
  return "!G " + std::to_string(channel) + " " + std::to_string(value) + kLineEnd;
}
std::string FormatEncoderQuery() { return std::string("?C") + kLineEnd; }
std::string FormatFaultQuery() { return std::string("?FF") + kLineEnd; }
std::string FormatEchoOff() { return std::string("^ECHOF 1") + kLineEnd; }
std::string FormatWatchdog(double watchdog_s) {
  const long ms = std::lround(1e3 * watchdog_s);
  return "^RWD " + std::to_string(ms) + kLineEnd;
}

Answer ParseAnswer(std::string_view line) {
  Answer a;
  line = Trim(line);
  for (char c : line)
    if (c < 0x20 || c > 0x7e) return a;   // control bytes or binary garbage: malformed
  if (line.empty()) return a;
  if (kEchoPrefixes.find(line.front()) != std::string_view::npos) {
    a.kind = Answer::Kind::kEcho;
  } else if (line == "+") {
    a.kind = Answer::Kind::kAck;
  } else if (line == "-") {
    a.kind = Answer::Kind::kNack;
  } else if (StartsWith(line, "C=")) {
    if (ParseList(line.substr(2), a.values, kNumEncoderInputs, a.count) && (a.count == 1 || a.count == 4))
      a.kind = Answer::Kind::kEncoders;
  } else if (StartsWith(line, "S=")) {
    if (ParseList(line.substr(2), a.values, 2, a.count)) a.kind = Answer::Kind::kSpeeds;
  } else if (StartsWith(line, "FF=")) {
    std::int64_t f = 0;
    if (ParseInt(line.substr(3), f) && f >= 0 && f < (1 << kNumFaultBits)) {
      a.kind = Answer::Kind::kFaults;
      a.fault_flags = static_cast<std::uint8_t>(f);
    }
  } else if (StartsWith(line, "FID=")) {
    a.kind = Answer::Kind::kFirmware;
    a.text = std::string(line.substr(4));
  }
  if (a.kind == Answer::Kind::kMalformed) a.count = 0;
  return a;
}

std::string FaultNames(std::uint8_t flags) {
  std::string s;
  for (int b = 0; b < kNumFaultBits; ++b) {
    if (!(flags & (1u << b))) continue;
    if (!s.empty()) s += ", ";
    s += kFaultNames[b];
  }
  return s;
}

}  // namespace waco::drivers::roboteq
