// Writes the seed corpora of the device-decoder fuzz targets (vlp16_packet,
// xbus_stream, roboteq_line, laser_head_line, arm_bridge_frame, line_splitter)
// into tests/fuzz/corpus/: the bytes the device emulator (sim/emulator, the
// devices' wire protocols as docs/hil_wire.md fixes them) sends when the
// drivers' own encoders talk to it. Built in the main tree on request only:
//
//   scripts/build.sh fuzz_make_device_seeds && build/tests/fuzz/fuzz_make_device_seeds tests/fuzz/corpus
//
// Deterministic (no clock, no randomness): running it again writes the same bytes.

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "waco/drivers/roboteq/roboteq_protocol.hpp"
#include "waco/drivers/laser_head/laser_head_protocol.hpp"
#include "waco/drivers/xsens/xbus_protocol.hpp"
#include "waco/emulator/arm_bridge_device.hpp"
#include "waco/emulator/laser_head_device.hpp"
#include "waco/emulator/mti_device.hpp"
#include "waco/emulator/roboteq_device.hpp"
#include "waco/emulator/vlp16_emitter.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;
namespace em = waco::emulator;
namespace hal = waco::hal;

// The targets that read a stream in pieces take the read size from byte 0
// (xbus_stream) or the maximum line length and read size from bytes 0 and 1
// (line_splitter); these are the values the seeds carry.
constexpr std::uint8_t kSeedReadSize = 7;
constexpr std::uint8_t kSeedMaxLineLength = 63;   // a maximum of 64 (1 + byte % 64)

std::string g_corpus;

void Write(const std::string& target, const std::string& name, const Bytes& bytes) {
  const std::string path = g_corpus + "/" + target + "/" + name;
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
  std::cout << path << ": " << bytes.size() << " bytes\n";
}

Bytes Prefixed(std::initializer_list<std::uint8_t> prefix, const Bytes& stream) {
  Bytes b(prefix);
  b.insert(b.end(), stream.begin(), stream.end());
  return b;
}

Bytes AsBytes(const std::string& s) { return Bytes(s.begin(), s.end()); }

// Three packets of a sweep with a return on every laser of every firing, the
// range growing with the firing, and the sweep's first position packet.
void VlpSeeds() {
  constexpr int kFiringsPerRevolution = 1808;   // 10 Hz at 55.296 us
  constexpr int kPackets = 3;
  const em::Vlp16EmitterParams params;
  em::Vlp16Emitter emitter(params);
  hal::LidarScan sweep;
  sweep.t_end_s = (kFiringsPerRevolution - 1) * params.firing_period_s;
  for (int k = 0; k < 24 * kPackets; ++k) {
    for (int laser = 0; laser < 16; ++laser) {
      hal::LidarPoint p;
      const double range_m = 2.0 + 0.05 * k + 0.01 * laser;
      const double azimuth = 2.0 * M_PI * params.rate_hz * k * params.firing_period_s;
      p.x_m = static_cast<float>(range_m * std::cos(azimuth));
      p.y_m = static_cast<float>(-range_m * std::sin(azimuth));
      p.intensity = static_cast<float>(10 * laser);
      p.t_offset_s = static_cast<float>(k * params.firing_period_s + laser * params.laser_spacing_s);
      p.ring = static_cast<std::uint8_t>(laser % 2 == 0 ? laser / 2 : 8 + laser / 2);
      sweep.points.push_back(p);
    }
  }
  std::vector<em::Vlp16Packet> packets;
  emitter.Feed(sweep, kFiringsPerRevolution, (24 * kPackets) * params.firing_period_s, packets);
  if (packets.size() < kPackets) throw std::runtime_error("the emulator emitted too few VLP-16 packets");
  Write("vlp16_packet", "data_packet.bin", Bytes(packets[0].begin(), packets[0].end()));
  Bytes three;
  for (int i = 0; i < kPackets; ++i) three.insert(three.end(), packets[i].begin(), packets[i].end());
  Write("vlp16_packet", "three_data_packets.bin", three);
  const em::Vlp16PositionPacket position = emitter.PositionPacket(0.0);
  Write("vlp16_packet", "position_packet.bin", Bytes(position.begin(), position.end()));
}

// The MTi's answers to the driver's configuration sequence, then samples.
void MtiSeeds() {
  namespace x = waco::drivers::xsens;
  em::MtiDevice device(em::MtiDeviceParams{});
  const std::uint16_t rate_hz = 250;
  const std::vector<x::OutputConfig> outputs = {{x::kPacketCounterId, x::kFrequencyEverySample},
                                                {x::kSampleTimeFineId, x::kFrequencyEverySample},
                                                {x::kAccelerationId, rate_hz},
                                                {x::kRateOfTurnId, rate_hz},
                                                {x::kStatusWordId, rate_hz}};
  Bytes answers;
  for (const Bytes& command : {x::EncodeGoToConfig(), x::EncodeReqDid(), x::EncodeSetOutputConfiguration(outputs),
                               x::EncodeReqConfiguration(), x::EncodeGoToMeasurement()})
    device.OnBytes(command.data(), command.size(), answers);
  Write("xbus_stream", "configuration_answers.bin", Prefixed({kSeedReadSize}, answers));
  Bytes samples;
  for (int i = 0; i < 4; ++i) {
    hal::ImuSample s;
    s.t_s = i / static_cast<double>(rate_hz);
    s.specific_force_mps2 = {0.1 * i, -0.05, 9.81};
    s.angular_velocity_radps = {0.01, 0.02 * i, -0.3};
    device.OnSample(s, samples);
  }
  Write("xbus_stream", "mtdata2_samples.bin", Prefixed({kSeedReadSize}, samples));
}

// The controller's answers (echo on, then off) to what the base driver sends.
Bytes RoboteqStream() {
  namespace rq = waco::drivers::roboteq;
  em::RoboteqDevice device(em::RoboteqDeviceParams{});
  device.SetState({1200, -1180, 1195, -1202}, {1.5, -1.4, 1.5, -1.4});
  Bytes out;
  double t_s = 0.0;
  for (const std::string& line :
       {rq::FormatFaultQuery(), rq::FormatEchoOff(), rq::FormatWatchdog(0.2), rq::FormatMotorCommand(rq::kLeftChannel, 500),
        rq::FormatMotorCommand(rq::kRightChannel, -480), rq::FormatEncoderQuery(), rq::FormatFaultQuery(),
        std::string("?FID\r"), std::string("?S\r")}) {
    device.OnBytes(reinterpret_cast<const std::uint8_t*>(line.data()), line.size(), t_s, out);
    t_s += 0.01;
  }
  return out;
}

// The head's answers to measure requests of all three sensors (one without a
// return) and a stop.
Bytes LaserHeadStream() {
  namespace lh = waco::drivers::laser_head;
  em::LaserHeadDevice device;
  Bytes out;
  const std::string requests = lh::FormatMeasure(0) + lh::FormatMeasure(1) + lh::FormatMeasure(2);
  device.OnBytes(reinterpret_cast<const std::uint8_t*>(requests.data()), requests.size(), out);
  constexpr std::uint32_t kTriggerId = 1;
  device.Bind(device.TakeRequests(), kTriggerId);
  hal::LaserDistanceReading reading;
  reading.trigger_id = kTriggerId;
  reading.range_m = {1.7021, std::nullopt, 4.0005};
  device.OnReading(reading, out);
  const std::string stop = lh::FormatStop(1);
  device.OnBytes(reinterpret_cast<const std::uint8_t*>(stop.data()), stop.size(), out);
  return out;
}

void ArmSeeds() {
  em::ArmBridgeDevice device(em::ArmBridgeDeviceParams{});
  hal::ArmJointState s;
  s.t_s = 12.5;
  s.position_rad = {0.1, -1.2, 2.3, -0.4, 1.5, -2.6};
  s.velocity_radps = {0.01, 0.0, -0.02, 0.0, 0.03, 0.0};
  s.torque_Nm = {1.0, 20.0, -8.0, 0.5, 0.2, 0.1};
  const em::ArmBridgeDevice::StateFrame position = device.EncodeState(s);
  Write("arm_bridge_frame", "state_position_mode.bin", Bytes(position.begin(), position.end()));
  s.position_mode = false;
  s.t_s = 12.51;
  const em::ArmBridgeDevice::StateFrame torque = device.EncodeState(s);
  Write("arm_bridge_frame", "state_torque_mode.bin", Bytes(torque.begin(), torque.end()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " CORPUS_DIR (tests/fuzz/corpus)\n";
    return 2;
  }
  g_corpus = argv[1];
  try {
    VlpSeeds();
    MtiSeeds();
    const Bytes roboteq = RoboteqStream(), laser = LaserHeadStream();
    Write("roboteq_line", "answers.txt", roboteq);
    Write("laser_head_line", "answers.txt", laser);
    Write("line_splitter", "roboteq_answers.bin", Prefixed({kSeedMaxLineLength, kSeedReadSize}, roboteq));
    Write("line_splitter", "laser_head_answers.bin", Prefixed({kSeedMaxLineLength, kSeedReadSize}, laser));
    ArmSeeds();
  } catch (const std::exception& e) {
    std::cerr << "fuzz_make_device_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
