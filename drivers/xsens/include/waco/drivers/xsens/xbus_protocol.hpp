#pragma once
// The Xsens MT binary protocol ("Xbus") as docs/hil_wire.md fixes it for the
// MTi-100: pure functions and a byte-stream parser, no I/O, no clock. The
// driver (mti_driver.hpp) is a thin thread around them; a benchmark can time
// them alone.
//
// Message: FA (preamble) FF (bus id) MID LEN DATA CS. LEN 0..254 is the data
// length; LEN = 0xFF means a 2-byte big-endian extended length follows. The
// checksum makes the sum of every byte after FA (CS included) 0 mod 256. All
// numbers are big-endian; floats are IEEE-754 float32.
//
// Threads: the free functions are reentrant; one XbusParser belongs to one thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace waco::drivers::xsens {

// --- framing --------------------------------------------------------------------
inline constexpr std::uint8_t kPreamble = 0xFA;
inline constexpr std::uint8_t kBusId = 0xFF;
inline constexpr std::uint8_t kExtendedLengthMarker = 0xFF;   // in LEN: 2 length bytes follow
inline constexpr std::size_t kMaxStandardDataLength = 254;
inline constexpr std::size_t kStandardHeaderBytes = 4;       // FA FF MID LEN
inline constexpr std::size_t kExtendedHeaderBytes = 6;       // FA FF MID FF LENH LENL
inline constexpr std::size_t kChecksumBytes = 1;
// Not in the contract: the MT protocol's largest message (extended length up to
// 2048 data bytes). A longer claimed length is taken for garbage.
inline constexpr std::size_t kDefaultMaxDataLength = 2048;

// --- message ids (device answers a command with MID + 1, or with kError) --------
inline constexpr std::uint8_t kReqDid = 0x00;
inline constexpr std::uint8_t kDeviceId = 0x01;
inline constexpr std::uint8_t kReqConfiguration = 0x0C;
inline constexpr std::uint8_t kConfiguration = 0x0D;
inline constexpr std::uint8_t kGoToMeasurement = 0x10;
inline constexpr std::uint8_t kGoToMeasurementAck = 0x11;
inline constexpr std::uint8_t kReqFwRev = 0x12;
inline constexpr std::uint8_t kFwRev = 0x13;
inline constexpr std::uint8_t kReqProductCode = 0x1C;
inline constexpr std::uint8_t kProductCode = 0x1D;
inline constexpr std::uint8_t kGoToConfig = 0x30;
inline constexpr std::uint8_t kGoToConfigAck = 0x31;
inline constexpr std::uint8_t kMtData2 = 0x36;
inline constexpr std::uint8_t kWakeUp = 0x3E;
inline constexpr std::uint8_t kWakeUpAck = 0x3F;
inline constexpr std::uint8_t kReset = 0x40;
inline constexpr std::uint8_t kResetAck = 0x41;
inline constexpr std::uint8_t kError = 0x42;
inline constexpr std::uint8_t kSetOutputConfiguration = 0xC0;
inline constexpr std::uint8_t kSetOutputConfigurationAck = 0xC1;

// The acknowledge of a command: MID + 1.
constexpr std::uint8_t AckOf(std::uint8_t command_mid) { return static_cast<std::uint8_t>(command_mid + 1); }
// "GoToConfig (0x30)", "MID 0x57" for ids this file does not name.
std::string MidName(std::uint8_t mid);

// --- Error (0x42) codes the contract names ---------------------------------------
inline constexpr std::uint8_t kErrorInvalidMessage = 0x04;     // unknown MID
inline constexpr std::uint8_t kErrorInvalidParameter = 0x21;   // refused data id or frequency
// "0x21 (invalid parameter)", "0x17" for codes the contract does not name.
std::string ErrorCodeName(std::uint8_t code);

// --- MTData2 data ids and their sizes --------------------------------------------
inline constexpr std::uint16_t kPacketCounterId = 0x1020;    // uint16, wraps at 65536
inline constexpr std::uint16_t kSampleTimeFineId = 0x1060;   // uint32, 10 kHz ticks, wraps after a day
inline constexpr std::uint16_t kAccelerationId = 0x4020;     // 3 x float32, m/s^2, sensor frame
inline constexpr std::uint16_t kRateOfTurnId = 0x8020;       // 3 x float32, rad/s, sensor frame
inline constexpr std::uint16_t kStatusWordId = 0xE020;       // uint32
inline constexpr std::uint8_t kPacketCounterSize = 2;
inline constexpr std::uint8_t kSampleTimeFineSize = 4;
inline constexpr std::uint8_t kVector3Float32Size = 12;
inline constexpr std::uint8_t kStatusWordSize = 4;
inline constexpr std::size_t kMtData2PacketHeaderBytes = 3;   // data id (2) + size (1)

// SampleTimeFine: 10 kHz ticks, wrapping after one day.
inline constexpr double kSampleTimeFineHz = 10000.0;
inline constexpr std::uint32_t kSampleTimeFineWrapTicks = 864000000;
inline constexpr double kSampleTimeFineWrapS = kSampleTimeFineWrapTicks / kSampleTimeFineHz;   // 86400 s
constexpr double SampleTimeFineToSeconds(std::uint32_t ticks) { return ticks / kSampleTimeFineHz; }

// StatusWord bits.
inline constexpr std::uint32_t kStatusSelfTestOk = 1u << 0;
inline constexpr std::uint32_t kStatusFilterValid = 1u << 1;
inline constexpr int kStatusAccClippingFirstBit = 8;    // bits 8, 9, 10: x, y, z
inline constexpr int kStatusGyrClippingFirstBit = 11;   // bits 11, 12, 13: x, y, z
inline constexpr std::uint32_t kStatusAccClippingMask = 0x7u << kStatusAccClippingFirstBit;
inline constexpr std::uint32_t kStatusGyrClippingMask = 0x7u << kStatusGyrClippingFirstBit;
// What is wrong in a status word, "" when nothing: "self-test failed",
// "accelerometer clipping on x, z", "gyroscope clipping on y", joined by "; ",
// followed by the word in hex. The filter-valid bit is not checked: Waco
// configures no filter outputs.
std::string DescribeStatusFault(std::uint32_t status_word);

// SetOutputConfiguration frequency meaning "with every sample".
inline constexpr std::uint16_t kFrequencyEverySample = 0xFFFF;

// --- messages ---------------------------------------------------------------------
struct Message {
  std::uint8_t mid = 0;
  std::vector<std::uint8_t> data;
};

// The bytes of a message: standard length up to 254 data bytes, extended above.
// Throws std::invalid_argument when `n` exceeds 65535.
std::vector<std::uint8_t> EncodeMessage(std::uint8_t mid, const std::uint8_t* data, std::size_t n);
std::vector<std::uint8_t> EncodeMessage(std::uint8_t mid, const std::vector<std::uint8_t>& data = {});

// One entry of SetOutputConfiguration: a data id and its output frequency in Hz
// (kFrequencyEverySample: with every sample).
struct OutputConfig {
  std::uint16_t data_id = 0;
  std::uint16_t frequency_hz = 0;
  bool operator==(const OutputConfig& o) const { return data_id == o.data_id && frequency_hz == o.frequency_hz; }
};

// The driver's commands, each a complete message (GoToConfig is FA FF 30 00 D1).
std::vector<std::uint8_t> EncodeGoToConfig();
std::vector<std::uint8_t> EncodeReqDid();
std::vector<std::uint8_t> EncodeSetOutputConfiguration(const std::vector<OutputConfig>& outputs);
std::vector<std::uint8_t> EncodeReqConfiguration();
std::vector<std::uint8_t> EncodeGoToMeasurement();

// --- decoding answers (nullopt: not that message, or malformed) -------------------
// The code byte of an Error (0x42) message.
std::optional<std::uint8_t> DecodeError(const Message& m);
// The 4-byte device id of a DeviceID (0x01) message.
std::optional<std::uint32_t> DecodeDeviceId(const Message& m);
// The (data id, frequency) list of a SetOutputConfiguration acknowledge (0xC1).
std::optional<std::vector<OutputConfig>> DecodeOutputConfiguration(const Message& m);

// Configuration (0x0D), the legacy 118-byte layout (docs/hil_wire.md); the fields
// a driver logs. Offsets: master device id 0, sampling period 4, output skip
// factor 6, number of devices 96, device id 98.
inline constexpr std::size_t kConfigurationBytes = 118;
inline constexpr double kSamplingPeriodTickHz = 115200.0;   // sampling period unit: 1/115200 s
struct Configuration {
  std::uint32_t master_device_id = 0;
  std::uint16_t sampling_period_ticks = 0;   // in 1/115200 s
  std::uint16_t output_skip_factor = 0;
  std::uint16_t number_of_devices = 0;
  std::uint32_t device_id = 0;
  double sampling_period_s() const { return sampling_period_ticks / kSamplingPeriodTickHz; }
};
std::optional<Configuration> DecodeConfiguration(const Message& m);

// --- MTData2 (0x36) ----------------------------------------------------------------
// The packets Waco configures; a field is set when its packet was in the message.
struct MtData2 {
  std::optional<std::uint16_t> packet_counter;
  std::optional<std::uint32_t> sample_time_fine;                 // 10 kHz ticks
  std::optional<std::array<float, 3>> acceleration_mps2;         // sensor frame
  std::optional<std::array<float, 3>> rate_of_turn_radps;        // sensor frame
  std::optional<std::uint32_t> status_word;
  int unknown_packets = 0;                                       // skipped by their size byte
};

// Decodes the data of an MTData2 message: a sequence of (data id uint16, size
// uint8, data). Packets with other ids (or other number formats / frames of the
// same quantity) are skipped by their size. Returns nullopt when malformed: a
// packet running past the end, trailing bytes shorter than a packet header, or a
// known id with a size other than its contract size.
std::optional<MtData2> DecodeMtData2(const std::uint8_t* data, std::size_t n);
inline std::optional<MtData2> DecodeMtData2(const Message& m) { return DecodeMtData2(m.data.data(), m.data.size()); }

// --- streaming parser ---------------------------------------------------------------
// Feed arbitrary chunks of a byte stream; Next() yields each complete message
// whose checksum is right, in order. Bytes before a preamble FA FF are skipped;
// a message with a wrong checksum, a wrong bus id or a claimed length above
// max_data_length is taken for garbage: its FA is skipped and the search for the
// next FA FF starts one byte later (so a real message hidden behind garbage is
// found). A message cut across feeds waits for the rest.
struct XbusParserStats {
  std::uint64_t messages = 0;            // delivered by Next()
  std::uint64_t checksum_failures = 0;   // complete frames whose checksum was wrong
  std::uint64_t oversize_lengths = 0;    // frames claiming more than max_data_length
  std::uint64_t skipped_bytes = 0;       // bytes that were not part of a delivered message
};

class XbusParser {
 public:
  struct Params {
    std::size_t max_data_length = kDefaultMaxDataLength;
    void Validate() const;   // 1 <= max_data_length <= 65535
  };
  XbusParser() : XbusParser(Params{}) {}
  explicit XbusParser(const Params& params);

  // Appends `n` bytes to the parser's buffer.
  void Feed(const std::uint8_t* bytes, std::size_t n);
  // The next complete message into `out` (its data's capacity is reused); false
  // when the buffer holds no complete message (yet).
  bool Next(Message& out);
  // Forgets buffered bytes (the statistics stay).
  void Reset();

  const XbusParserStats& stats() const { return stats_; }
  std::size_t buffered_bytes() const { return buf_.size() - head_; }

 private:
  void Skip(std::size_t n);
  Params params_;
  std::vector<std::uint8_t> buf_;
  std::size_t head_ = 0;   // first unconsumed byte of buf_
  XbusParserStats stats_;
};

}  // namespace waco::drivers::xsens
