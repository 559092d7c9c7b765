#pragma once
// The device emulator (`waco emulate`): the simulated Waco served over its
// devices' real wire protocols (docs/hil_wire.md), paced to the wall clock, for
// the drivers of drivers/ to talk to as they would to the robot.
//
// Devices and endpoints:
//   VLP-16         UDP data packets to `vlp16_data` (2368), position packets to `vlp16_position` (8308)
//   MTi-100        Xbus on a pseudo-terminal (its slave's path; a stable symlink when `imu_link` is set)
//   base           Roboteq ASCII on a pseudo-terminal (`base_link`)
//   laser head     three Dimetix-style sensors on a pseudo-terminal (`laser_link`)
//   arm            the Waco arm bridge: state frames to `arm_state`, commands on `arm_cmd` (bound; port 0: any)
//   ground truth   TCP listener on `truth` (port 0: any), read by the runner's scoring only
//
// The loop, per physics step: take what the drivers sent (serial bytes,
// datagrams) into the device state machines, apply their commands to the
// simulated robot (the devices' own watchdogs stop the base and hold the arm),
// step the physics, then encode what the simulated sensors produced and send
// it, and the ground truth. Pacing: simulated time runs at `rate` x wall time;
// when the loop falls behind it does not skip steps: it counts the lateness and
// catches up at no more than `max_catch_up` x `rate`.
//
// Threads: Run() on one thread; Stop() from any thread (a signal handler sets
// the flag Run watches).

#include <nlohmann/json.hpp>

#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "waco/common/posix_io.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::emulator {

struct Endpoints {
  common::Endpoint vlp16_data{"127.0.0.1", 2368};
  common::Endpoint vlp16_position{"127.0.0.1", 8308};
  std::string imu_link, base_link, laser_link;   // symlinks to the pseudo-terminals ("" none)
  common::Endpoint arm_state{"127.0.0.1", 7502};
  common::Endpoint arm_cmd{"127.0.0.1", 0};
  common::Endpoint truth{"127.0.0.1", 0};
};

// A stream that falls silent at `t_s` (simulated), for link-loss tests.
struct StreamCut {
  hal::Device device = hal::Device::kLidar;
  double t_s = 0.0;
};

struct EmulatorParams {
  double rate = 1.0;                      // simulated seconds per wall-clock second
  // After the process was starved (the loop fell behind the pacing), it
  // catches up at most this much faster than `rate`: a command then stays in
  // force at most this factor longer in simulated time than on the wall clock.
  double max_catch_up = 1.2;
  double duration_s = 1e9;                // stops after this much simulated time
  double vlp16_clock_offset_s = 3590.0;   // device clock = simulated time + offset (docs/hil_wire.md)
  double mti_clock_offset_s = 86390.0;
  double max_wheel_speed_radps = 6.0;     // drives.yaml wheels.max_velocity_radps (the !G scale)
  double base_watchdog_s = 0.2;           // Roboteq RWD until the driver sets its own
  double arm_command_timeout_s = 0.05;    // the arm holds after five missed 100 Hz commands
  double truth_connect_timeout_s = 30.0;  // wait this long for the scoring client before starting
  bool wait_for_truth = true;             // the simulated clock starts once the scoring client connected
  bool stop_when_truth_closes = true;     // the runner is gone: stop
  std::vector<StreamCut> cuts;
  // The process dies at this simulated time as if it crashed (no end record,
  // every link dropped at once); infinity: never. For link-loss tests.
  double crash_at_s = std::numeric_limits<double>::infinity();
  Endpoints endpoints;
  void Validate() const;
};

struct EmulatorStats {
  double sim_time_s = 0.0, wall_s = 0.0, cpu_s = 0.0;
  double max_lateness_s = 0.0;            // how far the loop fell behind the pacing, at worst
  std::uint64_t steps = 0, vlp16_packets = 0, mti_messages = 0, arm_states = 0, arm_commands = 0;
  std::uint64_t serial_bytes_in = 0, send_failures = 0;
  std::string end_reason;
  nlohmann::json ToJson() const;
};

class Emulator {
 public:
  // Opens every endpoint (throws std::runtime_error naming the one that fails).
  // `sim` must be configured and not yet active, and outlive the emulator.
  Emulator(sim::SimRobot& sim, const EmulatorParams& params);
  ~Emulator();
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;

  // The endpoints as opened (pseudo-terminal paths, bound ports), for the ready line.
  nlohmann::json Ready() const;
  // Runs until duration_s, Stop(), or (stop_when_truth_closes) the scoring client leaving.
  EmulatorStats Run();
  void Stop() { stop_.store(true); }
  // When the simulated clock's 0 was on the steady clock (ns since its epoch;
  // 0 before Run started): simulated time t is due at started_at + t / rate.
  std::int64_t started_at_ns() const { return started_at_ns_.load(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> started_at_ns_{0};
};

}  // namespace waco::emulator
