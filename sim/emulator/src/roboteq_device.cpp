#include "waco/emulator/roboteq_device.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "waco/common/config.hpp"

namespace waco::emulator {
namespace {

constexpr std::uint8_t kCr = '\r';
constexpr const char* kAck = "+";
constexpr const char* kNak = "-";
constexpr int kNumChannels = 2;
constexpr int kNumEncoders = 4;
constexpr double kMsPerS = 1000.0;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRpmPerRadps = 60.0 / (2.0 * kPi);
// Wheels (hal order) of motor channel 1 and 2: left pair, right pair.
constexpr int kChannelWheels[kNumChannels][2] = {{0, 2}, {1, 3}};

// Space-separated tokens, command names upper-cased (Roboteq ignores case).
std::vector<std::string> Tokenize(const std::string& line) {
  std::vector<std::string> tokens;
  std::string cur;
  for (char c : line) {
    if (c == ' ' || c == '\t') {
      if (!cur.empty()) tokens.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
    }
  }
  if (!cur.empty()) tokens.push_back(cur);
  return tokens;
}

// A whole decimal integer with an optional sign; false for anything else.
bool ParseInt(const std::string& text, std::int64_t& value) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin == end || *begin == '-') return false;   // "+-5"
  }
  auto [ptr, ec] = std::from_chars(begin, end, value);
  return ec == std::errc() && ptr == end;
}

// Parses tokens[index] as an integer in [lo, hi].
bool ParseArg(const std::vector<std::string>& tokens, std::size_t index, std::int64_t lo, std::int64_t hi,
              std::int64_t& value) {
  return index < tokens.size() && ParseInt(tokens[index], value) && value >= lo && value <= hi;
}

}  // namespace

void RoboteqDeviceParams::Validate() const {
  common::RequirePositive(max_wheel_speed_radps, "max_wheel_speed_radps");
  common::RequireInRange(watchdog_s, 0.0, RoboteqDevice::kMaxWatchdogMs / kMsPerS, "watchdog_s");
}

RoboteqDevice::RoboteqDevice(const RoboteqDeviceParams& params) : params_(params) {
  params_.Validate();
  watchdog_s_ = params_.watchdog_s;
}

void RoboteqDevice::OnBytes(const std::uint8_t* data, std::size_t n, double t_s, std::vector<std::uint8_t>& out) {
  std::vector<std::string> lines;
  counters_.garbage += lines_.Feed(data, n, lines);
  for (const std::string& line : lines) TakeLine(line, t_s, out);
}

void RoboteqDevice::TakeLine(const std::string& line, double t_s, std::vector<std::uint8_t>& out) {
  ++counters_.lines;
  if (echo_) {
    out.insert(out.end(), line.begin(), line.end());
    out.push_back(kCr);
  }
  std::string answer;
  if (!LineBuffer::IsPrintable(line)) {
    ++counters_.garbage;
    answer = kNak;
  } else {
    answer = Execute(line, t_s);
    if (answer == kNak) {
      ++counters_.refused;
    } else {
      ++counters_.commands;
    }
  }
  out.insert(out.end(), answer.begin(), answer.end());
  out.push_back(kCr);
}

std::string RoboteqDevice::Execute(const std::string& line, double t_s) {
  const std::vector<std::string> tokens = Tokenize(line);
  if (tokens.empty()) return kNak;
  switch (tokens[0][0]) {
    case '!': return ExecuteMotorCommand(tokens, t_s);
    case '?': return ExecuteQuery(tokens);
    case '^': return ExecuteConfig(tokens);
    default: return kNak;
  }
}

std::string RoboteqDevice::ExecuteMotorCommand(const std::vector<std::string>& tokens, double t_s) {
  const std::string& name = tokens[0];
  if ((name == "!EX" || name == "!MG") && tokens.size() == 1) {
    SetEmergencyStop(name == "!EX");
    return kAck;
  }
  std::int64_t channel = 0, value = 0;
  if (name != "!G" || tokens.size() != 3 || emergency_stop_ || !ParseArg(tokens, 1, 1, kNumChannels, channel) ||
      !ParseArg(tokens, 2, -kCommandLimit, kCommandLimit, value))
    return kNak;
  // After a trip both set-points restart from zero: the other channel does not
  // resume its old command.
  if (watchdog_tripped(t_s)) go_value_ = {0, 0};
  go_value_[static_cast<std::size_t>(channel - 1)] = static_cast<int>(value);
  any_go_ = true;
  last_go_t_s_ = t_s;
  return kAck;
}

std::string RoboteqDevice::ExecuteQuery(const std::vector<std::string>& tokens) const {
  const std::string& name = tokens[0];
  std::int64_t index = 0;
  if (name == "?C" && tokens.size() == 1) {
    return "C=" + std::to_string(ticks_[0]) + ":" + std::to_string(ticks_[1]) + ":" + std::to_string(ticks_[2]) +
           ":" + std::to_string(ticks_[3]);
  }
  if (name == "?C" && tokens.size() == 2 && ParseArg(tokens, 1, 1, kNumEncoders, index))
    return "C=" + std::to_string(ticks_[static_cast<std::size_t>(index - 1)]);
  auto rpm = [this](int channel) {
    const double mean_radps = 0.5 * (wheel_velocity_radps_[kChannelWheels[channel][0]] +
                                     wheel_velocity_radps_[kChannelWheels[channel][1]]);
    return std::to_string(std::lround(mean_radps * kRpmPerRadps));
  };
  if (name == "?S" && tokens.size() == 1) return "S=" + rpm(0) + ":" + rpm(1);
  if (name == "?S" && tokens.size() == 2 && ParseArg(tokens, 1, 1, kNumChannels, index))
    return "S=" + rpm(static_cast<int>(index - 1));
  if (name == "?FF" && tokens.size() == 1)
    return "FF=" + std::to_string(emergency_stop_ ? kFaultEmergencyStop : 0u);
  if (name == "?FID" && tokens.size() == 1) return std::string("FID=") + kFirmwareId;
  return kNak;
}

std::string RoboteqDevice::ExecuteConfig(const std::vector<std::string>& tokens) {
  const std::string& name = tokens[0];
  std::int64_t value = 0;
  if (tokens.size() != 2) return kNak;
  if (name == "^RWD" && ParseArg(tokens, 1, 0, kMaxWatchdogMs, value)) {
    watchdog_s_ = static_cast<double>(value) / kMsPerS;
    return kAck;
  }
  if (name == "^ECHOF" && ParseArg(tokens, 1, 0, 1, value)) {
    echo_ = value == 0;
    return kAck;
  }
  return kNak;
}

void RoboteqDevice::SetState(const std::array<std::int64_t, 4>& ticks,
                             const std::array<double, 4>& wheel_velocity_radps) {
  ticks_ = ticks;
  wheel_velocity_radps_ = wheel_velocity_radps;
}

bool RoboteqDevice::watchdog_tripped(double t_s) const {
  if (watchdog_s_ <= 0.0) return false;
  return !any_go_ || t_s - last_go_t_s_ > watchdog_s_;
}

void RoboteqDevice::SetEmergencyStop(bool on) {
  emergency_stop_ = on;
  if (on) go_value_ = {0, 0};
}

hal::WheelVelocityCommand RoboteqDevice::Command(double t_s) const {
  hal::WheelVelocityCommand cmd;
  if (emergency_stop_ || watchdog_tripped(t_s)) return cmd;
  for (int ch = 0; ch < kNumChannels; ++ch) {
    const double v_radps = go_value_[static_cast<std::size_t>(ch)] / static_cast<double>(kCommandLimit) *
                           params_.max_wheel_speed_radps;
    for (int wheel : kChannelWheels[ch]) cmd.velocity_radps[static_cast<std::size_t>(wheel)] = v_radps;
  }
  return cmd;
}

}  // namespace waco::emulator
