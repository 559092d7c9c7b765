#pragma once
// The Xsens MTi-100 IMU as the device emulator serves it: the MT binary protocol
// ("Xbus", docs/hil_wire.md, "Xsens MTi-100") over a pseudo-terminal. A pure
// state machine: no I/O, no clock. The emulator loop feeds it the bytes the
// driver wrote (OnBytes) and every simulated IMU sample (OnSample), and writes
// back the bytes it appends.
//
// Messages: `FA FF MID LEN DATA CS`, numbers big-endian; LEN = 0xFF is followed
// by a 2-byte extended length (up to kMaxDataBytes); the sum of every byte after
// FA, CS included, is 0 mod 256. Answers use the short length form when the data
// fit in 254 bytes.
//
// Parser: a stream parser that hunts for `FA FF`, keeps a message cut across
// calls until it is complete, and resynchronizes: bytes before a preamble are
// garbage (counted); a message whose checksum fails is counted, not answered
// (as the device does), and the hunt resumes one byte after its `FA` (so a
// false preamble in garbage cannot swallow the messages after it); a length
// above kMaxDataBytes is garbage too (its `FA` is counted and the hunt resumes).
//
// States: config at start. Config state answers everything below; measurement
// state answers GoToConfig, GoToMeasurement, ReqDID, ReqProductCode, ReqFWRev,
// WakeUp and Reset, and refuses SetOutputConfiguration and ReqConfiguration
// (config-state messages on the device) with Error 0x04.
//  - GoToConfig 0x30 -> 0x31 (config state)
//  - ReqDID 0x00 -> DeviceID 0x01 (device_id, 4 bytes)
//  - ReqProductCode 0x1C -> 0x1D ("MTi-100-2A8G4", ASCII, no terminator)
//  - ReqFWRev 0x12 -> 0x13 (3 bytes: 1, 8, 2)
//  - SetOutputConfiguration 0xC0 (N x (data id uint16, frequency uint16)) ->
//    0xC1 echoing the list when accepted. Accepted ids: PacketCounter 0x1020,
//    SampleTimeFine 0x1060, Acceleration 0x4020, RateOfTurn 0x8020, StatusWord
//    0xE020, each at most once; frequency = imu_rate_hz, or 0xFFFF ("with every
//    sample") for counter, time and status. Any other id or frequency, or a
//    duplicate id: Error 0x21 (invalid parameter), configuration unchanged. Data
//    not a multiple of 4 bytes: Error 0x04. Empty data: 0xC1 with the current
//    configuration (as the device's request form).
//  - ReqConfiguration 0x0C -> Configuration 0x0D, 118 bytes (the legacy layout,
//    see kConfig* offsets)
//  - GoToMeasurement 0x10 -> 0x11 (measurement state: OnSample streams)
//  - WakeUp 0x3E -> 0x3F (WakeUpAck); Reset 0x40 -> 0x41, back to config
//    state, packet counter to 0 (the output configuration is kept, as the
//    device keeps it in non-volatile memory)
//  - any other MID -> Error 0x42 with code 0x04 (invalid message)
// Until a SetOutputConfiguration is accepted the output configuration is all
// five packets (counter, time and status at 0xFFFF, acceleration and rate of
// turn at imu_rate_hz).
//
// Threads: one (the emulator loop's); not thread-safe. Never throws after
// construction.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "waco/hal_iface/types.hpp"

namespace waco::emulator {

struct MtiDeviceParams {
  // The simulated IMU's rate (sensors.imu.rate_hz): the only output frequency
  // accepted; a whole number of Hz, 1 .. 65534.
  double imu_rate_hz = 250.0;
  // Device clock = simulated time + this (SampleTimeFine wraps 10 s into a run).
  double clock_offset_s = 86390.0;
  std::uint32_t device_id = 0x03700001;
  void Validate() const;   // throws std::invalid_argument naming the field and value
};

class MtiDevice {
 public:
  // Framing.
  static constexpr std::uint8_t kPreamble = 0xFA;
  static constexpr std::uint8_t kBusId = 0xFF;
  static constexpr std::uint8_t kExtendedLength = 0xFF;
  static constexpr std::size_t kMaxShortDataBytes = 254;
  static constexpr std::size_t kMaxDataBytes = 2048;   // longer extended lengths are garbage
  // Message ids.
  static constexpr std::uint8_t kReqDid = 0x00, kDeviceId = 0x01;
  static constexpr std::uint8_t kReqConfiguration = 0x0C, kConfiguration = 0x0D;
  static constexpr std::uint8_t kGoToMeasurement = 0x10, kGoToMeasurementAck = 0x11;
  static constexpr std::uint8_t kReqFwRev = 0x12, kFirmwareRev = 0x13;
  static constexpr std::uint8_t kReqProductCode = 0x1C, kProductCode = 0x1D;
  static constexpr std::uint8_t kGoToConfig = 0x30, kGoToConfigAck = 0x31;
  static constexpr std::uint8_t kMtData2 = 0x36;
  static constexpr std::uint8_t kWakeUp = 0x3E, kWakeUpAck = 0x3F;
  static constexpr std::uint8_t kReset = 0x40, kResetAck = 0x41;
  static constexpr std::uint8_t kError = 0x42;
  static constexpr std::uint8_t kSetOutputConfiguration = 0xC0, kOutputConfiguration = 0xC1;
  // Error codes.
  static constexpr std::uint8_t kErrorInvalidMessage = 0x04;
  static constexpr std::uint8_t kErrorInvalidParameter = 0x21;
  // MTData2 data ids (float32, ENU where a frame applies) and their sizes.
  static constexpr std::uint16_t kPacketCounter = 0x1020;    // uint16
  static constexpr std::uint16_t kSampleTimeFine = 0x1060;   // uint32, 10 kHz ticks
  static constexpr std::uint16_t kAcceleration = 0x4020;     // 3 x float32, m/s^2
  static constexpr std::uint16_t kRateOfTurn = 0x8020;       // 3 x float32, rad/s
  static constexpr std::uint16_t kStatusWord = 0xE020;       // uint32
  static constexpr std::uint16_t kEverySample = 0xFFFF;      // output frequency "with every sample"
  static constexpr std::uint32_t kSampleTimeFineHz = 10000;
  static constexpr std::uint32_t kSampleTimeFineWrap = 864000000;   // one day of ticks
  static constexpr std::uint32_t kStatusSelfTestOk = 1u << 0;
  static constexpr std::uint32_t kStatusFilterValid = 1u << 1;
  // Identity.
  static constexpr const char* kProductCodeText = "MTi-100-2A8G4";
  static constexpr std::array<std::uint8_t, 3> kFirmwareRevision{1, 8, 2};
  // Configuration (0x0D) legacy layout: offsets within its 118 data bytes.
  static constexpr std::size_t kConfigBytes = 118;
  static constexpr std::size_t kConfigMasterDeviceId = 0;     // uint32
  static constexpr std::size_t kConfigSamplingPeriod = 4;     // uint16, 1/115200 s
  static constexpr std::size_t kConfigOutputSkipFactor = 6;   // uint16 (0)
  static constexpr std::size_t kConfigSyncInMode = 8;         // uint16 (0)
  static constexpr std::size_t kConfigSyncInSkipFactor = 10;  // uint16 (0)
  static constexpr std::size_t kConfigSyncInOffset = 12;      // uint32 (0)
  static constexpr std::size_t kConfigDate = 16;              // 8 bytes (0)
  static constexpr std::size_t kConfigTime = 24;              // 8 bytes (0)
  static constexpr std::size_t kConfigReserved = 32;          // 64 bytes (0)
  static constexpr std::size_t kConfigNumDevices = 96;        // uint16 (1)
  static constexpr std::size_t kConfigDeviceId = 98;          // uint32
  static constexpr std::size_t kConfigDataLength = 102;       // uint16: MTData2 payload bytes per sample
  static constexpr std::size_t kConfigOutputMode = 104;       // uint16, legacy bits (see .cpp)
  static constexpr std::size_t kConfigOutputSettings = 106;   // uint32, legacy bits (see .cpp)
  static constexpr std::size_t kConfigDeviceReserved = 110;   // 8 bytes (0)
  static constexpr double kSamplingPeriodClockHz = 115200.0;

  explicit MtiDevice(const MtiDeviceParams& params);   // validates params

  // Bytes the driver wrote (any bytes, any split); answers appended to `out`.
  void OnBytes(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out);

  // One simulated IMU sample; appends an MTData2 message (the configured packets,
  // in the contract's order: counter, time, acceleration, rate of turn, status)
  // when measuring. SampleTimeFine = round((s.t_s + clock_offset_s) * 10000) mod
  // 864e6; PacketCounter +1 per MTData2 (wraps); Acceleration =
  // s.specific_force_mps2, RateOfTurn = s.angular_velocity_radps (imu frame),
  // float32; StatusWord = self-test ok | filter valid.
  void OnSample(const hal::ImuSample& s, std::vector<std::uint8_t>& out);

  bool measuring() const { return measuring_; }

  struct Counters {
    std::uint64_t messages = 0;            // well-formed messages received (checksum right)
    std::uint64_t checksum_failures = 0;   // messages dropped for their checksum
    std::uint64_t garbage_bytes = 0;       // bytes skipped while hunting for FA FF
    std::uint64_t errors_sent = 0;         // Error (0x42) answers
    std::uint64_t samples_sent = 0;        // MTData2 messages
  };
  const Counters& counters() const { return counters_; }

 private:
  struct OutputEntry {
    std::uint16_t data_id = 0;
    std::uint16_t frequency = 0;
  };
  void Parse(std::vector<std::uint8_t>& out);
  void Handle(std::uint8_t mid, const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out);
  void HandleSetOutputConfiguration(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out);
  void Send(std::uint8_t mid, const std::vector<std::uint8_t>& data, std::vector<std::uint8_t>& out) const;
  void SendError(std::uint8_t code, std::vector<std::uint8_t>& out);
  std::vector<std::uint8_t> ConfigurationData() const;
  std::vector<std::uint8_t> OutputConfigurationData() const;
  bool Configured(std::uint16_t data_id) const;
  std::size_t SampleDataBytes() const;

  MtiDeviceParams params_;
  std::uint16_t rate_hz_ = 0;            // imu_rate_hz as sent in SetOutputConfiguration
  bool measuring_ = false;
  std::uint16_t packet_counter_ = 0;
  std::vector<OutputEntry> output_;      // the accepted output configuration, as sent
  std::vector<std::uint8_t> rx_;         // bytes received, not yet parsed
  Counters counters_;
};

}  // namespace waco::emulator
