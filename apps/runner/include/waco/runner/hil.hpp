#pragma once
// Hardware-in-the-loop: the device emulator's process (`waco emulate`) and the
// runner's side of a `--robot hil` run: start the emulator as a child, talk to
// it through the drivers (drivers::HardwareRobot), score from its ground-truth
// channel (HilTruth). docs/hil_wire.md has the wire; docs/hal_iface.md the switch.

#include <atomic>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/drivers/hardware_robot.hpp"
#include "waco/emulator/emulator.hpp"
#include "waco/hal_iface/multiplexer.hpp"
#include "waco/runner/child_process.hpp"
#include "waco/runner/hil_truth.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/world.hpp"

namespace waco::runner {

// SIGINT and SIGTERM set a flag that every run loop (lockstep, real time, the
// emulator's) checks; the run then ends "interrupted", its robot deactivated
// and its results written.
void InstallStopSignals();
bool StopRequested();

// A scenario's simulated robot as the emulator serves it: the VLP-16 fires at
// its real timing (55.296 us per firing sequence, so the real 754 packets/s),
// the wheel encoders are sampled every physics step (the motor controller
// answers a query with its newest count), and the simulator's command watchdog
// is off (the emulated devices have their own).
sim::SimParams HilSimParams(const sim::SimParams& scenario);

// `waco emulate`: runs the scenario's world as devices until stopped; prints
// the ready line (JSON) on stdout when every endpoint is open, and the
// emulator's statistics (JSON) on stdout when it ends. Returns the exit code.
int Emulate(const Scenario& scenario, const emulator::EmulatorParams& params);

// The runner's side of a hil run, brought up in this order: the emulator child
// (its ready line names the endpoints), the ground-truth channel (the
// emulator's clock starts), the drivers' handshakes, Activate.
struct HilOptions {
  double rate = 1.0;
  std::vector<emulator::StreamCut> cuts;   // passed to the emulator (link-loss tests)
  double crash_at_s = std::numeric_limits<double>::infinity();
  double ready_timeout_s = 120.0;          // the emulator loads the site first
};

struct HilRig {
  // --robot hil: starts the emulator as a child and talks to it. The hal
  // traffic is recorded into `log_dir` and onto `bus` (may be null; RecordingRobot).
  HilRig(const Scenario& s, const World& world, const HilOptions& options, const std::string& log_dir,
         mcap::Bus* bus = nullptr);
  // --robot hardware: the drivers against the devices of `s.hardware` (no
  // child); scored against ground truth only when `hardware.truth_tcp` names
  // a twin's emulator (throws common::ConfigError otherwise: an unscored run
  // is not supported yet).
  HilRig(const Scenario& s, const World& world, const std::string& log_dir, mcap::Bus* bus = nullptr);
  ~HilRig();
  std::unique_ptr<ChildProcess> emulator;   // null in hardware mode
  nlohmann::json ready;                      // the emulator's ready line
  std::unique_ptr<drivers::HardwareRobot> robot;
  std::unique_ptr<RecordingRobot> rec;
  std::unique_ptr<hal::Multiplexer> mux;
  std::unique_ptr<HilTruth> truth;
  // Ends the emulator and returns its statistics line (null when it printed none).
  nlohmann::json Finish();

 private:
  void BringUp(const Scenario& s, const World& world, const drivers::HardwareRobotParams& p,
               const common::Endpoint& truth_endpoint, const std::string& log_dir, mcap::Bus* bus);
};

// Parses "device@t_s" (device: imu, base, lidar, arm, laser_head); throws
// common::ConfigError naming the text.
emulator::StreamCut ParseStreamCut(const std::string& text);

}  // namespace waco::runner
