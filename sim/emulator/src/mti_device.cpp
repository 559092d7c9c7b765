#include "waco/emulator/mti_device.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace waco::emulator {

namespace {

constexpr std::size_t kMidOffset = 2;             // FA FF MID LEN ...
constexpr std::size_t kLengthOffset = 3;
constexpr std::size_t kExtendedLengthOffset = 4;  // FA FF MID FF LENH LENL ...
constexpr std::size_t kShortHeaderBytes = 4;      // FA FF MID LEN
constexpr std::size_t kExtendedHeaderBytes = 6;   // FA FF MID FF LENH LENL
constexpr std::size_t kChecksumBytes = 1;
constexpr std::size_t kOutputEntryBytes = 4;      // data id uint16, frequency uint16
constexpr std::size_t kPacketHeaderBytes = 3;     // MTData2 packet: data id uint16, size uint8
constexpr std::size_t kVec3Bytes = 12;
constexpr double kMaxRateHz = 65534.0;            // 0xFFFF is "every sample"

// Legacy output mode / settings bits reported in Configuration (0x0D).
constexpr std::uint16_t kLegacyModeCalibrated = 0x0002;
constexpr std::uint16_t kLegacyModeStatus = 0x0800;
constexpr std::uint32_t kLegacySettingsSampleCounter = 0x00000001;
constexpr std::uint32_t kLegacySettingsNoAcceleration = 0x00000010;
constexpr std::uint32_t kLegacySettingsNoRateOfTurn = 0x00000020;
constexpr std::uint32_t kLegacySettingsNoMagnetometer = 0x00000040;

void Append16(std::vector<std::uint8_t>& v, std::uint16_t x) {
  v.push_back(static_cast<std::uint8_t>(x >> 8));
  v.push_back(static_cast<std::uint8_t>(x & 0xFF));
}
void Append32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int shift = 24; shift >= 0; shift -= 8) v.push_back(static_cast<std::uint8_t>((x >> shift) & 0xFF));
}
void AppendFloat(std::vector<std::uint8_t>& v, double x) {
  const auto f = static_cast<float>(x);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof(bits));
  Append32(v, bits);
}
void Put16(std::vector<std::uint8_t>& v, std::size_t at, std::uint16_t x) {
  v[at] = static_cast<std::uint8_t>(x >> 8);
  v[at + 1] = static_cast<std::uint8_t>(x & 0xFF);
}
void Put32(std::vector<std::uint8_t>& v, std::size_t at, std::uint32_t x) {
  for (std::size_t i = 0; i < 4; ++i) v[at + i] = static_cast<std::uint8_t>((x >> (24 - 8 * i)) & 0xFF);
}

// Payload bytes of one MTData2 packet of this id.
std::size_t PacketDataBytes(std::uint16_t id) {
  switch (id) {
    case MtiDevice::kPacketCounter: return 2;
    case MtiDevice::kSampleTimeFine: return 4;
    case MtiDevice::kAcceleration: return kVec3Bytes;
    case MtiDevice::kRateOfTurn: return kVec3Bytes;
    case MtiDevice::kStatusWord: return 4;
    default: return 0;
  }
}

// The MTData2 packets in the contract's order.
constexpr std::array<std::uint16_t, 5> kPacketOrder{MtiDevice::kPacketCounter, MtiDevice::kSampleTimeFine,
                                                    MtiDevice::kAcceleration, MtiDevice::kRateOfTurn,
                                                    MtiDevice::kStatusWord};

bool MayBeEverySample(std::uint16_t id) {
  return id == MtiDevice::kPacketCounter || id == MtiDevice::kSampleTimeFine || id == MtiDevice::kStatusWord;
}

}  // namespace

void MtiDeviceParams::Validate() const {
  if (!(imu_rate_hz >= 1.0 && imu_rate_hz <= kMaxRateHz) || imu_rate_hz != std::floor(imu_rate_hz))
    throw std::invalid_argument("imu_rate_hz = " + std::to_string(imu_rate_hz) +
                                ": must be a whole number of Hz in 1..65534 (SetOutputConfiguration's uint16)");
  if (!(clock_offset_s >= 0.0) || !std::isfinite(clock_offset_s))
    throw std::invalid_argument("clock_offset_s = " + std::to_string(clock_offset_s) + ": must be >= 0");
}

MtiDevice::MtiDevice(const MtiDeviceParams& params) : params_(params) {
  params_.Validate();
  rate_hz_ = static_cast<std::uint16_t>(params_.imu_rate_hz);
  output_ = {{kPacketCounter, kEverySample}, {kSampleTimeFine, kEverySample}, {kAcceleration, rate_hz_},
             {kRateOfTurn, rate_hz_}, {kStatusWord, kEverySample}};
}

void MtiDevice::OnBytes(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  if (data != nullptr && n > 0) rx_.insert(rx_.end(), data, data + n);
  Parse(out);
}

void MtiDevice::Parse(std::vector<std::uint8_t>& out) {
  std::size_t pos = 0;
  const std::size_t size = rx_.size();
  for (;;) {
    // Hunt for FA FF (an FA as the last byte may be the start of one).
    std::size_t start = pos;
    while (start < size && !(rx_[start] == kPreamble && (start + 1 == size || rx_[start + 1] == kBusId))) ++start;
    counters_.garbage_bytes += start - pos;
    pos = start;
    if (size - pos < kShortHeaderBytes) break;
    std::size_t header = kShortHeaderBytes;
    std::size_t length = rx_[pos + kLengthOffset];
    if (length == kExtendedLength) {
      if (size - pos < kExtendedHeaderBytes) break;
      header = kExtendedHeaderBytes;
      length = (static_cast<std::size_t>(rx_[pos + kExtendedLengthOffset]) << 8) | rx_[pos + kExtendedLengthOffset + 1];
      if (length > kMaxDataBytes) {   // no such message: a false preamble
        ++counters_.garbage_bytes;
        ++pos;
        continue;
      }
    }
    const std::size_t total = header + length + kChecksumBytes;
    if (size - pos < total) break;   // the rest comes with a later call
    unsigned sum = 0;
    for (std::size_t i = pos + 1; i < pos + total; ++i) sum += rx_[i];
    if ((sum & 0xFF) != 0) {
      ++counters_.checksum_failures;
      ++pos;   // resume the hunt inside it: a false preamble must not hide what follows
      continue;
    }
    ++counters_.messages;
    Handle(rx_[pos + kMidOffset], rx_.data() + pos + header, length, out);
    pos += total;
  }
  rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(pos));
}

void MtiDevice::Handle(std::uint8_t mid, const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  switch (mid) {
    case kGoToConfig:
      measuring_ = false;
      Send(kGoToConfigAck, {}, out);
      return;
    case kGoToMeasurement:
      measuring_ = true;
      Send(kGoToMeasurementAck, {}, out);
      return;
    case kReqDid: {
      std::vector<std::uint8_t> id;
      Append32(id, params_.device_id);
      Send(kDeviceId, id, out);
      return;
    }
    case kReqProductCode: {
      const std::string code = kProductCodeText;
      Send(kProductCode, std::vector<std::uint8_t>(code.begin(), code.end()), out);
      return;
    }
    case kReqFwRev:
      Send(kFirmwareRev, std::vector<std::uint8_t>(kFirmwareRevision.begin(), kFirmwareRevision.end()), out);
      return;
    case kWakeUp:
      Send(kWakeUpAck, {}, out);
      return;
    case kReset:
      measuring_ = false;
      packet_counter_ = 0;
      Send(kResetAck, {}, out);
      return;
    case kSetOutputConfiguration:
      if (measuring_) return SendError(kErrorInvalidMessage, out);
      return HandleSetOutputConfiguration(data, n, out);
    case kReqConfiguration:
      if (measuring_) return SendError(kErrorInvalidMessage, out);
      Send(kConfiguration, ConfigurationData(), out);
      return;
    default:
      SendError(kErrorInvalidMessage, out);
      return;
  }
}

void MtiDevice::HandleSetOutputConfiguration(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  if (n % kOutputEntryBytes != 0) return SendError(kErrorInvalidMessage, out);
  if (n == 0) return Send(kOutputConfiguration, OutputConfigurationData(), out);   // the request form
  std::vector<OutputEntry> entries;
  for (std::size_t i = 0; i < n; i += kOutputEntryBytes) {
    OutputEntry e;
    e.data_id = static_cast<std::uint16_t>((data[i] << 8) | data[i + 1]);
    e.frequency = static_cast<std::uint16_t>((data[i + 2] << 8) | data[i + 3]);
    const bool known = PacketDataBytes(e.data_id) > 0;
    bool duplicate = false;
    for (const OutputEntry& prev : entries) duplicate = duplicate || prev.data_id == e.data_id;
    const bool rate_ok = e.frequency == rate_hz_ || (e.frequency == kEverySample && MayBeEverySample(e.data_id));
    if (!known || duplicate || !rate_ok) return SendError(kErrorInvalidParameter, out);
    entries.push_back(e);
  }
  output_ = entries;
  Send(kOutputConfiguration, std::vector<std::uint8_t>(data, data + n), out);
}

void MtiDevice::OnSample(const hal::ImuSample& s, std::vector<std::uint8_t>& out) {
  if (!measuring_) return;
  std::vector<std::uint8_t> payload;
  payload.reserve(SampleDataBytes());
  for (std::uint16_t id : kPacketOrder) {
    if (!Configured(id)) continue;
    Append16(payload, id);
    payload.push_back(static_cast<std::uint8_t>(PacketDataBytes(id)));
    switch (id) {
      case kPacketCounter:
        Append16(payload, packet_counter_);
        break;
      case kSampleTimeFine: {
        const long long ticks = std::llround((s.t_s + params_.clock_offset_s) * kSampleTimeFineHz);
        const long long wrap = kSampleTimeFineWrap;
        Append32(payload, static_cast<std::uint32_t>(((ticks % wrap) + wrap) % wrap));
        break;
      }
      case kAcceleration:
        for (double a : s.specific_force_mps2) AppendFloat(payload, a);
        break;
      case kRateOfTurn:
        for (double w : s.angular_velocity_radps) AppendFloat(payload, w);
        break;
      case kStatusWord:
        Append32(payload, kStatusSelfTestOk | kStatusFilterValid);
        break;
      default:
        break;
    }
  }
  ++packet_counter_;   // uint16: wraps
  Send(kMtData2, payload, out);
  ++counters_.samples_sent;
}

bool MtiDevice::Configured(std::uint16_t data_id) const {
  for (const OutputEntry& e : output_)
    if (e.data_id == data_id) return true;
  return false;
}

std::size_t MtiDevice::SampleDataBytes() const {
  std::size_t bytes = 0;
  for (const OutputEntry& e : output_) bytes += kPacketHeaderBytes + PacketDataBytes(e.data_id);
  return bytes;
}

std::vector<std::uint8_t> MtiDevice::OutputConfigurationData() const {
  std::vector<std::uint8_t> data;
  for (const OutputEntry& e : output_) {
    Append16(data, e.data_id);
    Append16(data, e.frequency);
  }
  return data;
}

std::vector<std::uint8_t> MtiDevice::ConfigurationData() const {
  std::vector<std::uint8_t> c(kConfigBytes, 0);
  Put32(c, kConfigMasterDeviceId, params_.device_id);
  const long period_ticks = std::lround(kSamplingPeriodClockHz / params_.imu_rate_hz);   // 250 Hz: 460.8 -> 461
  Put16(c, kConfigSamplingPeriod, static_cast<std::uint16_t>(std::clamp(period_ticks, 1L, 0xFFFFL)));
  Put16(c, kConfigNumDevices, 1);
  Put32(c, kConfigDeviceId, params_.device_id);
  Put16(c, kConfigDataLength, static_cast<std::uint16_t>(SampleDataBytes()));
  const bool acc = Configured(kAcceleration), gyr = Configured(kRateOfTurn);
  std::uint16_t mode = 0;
  if (acc || gyr) mode |= kLegacyModeCalibrated;
  if (Configured(kStatusWord)) mode |= kLegacyModeStatus;
  Put16(c, kConfigOutputMode, mode);
  std::uint32_t settings = kLegacySettingsNoMagnetometer;
  if (Configured(kPacketCounter)) settings |= kLegacySettingsSampleCounter;
  if (!acc) settings |= kLegacySettingsNoAcceleration;
  if (!gyr) settings |= kLegacySettingsNoRateOfTurn;
  Put32(c, kConfigOutputSettings, settings);
  return c;
}

void MtiDevice::Send(std::uint8_t mid, const std::vector<std::uint8_t>& data, std::vector<std::uint8_t>& out) const {
  const std::size_t start = out.size();
  out.push_back(kPreamble);
  out.push_back(kBusId);
  out.push_back(mid);
  if (data.size() <= kMaxShortDataBytes) {
    out.push_back(static_cast<std::uint8_t>(data.size()));
  } else {
    out.push_back(kExtendedLength);
    Append16(out, static_cast<std::uint16_t>(data.size()));
  }
  out.insert(out.end(), data.begin(), data.end());
  unsigned sum = 0;
  for (std::size_t i = start + 1; i < out.size(); ++i) sum += out[i];
  out.push_back(static_cast<std::uint8_t>((0u - sum) & 0xFFu));   // the sum after FA becomes 0 mod 256
}

void MtiDevice::SendError(std::uint8_t code, std::vector<std::uint8_t>& out) {
  ++counters_.errors_sent;
  Send(kError, {code}, out);
}

}  // namespace waco::emulator
