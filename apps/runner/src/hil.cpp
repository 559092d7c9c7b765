#include "waco/runner/hil.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <algorithm>
#include <thread>

#include "waco/common/config.hpp"
#include "waco/common/posix_io.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int) { g_stop.store(true); }

// The VLP-16's real firing-sequence period (manual 63-9243, section 9).
constexpr double kVlp16FiringPeriod_s = 55.296e-6;
constexpr double kEmulatorEndGrace_s = 5.0;
// How long a command may stay in force beyond its 10 ms cycle over the wire:
// the emulator applies it at its next 2 ms physics step, and a manager cycle
// may start up to a period late before the executor skips it (lateness p99
// 3.7 ms alone on the machine, 4.9 ms and a 9.8 ms maximum beside another job).
constexpr double kHilCommandLatency_s = 0.012;
// When a silent (or late) stream counts as lost. The devices' own defaults
// (five IMU or arm samples, 50 ms) assume a host that is never preempted; on
// these 2 cores the emulator and the stack share the CPU with the planner,
// and a 55 ms gap in the arm's frames was seen in a healthy run. 0.15 s still
// lets the stack notice a lost stream within 0.3 s (docs/hil.md).
constexpr double kStaleAfter_s = 0.15;

// The staleness limits of every stream, for hil and hardware alike.
void SetStaleLimits(drivers::HardwareRobotParams& p) {
  p.imu.stale_after_s = kStaleAfter_s;
  p.base.stale_after_s = kStaleAfter_s;
  p.arm.stale_after_s = kStaleAfter_s;
  p.lidar.stale_after_s = std::max(p.lidar.stale_after_s, kStaleAfter_s);
  p.max_reading_age_s = kStaleAfter_s;
}

// A free loopback UDP port (bound, read, released): the drivers bind it at
// Configure, after the emulator was told to send there.
int FreeUdpPort() { return common::UdpSocket::Bind({"127.0.0.1", 0}).port(); }


std::string Text(const json& j, const char* a, const char* b = nullptr) {
  const json& v = b ? j.at(a).at(b) : j.at(a);
  return v.get<std::string>();
}

drivers::HardwareRobotParams HilRobotParams(const Scenario& s, const World& world, const json& ready, int lidar_port,
                                            int arm_state_port) {
  drivers::HardwareRobotParams p;
  p.implementation = "hil";
  p.lidar.data = {"127.0.0.1", lidar_port};
  p.lidar.position.reset();
  p.imu.device_path = Text(ready, "imu_pty", "path");
  p.imu.imu_rate_hz = s.sim.sensors.imu.rate_hz;
  p.base.device_path = Text(ready, "base_pty", "path");
  p.base.max_wheel_speed_radps = world.drives.wheels.max_velocity_radps;
  p.base.encoder_rate_hz = s.sim.sensors.wheel_encoders.rate_hz;
  p.laser_head.device_path = Text(ready, "laser_pty", "path");
  p.arm.state = {"127.0.0.1", arm_state_port};
  p.arm.command = common::Endpoint::Parse(Text(ready, "arm_cmd_udp"), "emulator ready line arm_cmd_udp");
  p.info = sim::WacoHardwareInfo(world.robot, world.drives, s.sim);
  p.info.command_latency_s = kHilCommandLatency_s;
  SetStaleLimits(p);
  return p;
}

std::vector<std::string> EmulatorArgs(const Scenario& s, const HilOptions& o, int lidar_port, int arm_state_port) {
  std::vector<std::string> a = {SelfExecutable(), "emulate", s.file, "--seed", std::to_string(s.seed), "--rate",
                                std::to_string(o.rate), "--vlp16-udp", "127.0.0.1:" + std::to_string(lidar_port),
                                "--vlp16-position-udp", "127.0.0.1:" + std::to_string(FreeUdpPort()),
                                "--arm-state-udp", "127.0.0.1:" + std::to_string(arm_state_port), "--arm-cmd-udp",
                                "127.0.0.1:0", "--truth-tcp", "127.0.0.1:0", "--quiet"};
  for (const auto& ov : s.overrides) {
    a.push_back("--set");
    a.push_back(ov);
  }
  if (std::isfinite(o.crash_at_s)) {
    a.push_back("--crash-at");
    a.push_back(std::to_string(o.crash_at_s));
  }
  for (const auto& c : o.cuts) {
    a.push_back("--cut");
    a.push_back(std::string(hal::ToString(c.device)) + "@" + std::to_string(c.t_s));
  }
  return a;
}

}  // namespace

void InstallStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

bool StopRequested() { return g_stop.load(); }

sim::SimParams HilSimParams(const sim::SimParams& scenario) {
  sim::SimParams p = scenario;
  p.sensors.lidar.firing_period_s = kVlp16FiringPeriod_s;
  p.sensors.wheel_encoders.rate_hz = 1.0 / p.physics.timestep_s;
  p.command_timeout_s = 0.0;
  return p;
}

int Emulate(const Scenario& s, const emulator::EmulatorParams& params) {
  // stdout carries the ready and statistics lines only (a parent reads them
  // from a pipe it does not drain meanwhile): the log goes to stderr.
  const auto level = spdlog::get_level();
  spdlog::set_default_logger(spdlog::stderr_color_mt("emulator"));
  spdlog::set_level(level);
  const World world = LoadWorld(s);
  sim::SimRobot sim(world.robot, world.drives, world.as_built, HilSimParams(s.sim), s.start, s.seed);
  if (sim.Configure() != hal::Status::kOk) throw std::runtime_error("emulator: " + sim.LastError());
  emulator::EmulatorParams p = params;
  p.max_wheel_speed_radps = world.drives.wheels.max_velocity_radps;
  emulator::Emulator emu(sim, p);
  std::cout << emu.Ready().dump() << std::endl;
  std::atomic<bool> done{false};
  std::thread watch([&] {
    while (!done.load()) {
      if (StopRequested()) emu.Stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  emulator::EmulatorStats stats;
  try {
    stats = emu.Run();
  } catch (...) {
    done.store(true);
    watch.join();
    throw;
  }
  done.store(true);
  watch.join();
  std::cout << json{{"emulator", stats.ToJson()}}.dump() << std::endl;
  return 0;
}

HilRig::HilRig(const Scenario& s, const World& world, const HilOptions& o, const std::string& log_dir,
               mcap::Bus* bus) {
  const int lidar_port = FreeUdpPort(), arm_state_port = FreeUdpPort();
  emulator = std::make_unique<ChildProcess>(EmulatorArgs(s, o, lidar_port, arm_state_port));
  const std::string line = emulator->ReadLine(o.ready_timeout_s);
  try {
    ready = json::parse(line);
  } catch (const json::exception& e) {
    throw std::runtime_error("emulator: its ready line is not JSON: '" + line + "'");
  }
  spdlog::info("{}: device emulator (pid {}) ready: {}", s.name, emulator->pid(), ready.dump());
  BringUp(s, world, HilRobotParams(s, world, ready, lidar_port, arm_state_port),
          common::Endpoint::Parse(Text(ready, "truth_tcp"), "emulator truth_tcp"), log_dir, bus);
}

HilRig::HilRig(const Scenario& s, const World& world, const std::string& log_dir, mcap::Bus* bus) {
  const HardwareEndpoints& h = s.hardware;
  if (h.truth_tcp.empty())
    throw common::ConfigError(s.file + ": --robot hardware without hardware.truth_tcp: a run not scored against "
                              "ground truth is not supported yet (give a twin emulator's --truth-tcp endpoint)");
  drivers::HardwareRobotParams p;
  p.implementation = "hardware";
  p.lidar.data = common::Endpoint::Parse(h.lidar_udp, "hardware.lidar_udp");
  p.lidar.source_host = h.lidar_source;
  p.lidar.position.reset();
  p.imu.device_path = h.imu_device;
  p.imu.baud = h.imu_baud;
  p.imu.imu_rate_hz = s.sim.sensors.imu.rate_hz;
  p.base.device_path = h.base_device;
  p.base.baud = h.base_baud;
  p.base.max_wheel_speed_radps = world.drives.wheels.max_velocity_radps;
  p.base.encoder_rate_hz = s.sim.sensors.wheel_encoders.rate_hz;
  p.laser_head.device_path = h.laser_device;
  p.laser_head.baud = h.laser_baud;
  p.arm.state = common::Endpoint::Parse(h.arm_state_udp, "hardware.arm_state_udp");
  p.arm.command = common::Endpoint::Parse(h.arm_cmd_udp, "hardware.arm_cmd_udp");
  p.info = sim::WacoHardwareInfo(world.robot, world.drives, s.sim);
  p.info.command_latency_s = kHilCommandLatency_s;
  SetStaleLimits(p);
  BringUp(s, world, p, common::Endpoint::Parse(h.truth_tcp, "hardware.truth_tcp"), log_dir, bus);
}

void HilRig::BringUp(const Scenario& s, const World& world, const drivers::HardwareRobotParams& p,
                     const common::Endpoint& truth_endpoint, const std::string& log_dir, mcap::Bus* bus) {
  robot = std::make_unique<drivers::HardwareRobot>(p);
  rec = std::make_unique<RecordingRobot>(*robot, s.record, log_dir, bus);
  truth = std::make_unique<HilTruth>(truth_endpoint, world.as_built, *rec, s.sim.physics.timestep_s);
  if (rec->Configure() != hal::Status::kOk) throw std::runtime_error(p.implementation + " robot: " + rec->LastError());
  if (rec->Activate() != hal::Status::kOk) throw std::runtime_error(p.implementation + " robot: " + rec->LastError());
  mux = std::make_unique<hal::Multiplexer>(*rec);
}

HilRig::~HilRig() {
  if (rec) rec->Deactivate();
  if (emulator) emulator->Terminate(kEmulatorEndGrace_s);
}

json HilRig::Finish() {
  rec->Deactivate();   // wheels stopped and the arm held before the devices go
  if (!emulator) return nullptr;   // hardware: nobody else's process to end
  const int code = emulator->Terminate(kEmulatorEndGrace_s);
  json stats;
  try {
    stats = json::parse(emulator->ReadLine(1.0));
  } catch (const std::exception&) {
    stats = nullptr;
  }
  if (code != 0) spdlog::warn("device emulator exited with code {}", code);
  return stats;
}

emulator::StreamCut ParseStreamCut(const std::string& text) {
  const auto at = text.find('@');
  emulator::StreamCut c;
  const std::string dev = text.substr(0, at);
  bool known = false;
  for (int d = 0; d < hal::kNumDevices; ++d)
    if (dev == hal::ToString(static_cast<hal::Device>(d))) {
      c.device = static_cast<hal::Device>(d);
      known = true;
    }
  try {
    if (!known || at == std::string::npos) throw std::invalid_argument("");
    c.t_s = std::stod(text.substr(at + 1));
    if (!(c.t_s >= 0)) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw common::ConfigError("--cut '" + text +
                              "': expected DEVICE@SECONDS with DEVICE one of imu, base, lidar, arm, laser_head");
  }
  return c;
}

}  // namespace waco::runner
