#include "waco/emulator/emulator.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <map>
#include <optional>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "waco/common/config.hpp"
#include "waco/common/cpu_time.hpp"
#include "waco/emulator/arm_bridge_device.hpp"
#include "waco/emulator/laser_head_device.hpp"
#include "waco/emulator/mti_device.hpp"
#include "waco/emulator/roboteq_device.hpp"
#include "waco/emulator/truth_stream.hpp"
#include "waco/emulator/vlp16_emitter.hpp"

namespace waco::emulator {

using nlohmann::json;
using SteadyClock = std::chrono::steady_clock;

namespace {
constexpr double kPositionPacketPeriod_s = 1.0;   // the VLP-16's GPS/PPS status, once a second
constexpr double kClearancePeriod_s = 0.1;        // how often falling clearances are sent
constexpr std::size_t kReadChunk = 4096;
constexpr int kCrashExitCode = 70;                 // EX_SOFTWARE: the injected crash
}  // namespace

void EmulatorParams::Validate() const {
  common::RequirePositive(rate, "rate");
  common::RequireInRange(max_catch_up, 1.0, 10.0, "max_catch_up");
  common::RequirePositive(duration_s, "duration_s");
  common::RequireNonNegative(vlp16_clock_offset_s, "vlp16_clock_offset_s");
  common::RequireNonNegative(mti_clock_offset_s, "mti_clock_offset_s");
  common::RequirePositive(max_wheel_speed_radps, "max_wheel_speed_radps");
  common::RequireNonNegative(base_watchdog_s, "base_watchdog_s");
  common::RequirePositive(arm_command_timeout_s, "arm_command_timeout_s");
  common::RequirePositive(truth_connect_timeout_s, "truth_connect_timeout_s");
  for (const auto& c : cuts) common::RequireNonNegative(c.t_s, "cuts[].t_s");
}

json EmulatorStats::ToJson() const {
  return {{"sim_time_s", sim_time_s},
          {"wall_s", wall_s},
          {"cpu_s", cpu_s},
          {"cpu_ms_per_sim_s", sim_time_s > 0 ? 1e3 * cpu_s / sim_time_s : 0.0},
          {"max_lateness_ms", 1e3 * max_lateness_s},
          {"steps", steps},
          {"vlp16_packets", vlp16_packets},
          {"mti_messages", mti_messages},
          {"arm_states", arm_states},
          {"arm_commands", arm_commands},
          {"serial_bytes_in", serial_bytes_in},
          {"send_failures", send_failures},
          {"end_reason", end_reason}};
}

struct Emulator::Impl {
  Impl(sim::SimRobot& s, const EmulatorParams& p);
  bool Cut(hal::Device d, double t) const;
  void ServeSerial(common::PseudoTerminal& pty, const std::function<void(const std::uint8_t*, std::size_t)>& in);
  void Send(common::PseudoTerminal& pty, std::vector<std::uint8_t>& bytes);
  void ServeInputs(double t);
  void ApplyCommands(double t);
  void Publish(double t, const sim::GroundTruth& g);
  void PublishLidar(const hal::Readings& r, double t);
  bool SendTruth(double t, const sim::GroundTruth& g);

  sim::SimRobot& sim;
  EmulatorParams p;
  common::UdpSocket vlp16_tx, arm_sock;
  common::PseudoTerminal imu_pty, base_pty, laser_pty;
  common::TcpListener truth_listener;
  common::Stream truth;
  Vlp16Emitter vlp16;
  MtiDevice mti;
  RoboteqDevice base;
  LaserHeadDevice head;
  ArmBridgeDevice arm;
  std::optional<hal::ArmJointState> last_arm;
  std::vector<std::uint8_t> out;
  std::vector<Vlp16Packet> packets;
  hal::Readings readings;
  std::string truth_buffer;
  std::size_t dots_sent = 0, contacts_sent = 0;
  std::map<std::string, double> clearance_sent;
  int warnings_sent = 0;
  double next_position_s = 0.0, next_clearance_s = 0.0;
  EmulatorStats stats;
};

Emulator::Impl::Impl(sim::SimRobot& s, const EmulatorParams& params)
    : sim(s),
      p(params),
      vlp16_tx(common::UdpSocket::Unbound()),
      arm_sock(common::UdpSocket::Bind(params.endpoints.arm_cmd)),
      imu_pty(common::PseudoTerminal::Open(params.endpoints.imu_link)),
      base_pty(common::PseudoTerminal::Open(params.endpoints.base_link)),
      laser_pty(common::PseudoTerminal::Open(params.endpoints.laser_link)),
      truth_listener(common::TcpListener::Bind(params.endpoints.truth)),
      vlp16([&] {
        Vlp16EmitterParams v;
        const auto& lidar = s.Info();
        v.rate_hz = lidar.lidar_rate_hz;
        v.clock_offset_s = params.vlp16_clock_offset_s;
        return v;
      }()),
      mti([&] {
        MtiDeviceParams m;
        m.imu_rate_hz = s.Info().imu_rate_hz;
        m.clock_offset_s = params.mti_clock_offset_s;
        return m;
      }()),
      base([&] {
        RoboteqDeviceParams b;
        b.max_wheel_speed_radps = params.max_wheel_speed_radps;
        b.watchdog_s = params.base_watchdog_s;
        return b;
      }()),
      arm([&] {
        ArmBridgeDeviceParams a;
        a.command_timeout_s = params.arm_command_timeout_s;
        return a;
      }()) {}

bool Emulator::Impl::Cut(hal::Device d, double t) const {
  for (const auto& c : p.cuts)
    if (c.device == d && t >= c.t_s) return true;
  return false;
}

void Emulator::Impl::Send(common::PseudoTerminal& pty, std::vector<std::uint8_t>& bytes) {
  // Never stall the simulation on a reader that stopped reading: what does not
  // fit into the line's buffer now is dropped (a real serial line loses it too).
  if (!bytes.empty() && !pty.WriteAll(bytes.data(), bytes.size(), 0.0)) ++stats.send_failures;
  bytes.clear();
}

void Emulator::Impl::ServeSerial(common::PseudoTerminal& pty,
                                 const std::function<void(const std::uint8_t*, std::size_t)>& in) {
  std::uint8_t buf[kReadChunk];
  for (;;) {
    const long n = pty.Read(buf, sizeof(buf), 0.0);
    if (n <= 0) return;   // nothing now (or no driver on the line yet)
    stats.serial_bytes_in += static_cast<std::uint64_t>(n);
    in(buf, static_cast<std::size_t>(n));
  }
}

void Emulator::Impl::ServeInputs(double t) {
  ServeSerial(imu_pty, [&](const std::uint8_t* b, std::size_t n) { mti.OnBytes(b, n, out); });
  if (!Cut(hal::Device::kImu, t)) Send(imu_pty, out);
  out.clear();
  ServeSerial(base_pty, [&](const std::uint8_t* b, std::size_t n) { base.OnBytes(b, n, t, out); });
  if (!Cut(hal::Device::kBase, t)) Send(base_pty, out);
  out.clear();
  ServeSerial(laser_pty, [&](const std::uint8_t* b, std::size_t n) { head.OnBytes(b, n, out); });
  if (!Cut(hal::Device::kLaserHead, t)) Send(laser_pty, out);
  out.clear();
  std::uint8_t dgram[512];
  for (;;) {
    const long n = arm_sock.Receive(dgram, sizeof(dgram), 0.0);
    if (n <= 0) break;
    if (arm.OnDatagram(dgram, static_cast<std::size_t>(std::min<long>(n, sizeof(dgram))), t)) ++stats.arm_commands;
  }
}

void Emulator::Impl::ApplyCommands(double t) {
  hal::Commands c;
  c.wheels = base.Command(t);
  if (last_arm) {
    if (auto a = arm.Poll(t, *last_arm)) c.arm = *a;
  }
  if (sim.Write(c) != hal::Status::kOk) {
    // A command the simulated drives refuse (beyond their limits): the devices
    // took it, the drive does not; keep the previous one, as the hardware would.
    spdlog::debug("emulator: simulated drives refused a command: {}", sim.LastError());
  }
  const std::vector<int> asked = head.TakeRequests();
  if (!asked.empty()) {
    std::uint32_t id = 0;
    if (sim.TriggerLaserDistance(id) == hal::Status::kOk) head.Bind(asked, id);
  }
}

void Emulator::Impl::PublishLidar(const hal::Readings& r, double t) {
  const int fpr = sim.LidarFiringsPerRevolution();
  if (fpr <= 0) return;
  packets.clear();
  for (const auto& scan : r.lidar_scans) vlp16.Feed(scan, fpr, t, packets);
  if (const hal::LidarScan* growing = sim.LidarSweepInProgress()) vlp16.Feed(*growing, fpr, t, packets);
  if (Cut(hal::Device::kLidar, t)) return;
  for (const auto& pkt : packets) {
    if (vlp16_tx.SendTo(p.endpoints.vlp16_data, pkt.data(), pkt.size()))
      ++stats.vlp16_packets;
    else
      ++stats.send_failures;
  }
  if (t >= next_position_s) {
    next_position_s = t + kPositionPacketPeriod_s;
    const auto pos = vlp16.PositionPacket(t);
    vlp16_tx.SendTo(p.endpoints.vlp16_position, pos.data(), pos.size());
  }
}

void Emulator::Impl::Publish(double t, const sim::GroundTruth& g) {
  sim.Read(readings);
  for (const auto& s : readings.imu) mti.OnSample(s, out);
  if (!Cut(hal::Device::kImu, t)) {
    stats.mti_messages += readings.imu.size();
    Send(imu_pty, out);
  }
  out.clear();
  if (!readings.wheel_encoders.empty()) {
    std::array<std::int64_t, 4> ticks{};
    for (int i = 0; i < 4; ++i) ticks[i] = readings.wheel_encoders.back().ticks[i];
    base.SetState(ticks, g.wheel_velocity_radps);
  }
  if (readings.arm) {
    last_arm = *readings.arm;
    const auto frame = arm.EncodeState(*readings.arm);
    if (!Cut(hal::Device::kArm, t)) {
      if (arm_sock.SendTo(p.endpoints.arm_state, frame.data(), frame.size()))
        ++stats.arm_states;
      else
        ++stats.send_failures;
    }
  }
  for (const auto& r : readings.laser_distances) head.OnReading(r, out);
  if (!Cut(hal::Device::kLaserHead, t)) Send(laser_pty, out);
  out.clear();
  PublishLidar(readings, t);
}

bool Emulator::Impl::SendTruth(double t, const sim::GroundTruth& g) {
  truth_buffer = EncodeTruth(g);
  const auto& dots = sim.dots();
  for (; dots_sent < dots.size(); ++dots_sent) truth_buffer += EncodeDot(dots[dots_sent]);
  const auto& contacts = sim.contacts();
  for (; contacts_sent < contacts.size(); ++contacts_sent) truth_buffer += EncodeContact(contacts[contacts_sent]);
  if (t >= next_clearance_s) {
    next_clearance_s = t + kClearancePeriod_s;
    for (const auto& [body, d] : sim.min_clearance_m()) {
      auto it = clearance_sent.find(body);
      if (it != clearance_sent.end() && it->second <= d) continue;
      clearance_sent[body] = d;
      truth_buffer += EncodeClearance(body, d);
    }
  }
  if (sim.mujoco_warnings() > warnings_sent) {
    warnings_sent = sim.mujoco_warnings();
    truth_buffer += EncodeWarning("MuJoCo warning");
  }
  return truth.WriteAll(truth_buffer.data(), truth_buffer.size());
}

Emulator::Emulator(sim::SimRobot& sim, const EmulatorParams& params) {
  params.Validate();
  impl_ = std::make_unique<Impl>(sim, params);
}

Emulator::~Emulator() = default;

json Emulator::Ready() const {
  const Impl& m = *impl_;
  const Endpoints& e = m.p.endpoints;
  auto pty = [](const common::PseudoTerminal& t) {
    return json{{"path", t.slave_path()}, {"link", t.symlink()}};
  };
  return {{"ready", true},
          {"vlp16_udp", e.vlp16_data.ToString()},
          {"vlp16_position_udp", e.vlp16_position.ToString()},
          {"imu_pty", pty(m.imu_pty)},
          {"base_pty", pty(m.base_pty)},
          {"laser_pty", pty(m.laser_pty)},
          {"arm_state_udp", e.arm_state.ToString()},
          {"arm_cmd_udp", common::Endpoint{e.arm_cmd.host, m.arm_sock.port()}.ToString()},
          {"truth_tcp", common::Endpoint{e.truth.host, m.truth_listener.port()}.ToString()},
          {"rate", m.p.rate}};
}

EmulatorStats Emulator::Run() {
  Impl& m = *impl_;
  if (m.p.wait_for_truth) {
    const auto deadline = SteadyClock::now() + std::chrono::duration<double>(m.p.truth_connect_timeout_s);
    while (!m.truth.valid() && !stop_.load() && SteadyClock::now() < deadline) m.truth = m.truth_listener.Accept(0.1);
    if (!m.truth.valid()) {
      m.stats.end_reason = stop_.load() ? "stopped" : "no scoring client connected to the truth channel";
      return m.stats;
    }
  }
  if (m.sim.Activate() != hal::Status::kOk) throw std::runtime_error("emulator: " + m.sim.LastError());
  const auto wall0 = SteadyClock::now();
  started_at_ns_.store(std::chrono::duration_cast<std::chrono::nanoseconds>(wall0.time_since_epoch()).count());
  const double cpu0 = common::ThreadCpuMs();
  m.stats.end_reason = "stopped";
  auto last_step = wall0;
  while (!stop_.load()) {
    const double t = m.sim.Now();
    if (t >= m.p.duration_s - 1e-9) {
      m.stats.end_reason = "duration";
      break;
    }
    if (t >= m.p.crash_at_s) {
      spdlog::warn("emulator: crashing on purpose at t = {:.3f} s (crash_at_s)", t);
      std::_Exit(kCrashExitCode);
    }
    // The step that ends at t + dt runs once the wall clock has reached it, so
    // no reading leaves before its measurement time.
    const double t_next = t + m.sim.timestep_s();
    const auto target =
        wall0 + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(t_next / m.p.rate));
    const auto now = SteadyClock::now();
    if (now > target)
      m.stats.max_lateness_s = std::max(m.stats.max_lateness_s, std::chrono::duration<double>(now - target).count());
    // Behind or not, a step takes at least its time at the catch-up rate.
    const auto earliest = last_step + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(
                                          m.sim.timestep_s() / (m.p.rate * m.p.max_catch_up)));
    const auto wake = std::max(target, earliest);
    if (now < wake) std::this_thread::sleep_until(wake);
    last_step = SteadyClock::now();
    m.ServeInputs(t);
    m.ApplyCommands(t);
    m.sim.Step();
    ++m.stats.steps;
    const sim::GroundTruth g = m.sim.Truth();   // once per step: the wheel speeds and the scoring's sample
    m.Publish(m.sim.Now(), g);
    if (m.truth.valid() && !m.SendTruth(m.sim.Now(), g) && m.p.stop_when_truth_closes) {
      m.stats.end_reason = "the scoring client left";
      break;
    }
  }
  m.stats.sim_time_s = m.sim.Now();
  m.stats.wall_s = std::chrono::duration<double>(SteadyClock::now() - wall0).count();
  m.stats.cpu_s = 1e-3 * (common::ThreadCpuMs() - cpu0);
  if (m.truth.valid()) {
    const std::string end = EncodeEnd(m.sim.Now(), m.stats.end_reason);
    m.truth.WriteAll(end.data(), end.size());
  }
  m.sim.Deactivate();
  return m.stats;
}

}  // namespace waco::emulator
