// waco bench hil: what the wire costs. Decode time of the drivers' codecs on
// packets the emulator encoded from a simulated revolution and IMU stream, and
// a live run of the device emulator (in this process, on its own thread, paced
// to the wall clock) read back over loopback: the emulator's CPU per simulated
// second, the latency from a reading's measurement time (due on the wall clock
// at started_at + t / rate) to its arrival, and the packets lost.

#include <chrono>
#include <cmath>
#include <thread>

#include "waco/common/data_path.hpp"
#include "waco/common/posix_io.hpp"
#include "waco/common/stats.hpp"
#include "waco/drivers/vlp16/vlp16_protocol.hpp"
#include "waco/drivers/xsens/xbus_protocol.hpp"
#include "waco/emulator/emulator.hpp"
#include "waco/emulator/mti_device.hpp"
#include "waco/emulator/vlp16_emitter.hpp"
#include "waco/runner/bench.hpp"
#include "waco/runner/hil.hpp"
#include "waco/runner/world.hpp"

namespace waco::runner {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;
namespace xs = drivers::xsens;
namespace vl = drivers::vlp16;

constexpr int kDecodeRepeats = 20;
constexpr int kImuMessages = 2000;
constexpr double kVlp16ClockOffset_s = 3590.0, kMtiClockOffset_s = 86390.0;

double UsPer(Clock::time_point t0, std::size_t n) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / static_cast<double>(n);
}

// Packets of one simulated revolution in the hall, as the emulator sends them.
std::vector<emulator::Vlp16Packet> HallPackets(const World& w) {
  sim::Vlp16Params vp;
  vp.firing_period_s = 55.296e-6;
  sim::Vlp16Model lidar(vp);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 6.0, 4.0, 1.1;
  hal::LidarScan scan = lidar.Revolution(0.0, T, *w.as_built, nullptr);
  emulator::Vlp16Emitter emitter(emulator::Vlp16EmitterParams{});
  std::vector<emulator::Vlp16Packet> packets;
  emitter.Feed(scan, lidar.FiringsPerRevolution(), 1.0, packets);
  return packets;
}

json DecodeFigures(const World& w) {
  const auto packets = HallPackets(w);
  std::vector<vl::FiringPoint> points;
  std::vector<double> per_packet_us;
  for (int r = 0; r < kDecodeRepeats; ++r) {
    const auto t0 = Clock::now();
    for (const auto& p : packets) {
      vl::DataPacket d;
      if (vl::DecodeDataPacket(p.data(), p.size(), &d) != vl::DecodeStatus::kOk) continue;
      points.clear();
      vl::PacketToPoints(d, points);
    }
    per_packet_us.push_back(UsPer(t0, packets.size()));
  }
  // The MTi stream at the configured outputs, decoded message by message.
  emulator::MtiDevice mti(emulator::MtiDeviceParams{});
  std::vector<std::uint8_t> bytes;
  for (const auto& cmd : {xs::EncodeGoToConfig(), xs::EncodeGoToMeasurement()}) mti.OnBytes(cmd.data(), cmd.size(), bytes);
  bytes.clear();
  for (int i = 0; i < kImuMessages; ++i) {
    hal::ImuSample s;
    s.t_s = i / 250.0;
    s.specific_force_mps2 = {0.01 * i, 0.0, 9.81};
    mti.OnSample(s, bytes);
  }
  std::vector<double> per_message_us;
  std::size_t decoded = 0;
  for (int r = 0; r < kDecodeRepeats; ++r) {
    xs::XbusParser parser;
    const auto t0 = Clock::now();
    parser.Feed(bytes.data(), bytes.size());
    xs::Message m;
    decoded = 0;
    while (parser.Next(m))
      if (m.mid == xs::kMtData2 && xs::DecodeMtData2(m)) ++decoded;
    per_message_us.push_back(UsPer(t0, std::max<std::size_t>(decoded, 1)));
  }
  return {{"vlp16_packet_decode_us", common::Median(per_packet_us)},
          {"vlp16_packets_per_revolution", packets.size()},
          {"mtdata2_decode_us", common::Median(per_message_us)},
          {"mtdata2_messages", decoded}};
}

// The IMU's handshake by hand (the bench reads the raw stream to know each
// sample's simulated time from its SampleTimeFine).
bool StartImu(common::Stream& line) {
  for (const auto& cmd : {xs::EncodeGoToConfig(), xs::EncodeGoToMeasurement()}) {
    if (!line.WriteAll(cmd.data(), cmd.size())) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

struct LiveFigures {
  std::vector<double> imu_latency_ms, lidar_latency_ms;
  std::uint64_t packets = 0, packets_lost = 0, imu_messages = 0;
};

void ReadLive(common::UdpSocket& lidar, common::Stream& imu, std::int64_t t0_ns, double rate, double until_s,
              LiveFigures& f) {
  auto due_ms = [&](double t_sim, Clock::time_point arrival) {
    const double arrival_ns = static_cast<double>(arrival.time_since_epoch().count());
    return 1e-6 * (arrival_ns - static_cast<double>(t0_ns)) - 1e3 * t_sim / rate;
  };
  std::vector<std::uint8_t> buf(2048);
  xs::XbusParser parser;
  std::optional<double> last_ts;
  const auto end = Clock::now() + std::chrono::duration<double>(until_s);
  while (Clock::now() < end) {
    const long n = lidar.Receive(buf.data(), buf.size(), 0.001);
    const auto now = Clock::now();
    vl::DataPacket d;
    if (n > 0 && vl::DecodeDataPacket(buf.data(), static_cast<std::size_t>(n), &d) == vl::DecodeStatus::kOk) {
      ++f.packets;
      const double ts = std::fmod(d.timestamp_us * 1e-6 - kVlp16ClockOffset_s + 3600.0, 3600.0);
      if (last_ts && ts - *last_ts > 1.5 * vl::kPacketPeriod_s)
        f.packets_lost += static_cast<std::uint64_t>(std::llround((ts - *last_ts) / vl::kPacketPeriod_s) - 1);
      last_ts = ts;
      f.lidar_latency_ms.push_back(due_ms(ts + vl::kLastFiringOffset_s, now));
    }
    const long m = imu.Read(buf.data(), buf.size(), 0.0);
    if (m > 0) parser.Feed(buf.data(), static_cast<std::size_t>(m));
    xs::Message msg;
    while (parser.Next(msg)) {
      const auto s = msg.mid == xs::kMtData2 ? xs::DecodeMtData2(msg) : std::nullopt;
      if (!s || !s->sample_time_fine) continue;
      ++f.imu_messages;
      const double t = std::fmod(*s->sample_time_fine * 1e-4 - kMtiClockOffset_s + 86400.0, 86400.0);
      f.imu_latency_ms.push_back(due_ms(t, now));
    }
  }
}

json LiveFiguresJson(const Scenario& s, double seconds) {
  common::UdpSocket lidar = common::UdpSocket::Bind({"127.0.0.1", 0});
  emulator::EmulatorParams p;
  p.endpoints.vlp16_data = {"127.0.0.1", lidar.port()};
  p.endpoints.vlp16_position = {"127.0.0.1", common::UdpSocket::Bind({"127.0.0.1", 0}).port()};
  p.endpoints.arm_state = {"127.0.0.1", common::UdpSocket::Bind({"127.0.0.1", 0}).port()};
  p.wait_for_truth = false;
  p.duration_s = seconds + 1.0;
  const World world = LoadWorld(s);
  sim::SimRobot sim(world.robot, world.drives, world.as_built, HilSimParams(s.sim), s.start, s.seed);
  sim.Configure();
  emulator::Emulator emu(sim, p);
  common::Stream imu = common::OpenSerial(emu.Ready()["imu_pty"]["path"].get<std::string>(), 921600);
  emulator::EmulatorStats stats;
  std::thread run([&] { stats = emu.Run(); });
  while (emu.started_at_ns() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  StartImu(imu);
  LiveFigures f;
  ReadLive(lidar, imu, emu.started_at_ns(), p.rate, seconds, f);
  emu.Stop();
  run.join();
  auto pct = [](const std::vector<double>& v) {
    return json{{"median", common::Median(v)}, {"p99", common::Percentile(v, 0.99)}, {"max", common::Max(v)}};
  };
  return {{"emulator", stats.ToJson()},
          {"emulator_cpu_ms_per_sim_s", stats.sim_time_s > 0 ? 1e3 * stats.cpu_s / stats.sim_time_s : 0.0},
          {"latency_ms_median", common::Median(f.lidar_latency_ms)},
          {"latency_ms_p99", common::Percentile(f.lidar_latency_ms, 0.99)},
          {"lidar_latency_ms", pct(f.lidar_latency_ms)},
          {"imu_latency_ms", pct(f.imu_latency_ms)},
          {"packets", f.packets},
          {"packets_lost", f.packets_lost},
          {"imu_messages", f.imu_messages},
          {"live_seconds", seconds}};
}

}  // namespace

json BenchHil(const BenchOptions& opt) {
  const Scenario s = LoadScenario(common::DataPath("scenarios/e2e_short.yaml"));
  json r = DecodeFigures(LoadWorld(s));
  r["live"] = LiveFiguresJson(s, opt.sim_seconds);
  for (const char* k : {"latency_ms_median", "latency_ms_p99", "packets_lost", "emulator_cpu_ms_per_sim_s"})
    r[k] = r["live"][k];
  r["latency_definition"] =
      "VLP-16 data packet: arrival minus the wall-clock moment its last firing was due (emulator start + t / rate)";
  return r;
}

}  // namespace waco::runner
