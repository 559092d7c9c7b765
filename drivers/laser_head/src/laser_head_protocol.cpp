#include "waco/drivers/laser_head/laser_head_protocol.hpp"

namespace waco::drivers::laser_head {

namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// `n` decimal digits exactly; false on anything else.
bool ParseDigits(std::string_view s, std::size_t n, long& value) {
  if (s.size() != n) return false;
  value = 0;
  for (char c : s) {
    if (!IsDigit(c)) return false;
    value = 10 * value + (c - '0');
  }
  return true;
}

std::string Request(int device_id, char what) {
  std::string s;
  s += 's';
  s += static_cast<char>('0' + device_id);
  s += what;
  s += kLineEnd;
  return s;
}

}  // namespace

std::string ErrorName(int code) {
  switch (code) {
    case kErrorNoReturn: return "no return";
    case kErrorSignalTooStrong: return "signal too strong";
    case kErrorTemperature: return "out of temperature range";
    case kErrorInvalidCommand: return "invalid command";
  }
  return "error " + std::to_string(code);
}

bool IsMeasurementOutcome(int code) { return code == kErrorNoReturn || code == kErrorSignalTooStrong; }

std::string FormatMeasure(int device_id) { return Request(device_id, 'g'); }
std::string FormatStop(int device_id) { return Request(device_id, 'c'); }

Answer ParseAnswer(std::string_view line) {
  Answer a;
  if (line.size() < 3 || line[0] != 'g' || !IsDigit(line[1])) return a;
  const int id = line[1] - '0';
  const std::string_view rest = line.substr(2);
  long value = 0;
  if (rest.size() == 2 + kDistanceDigits && rest[0] == 'g' && rest[1] == '+' &&
      ParseDigits(rest.substr(2), kDistanceDigits, value)) {
    a.kind = Answer::Kind::kDistance;
    a.distance_m = static_cast<double>(value) * kDistanceUnitM;
  } else if (rest.size() == 2 + kErrorDigits && rest[0] == '@' && rest[1] == 'E' &&
             ParseDigits(rest.substr(2), kErrorDigits, value)) {
    a.kind = Answer::Kind::kError;
    a.error_code = static_cast<int>(value);
  } else if (rest == "?") {
    a.kind = Answer::Kind::kStopped;
  } else {
    return a;
  }
  a.device_id = id;
  return a;
}

}  // namespace waco::drivers::laser_head
