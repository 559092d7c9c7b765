#pragma once
// `waco replay <run.mcap>`: the stack re-run on a recorded run's hal streams
// (docs/logs.md "Replay"). The log is streamed through a replay::ReplayRobot in
// the place of the robot; the stack above it is built from the run's own
// scenario (its /run/info record, or --scenario) and runs unchanged.
//
// Time: in lockstep the replay's clock advances in the recorded run's physics
// steps (its timestep, from /run/info) as fast as the stack computes, and ticks
// the estimator on the run's schedule, so a replay of a twin run reproduces
// the recorded estimate bit for bit (compared message by message with the
// log's /stack/estimate). A real-time run's log (hil, hardware) is replayed on
// the scenario's lockstep schedule: the same inputs, not the run's own cycle
// times. Paced, the same clock waits for the wall clock.
//
// Results: OUT/results.json ("replay": what was read, what was compared, how
// fast). Throws on a log that
// cannot be read (file, byte offset and record named) or lacks what the
// chosen stack needs.
#include <nlohmann/json.hpp>
#include <string>

namespace waco::runner {

// What runs on the log. kEstimator: the estimator node (IMU, odometry, ICP
// against the building model), as in every run with an estimator. kFull: a
// mission's whole stack (the estimator, the manager with navigation, MPC,
// control and the stations' HAL), whose commands are compared with the
// recorded /hal/commands (they move nothing: the robot is a log).
enum class ReplayStack { kEstimator, kFull };
// kLockstep: as fast as it computes. kWallClock: paced to the wall clock
// (`rate` simulated seconds per wall second).
enum class ReplayPace { kLockstep, kWallClock };

struct ReplayOptions {
  std::string mcap_path;
  std::string out_dir;
  std::string scenario_file;   // empty: the one /run/info names
  ReplayStack stack = ReplayStack::kEstimator;
  ReplayPace pace = ReplayPace::kLockstep;
  double rate = 1.0;           // kWallClock only; > 0
  bool progress = true;
};

nlohmann::json RunReplay(const ReplayOptions& options);

}  // namespace waco::runner
