#include "waco/drivers/xsens/xbus_protocol.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace waco::drivers::xsens {

namespace {

constexpr std::size_t kMaxExtendedDataLength = 0xFFFF;
constexpr std::size_t kOutputConfigEntryBytes = 4;   // data id uint16 + frequency uint16
constexpr std::size_t kDeviceIdBytes = 4;
constexpr std::size_t kErrorCodeBytes = 1;
// Configuration (0x0D) offsets of the fields Configuration keeps.
constexpr std::size_t kCfgMasterDeviceId = 0, kCfgSamplingPeriod = 4, kCfgOutputSkipFactor = 6,
                      kCfgNumberOfDevices = 96, kCfgDeviceId = 98;

std::uint16_t Be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::uint32_t Be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}
float BeFloat(const std::uint8_t* p) {
  const std::uint32_t bits = Be32(p);
  float f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}
void PutBe16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
}
std::string Hex2(unsigned v) {
  char s[8];
  std::snprintf(s, sizeof(s), "0x%02X", v & 0xFFu);
  return s;
}
std::array<float, 3> BeVector3(const std::uint8_t* p) { return {BeFloat(p), BeFloat(p + 4), BeFloat(p + 8)}; }

// Applies one MTData2 packet of a known id; false when its size is not the contract's.
bool ApplyPacket(std::uint16_t id, std::uint8_t size, const std::uint8_t* p, MtData2& d) {
  switch (id) {
    case kPacketCounterId:
      if (size != kPacketCounterSize) return false;
      d.packet_counter = Be16(p);
      return true;
    case kSampleTimeFineId:
      if (size != kSampleTimeFineSize) return false;
      d.sample_time_fine = Be32(p);
      return true;
    case kAccelerationId:
      if (size != kVector3Float32Size) return false;
      d.acceleration_mps2 = BeVector3(p);
      return true;
    case kRateOfTurnId:
      if (size != kVector3Float32Size) return false;
      d.rate_of_turn_radps = BeVector3(p);
      return true;
    case kStatusWordId:
      if (size != kStatusWordSize) return false;
      d.status_word = Be32(p);
      return true;
    default:
      ++d.unknown_packets;
      return true;
  }
}

}  // namespace

std::string MidName(std::uint8_t mid) {
  const char* name = nullptr;
  switch (mid) {
    case kReqDid: name = "ReqDID"; break;
    case kDeviceId: name = "DeviceID"; break;
    case kReqConfiguration: name = "ReqConfiguration"; break;
    case kConfiguration: name = "Configuration"; break;
    case kGoToMeasurement: name = "GoToMeasurement"; break;
    case kGoToMeasurementAck: name = "GoToMeasurementAck"; break;
    case kReqFwRev: name = "ReqFWRev"; break;
    case kFwRev: name = "FirmwareRev"; break;
    case kReqProductCode: name = "ReqProductCode"; break;
    case kProductCode: name = "ProductCode"; break;
    case kGoToConfig: name = "GoToConfig"; break;
    case kGoToConfigAck: name = "GoToConfigAck"; break;
    case kMtData2: name = "MTData2"; break;
    case kWakeUp: name = "WakeUp"; break;
    case kWakeUpAck: name = "WakeUpAck"; break;
    case kReset: name = "Reset"; break;
    case kResetAck: name = "ResetAck"; break;
    case kError: name = "Error"; break;
    case kSetOutputConfiguration: name = "SetOutputConfiguration"; break;
    case kSetOutputConfigurationAck: name = "SetOutputConfigurationAck"; break;
  }
  return name ? std::string(name) + " (" + Hex2(mid) + ")" : "MID " + Hex2(mid);
}

std::string ErrorCodeName(std::uint8_t code) {
  switch (code) {
    case kErrorInvalidMessage: return Hex2(code) + " (invalid message)";
    case kErrorInvalidParameter: return Hex2(code) + " (invalid parameter)";
  }
  return Hex2(code);
}

std::string DescribeStatusFault(std::uint32_t status_word) {
  static constexpr const char* kAxes[3] = {"x", "y", "z"};
  auto axes = [&](int first_bit) {
    std::string list;
    for (int a = 0; a < 3; ++a)
      if (status_word & (1u << (first_bit + a))) list += (list.empty() ? "" : ", ") + std::string(kAxes[a]);
    return list;
  };
  std::string what;
  auto add = [&](const std::string& s) { what += (what.empty() ? "" : "; ") + s; };
  if (!(status_word & kStatusSelfTestOk)) add("self-test failed");
  if (const std::string acc = axes(kStatusAccClippingFirstBit); !acc.empty()) add("accelerometer clipping on " + acc);
  if (const std::string gyr = axes(kStatusGyrClippingFirstBit); !gyr.empty()) add("gyroscope clipping on " + gyr);
  if (what.empty()) return what;
  char word[16];
  std::snprintf(word, sizeof(word), "0x%08X", static_cast<unsigned>(status_word));
  return what + " (status word " + word + ")";
}

std::vector<std::uint8_t> EncodeMessage(std::uint8_t mid, const std::uint8_t* data, std::size_t n) {
  if (n > kMaxExtendedDataLength)
    throw std::invalid_argument("Xbus message " + MidName(mid) + ": " + std::to_string(n) +
                                " data bytes, more than an extended length holds (65535)");
  std::vector<std::uint8_t> out;
  out.reserve(kExtendedHeaderBytes + n + kChecksumBytes);
  out.push_back(kPreamble);
  out.push_back(kBusId);
  out.push_back(mid);
  if (n <= kMaxStandardDataLength) {
    out.push_back(static_cast<std::uint8_t>(n));
  } else {
    out.push_back(kExtendedLengthMarker);
    PutBe16(out, static_cast<std::uint16_t>(n));
  }
  out.insert(out.end(), data, data + n);
  unsigned sum = 0;
  for (std::size_t i = 1; i < out.size(); ++i) sum += out[i];
  out.push_back(static_cast<std::uint8_t>((0x100u - (sum & 0xFFu)) & 0xFFu));
  return out;
}

std::vector<std::uint8_t> EncodeMessage(std::uint8_t mid, const std::vector<std::uint8_t>& data) {
  return EncodeMessage(mid, data.data(), data.size());
}

std::vector<std::uint8_t> EncodeGoToConfig() { return EncodeMessage(kGoToConfig); }
std::vector<std::uint8_t> EncodeReqDid() { return EncodeMessage(kReqDid); }
std::vector<std::uint8_t> EncodeReqConfiguration() { return EncodeMessage(kReqConfiguration); }
std::vector<std::uint8_t> EncodeGoToMeasurement() { return EncodeMessage(kGoToMeasurement); }

std::vector<std::uint8_t> EncodeSetOutputConfiguration(const std::vector<OutputConfig>& outputs) {
  std::vector<std::uint8_t> data;
  data.reserve(outputs.size() * kOutputConfigEntryBytes);
  for (const OutputConfig& o : outputs) {
    PutBe16(data, o.data_id);
    PutBe16(data, o.frequency_hz);
  }
  return EncodeMessage(kSetOutputConfiguration, data);
}

std::optional<std::uint8_t> DecodeError(const Message& m) {
  if (m.mid != kError || m.data.size() < kErrorCodeBytes) return std::nullopt;
  return m.data[0];
}

std::optional<std::uint32_t> DecodeDeviceId(const Message& m) {
  if (m.mid != kDeviceId || m.data.size() != kDeviceIdBytes) return std::nullopt;
  return Be32(m.data.data());
}

std::optional<std::vector<OutputConfig>> DecodeOutputConfiguration(const Message& m) {
  if (m.mid != kSetOutputConfigurationAck || m.data.size() % kOutputConfigEntryBytes != 0) return std::nullopt;
  std::vector<OutputConfig> list;
  for (std::size_t i = 0; i < m.data.size(); i += kOutputConfigEntryBytes)
    list.push_back({Be16(&m.data[i]), Be16(&m.data[i + 2])});
  return list;
}

std::optional<Configuration> DecodeConfiguration(const Message& m) {
  if (m.mid != kConfiguration || m.data.size() != kConfigurationBytes) return std::nullopt;
  const std::uint8_t* p = m.data.data();
  Configuration c;
  c.master_device_id = Be32(p + kCfgMasterDeviceId);
  c.sampling_period_ticks = Be16(p + kCfgSamplingPeriod);
  c.output_skip_factor = Be16(p + kCfgOutputSkipFactor);
  c.number_of_devices = Be16(p + kCfgNumberOfDevices);
  c.device_id = Be32(p + kCfgDeviceId);
  return c;
}

std::optional<MtData2> DecodeMtData2(const std::uint8_t* data, std::size_t n) {
  MtData2 d;
  std::size_t i = 0;
  while (i < n) {
    if (n - i < kMtData2PacketHeaderBytes) return std::nullopt;
    const std::uint16_t id = Be16(data + i);
    const std::uint8_t size = data[i + 2];
    i += kMtData2PacketHeaderBytes;
    if (n - i < size) return std::nullopt;
    if (!ApplyPacket(id, size, data + i, d)) return std::nullopt;
    i += size;
  }
  return d;
}

// --- XbusParser -----------------------------------------------------------------------

void XbusParser::Params::Validate() const {
  if (max_data_length < 1 || max_data_length > kMaxExtendedDataLength)
    throw std::invalid_argument("XbusParser::Params.max_data_length = " + std::to_string(max_data_length) +
                                ": must be 1..65535");
}

XbusParser::XbusParser(const Params& params) : params_(params) { params_.Validate(); }

void XbusParser::Feed(const std::uint8_t* bytes, std::size_t n) {
  // Drop what was consumed once it is most of the buffer (amortized O(1) per byte).
  if (head_ > 0 && head_ >= buf_.size() / 2) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
  buf_.insert(buf_.end(), bytes, bytes + n);
}

void XbusParser::Reset() {
  buf_.clear();
  head_ = 0;
}

void XbusParser::Skip(std::size_t n) {
  head_ += n;
  stats_.skipped_bytes += n;
}

bool XbusParser::Next(Message& out) {
  for (;;) {
    const std::size_t avail = buf_.size() - head_;
    if (avail == 0) return false;
    const std::uint8_t* p = buf_.data() + head_;
    if (p[0] != kPreamble) {
      const std::uint8_t* fa = std::find(p, p + avail, kPreamble);
      Skip(static_cast<std::size_t>(fa - p));
      continue;
    }
    if (avail < 2) return false;
    if (p[1] != kBusId) {
      Skip(1);
      continue;
    }
    if (avail < kStandardHeaderBytes) return false;
    std::size_t header = kStandardHeaderBytes;
    std::size_t length = p[3];
    if (p[3] == kExtendedLengthMarker) {
      if (avail < kExtendedHeaderBytes) return false;
      header = kExtendedHeaderBytes;
      length = Be16(p + 4);
    }
    if (length > params_.max_data_length) {
      ++stats_.oversize_lengths;
      Skip(1);
      continue;
    }
    const std::size_t total = header + length + kChecksumBytes;
    if (avail < total) return false;
    unsigned sum = 0;
    for (std::size_t i = 1; i < total; ++i) sum += p[i];
    if ((sum & 0xFFu) != 0) {
      ++stats_.checksum_failures;
      Skip(1);
      continue;
    }
    out.mid = p[2];
    out.data.assign(p + header, p + header + length);
    head_ += total;
    ++stats_.messages;
    return true;
  }
}

}  // namespace waco::drivers::xsens
