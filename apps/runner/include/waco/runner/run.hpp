#pragma once
// Headless run of one scenario in deterministic lockstep: builds the as-built
// world and the simulated robot, plays the scenario's driver through the
// recording hal decorator, samples ground truth, renders pictures, and writes
// DIR/results.json (atomically) plus DIR/log/ and DIR/*.png.

#include <nlohmann/json.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/emulator/emulator.hpp"
#include "waco/live/server.hpp"

#include "waco/runner/scenario.hpp"

namespace waco::mcap {
class Bus;   // waco/mcap/sink.hpp
}

namespace waco::runner {

struct Resume;   // task_journal.hpp

// Which robot a run drives (docs/hal_iface.md): the in-process simulator in
// lockstep; the drivers against the device emulator (a child process) in real
// time; the drivers against the robot's devices.
enum class RobotKind { kSim, kHil, kHardware };
inline const char* ToString(RobotKind k) { return k == RobotKind::kSim ? "sim" : k == RobotKind::kHil ? "hil" : "hardware"; }

struct RunOptions {
  std::string out_dir;
  bool render = true;            // AND-ed with the scenario's render.enabled
  bool progress = true;          // log progress lines for long runs
  RobotKind robot = RobotKind::kSim;
  std::vector<emulator::StreamCut> hil_cuts;   // hil: streams the emulator cuts (link-loss tests)
  double hil_crash_at_s = std::numeric_limits<double>::infinity();   // hil: the emulator dies then
  // --resume: the journal of the run this one resumes (task_journal.hpp); its
  // ended tasks are not run again. The scenario's start is already ResumeStart's.
  std::shared_ptr<const Resume> resume;
  // Set by RunScenario for the run itself (callers leave it null): the run's
  // message bus (docs/logs.md), which DIR/run.mcap is attached to when
  // record.mcap is on. Every recorder of the run writes its topics into it
  // (hal streams: RecordingRobot; the stack, ground truth, the scene: the
  // mission's recorders); a live view attaches as one more sink. Null when
  // nothing listens (record.mcap off, no live view): recorders then encode
  // nothing. Not owned; it outlives the run function; one thread (the run's)
  // writes into it.
  mcap::Bus* bus = nullptr;
  // --live [--live-port N]: a Foxglove WebSocket view of the run (logging/live),
  // attached to the run's bus by RunScenario; results.json gets `live`.
  std::optional<live::ServerParams> live;
};

// A run's folder (docs/logs.md): the run writes into StagingFolder(out_dir)
// (out_dir + ".partial", marked by kRunMarker) and replaces out_dir with it as
// a whole at its end, so out_dir always holds one run's matching results and
// logs. out_dir must be absent, empty or a run folder (ConfigError otherwise).
inline constexpr const char* kStagingSuffix = ".partial";
inline constexpr const char* kRunMarker = ".waco-run";
// The run's MCAP log in its folder (record.mcap; docs/logs.md).
inline constexpr const char* kMcapFile = "run.mcap";
std::string StagingFolder(const std::string& out_dir);

// A mission runs the stack's manager (tasks, goals, experiment, operator);
// other runs are a scripted driver's or stations'.
bool IsMission(const Scenario& scenario);

// Returns the results JSON it wrote. Throws std::runtime_error on I/O failures;
// a simulation fault (MuJoCo divergence) ends the run early and is reported in
// the results ("status": "sim_error").
nlohmann::json RunScenario(const Scenario& scenario, const RunOptions& options);

// Build identification for results files.
nlohmann::json BuildInfo();

}  // namespace waco::runner
