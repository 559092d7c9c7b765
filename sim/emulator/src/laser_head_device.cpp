#include "waco/emulator/laser_head_device.hpp"

#include <cmath>
#include <cstdio>

namespace waco::emulator {
namespace {

constexpr const char* kEol = "\r\n";
constexpr char kRequestPrefix = 's';
constexpr char kAnswerPrefix = 'g';
constexpr char kMeasure = 'g';
constexpr char kStop = 'c';
constexpr int kDistanceDigits = 8;

void Append(const std::string& text, std::vector<std::uint8_t>& out) { out.insert(out.end(), text.begin(), text.end()); }

std::string Prefix(int id) { return std::string(1, kAnswerPrefix) + static_cast<char>('0' + id); }

std::string ErrorAnswer(int id, int code) {
  char digits[8];
  std::snprintf(digits, sizeof digits, "%03d", code);
  return Prefix(id) + "@E" + digits + kEol;
}

}  // namespace

void LaserHeadDevice::OnBytes(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  std::vector<std::string> lines;
  counters_.garbage += lines_.Feed(data, n, lines);
  for (const std::string& line : lines) TakeLine(line, out);
}

void LaserHeadDevice::TakeLine(const std::string& line, std::vector<std::uint8_t>& out) {
  ++counters_.lines;
  const bool addressed = line.size() >= 2 && line[0] == kRequestPrefix && line[1] >= '0' && line[1] <= '9';
  if (!LineBuffer::IsPrintable(line) || !addressed) {
    ++counters_.garbage;
    return;
  }
  const int id = line[1] - '0';
  if (id >= hal::kNumLaserSensors) {
    ++counters_.other_ids;
    return;
  }
  Sensor& sensor = sensors_[static_cast<std::size_t>(id)];
  const std::string command = line.substr(2);
  if (command == std::string(1, kMeasure)) {
    ++counters_.requests;
    if (sensor.state != State::kIdle) ++counters_.superseded;
    sensor.state = State::kRequested;
  } else if (command == std::string(1, kStop)) {
    ++counters_.cancels;
    sensor.state = State::kIdle;
    Append(Prefix(id) + "?" + kEol, out);
  } else {
    ++counters_.invalid;
    Append(ErrorAnswer(id, kErrorInvalidCommand), out);
  }
}

std::vector<int> LaserHeadDevice::TakeRequests() {
  std::vector<int> ids;
  for (int id = 0; id < hal::kNumLaserSensors; ++id) {
    Sensor& sensor = sensors_[static_cast<std::size_t>(id)];
    if (sensor.state != State::kRequested) continue;
    sensor.state = State::kTaken;
    ids.push_back(id);
  }
  return ids;
}

void LaserHeadDevice::Bind(const std::vector<int>& sensors, std::uint32_t sim_trigger_id) {
  for (int id : sensors) {
    if (id < 0 || id >= hal::kNumLaserSensors) continue;
    Sensor& sensor = sensors_[static_cast<std::size_t>(id)];
    if (sensor.state != State::kTaken) continue;
    sensor.state = State::kBound;
    sensor.trigger_id = sim_trigger_id;
  }
}

void LaserHeadDevice::OnReading(const hal::LaserDistanceReading& r, std::vector<std::uint8_t>& out) {
  for (int id = 0; id < hal::kNumLaserSensors; ++id) {
    Sensor& sensor = sensors_[static_cast<std::size_t>(id)];
    if (sensor.state != State::kBound || sensor.trigger_id != r.trigger_id) continue;
    sensor.state = State::kIdle;
    const std::optional<double>& range_m = r.range_m[static_cast<std::size_t>(id)];
    ++counters_.answers;
    if (!DistanceUnits(range_m)) ++counters_.no_returns;
    Append(FormatAnswer(id, range_m), out);
  }
}

std::string LaserHeadDevice::FormatAnswer(int id, const std::optional<double>& range_m) {
  const std::optional<std::uint32_t> units = DistanceUnits(range_m);
  if (!units) return ErrorAnswer(id, kErrorNoReturn);
  char digits[16];
  std::snprintf(digits, sizeof digits, "%0*u", kDistanceDigits, static_cast<unsigned>(*units));
  return Prefix(id) + kMeasure + '+' + digits + kEol;
}

std::optional<std::uint32_t> LaserHeadDevice::DistanceUnits(const std::optional<double>& range_m) {
  if (!range_m || !std::isfinite(*range_m) || *range_m < 0.0) return std::nullopt;
  const double units = std::round(*range_m * kUnitsPerM);
  if (units > kMaxDistanceUnits) return std::nullopt;
  return static_cast<std::uint32_t>(units);
}

}  // namespace waco::emulator
