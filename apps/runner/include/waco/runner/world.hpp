#pragma once
// The simulated world of a run, brought up the same way by every kind of run
// (scripted driver, mission, stations) and by the benchmarks: the robot model
// (waco.urdf) and its drive parameters (drives.yaml), the as-built world of a
// site, and a simulated robot in it behind the recording hal decorator, with a
// multiplexer that gives each of the robot's consumers its own client.

#include <cstdint>
#include <memory>
#include <string>

#include "waco/common/robot_model.hpp"
#include "waco/hal_iface/multiplexer.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/sim/drives.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/sim/site.hpp"

namespace waco::runner {

struct World {
  common::RobotModel robot;
  sim::DriveParams drives;
  std::shared_ptr<const sim::AsBuiltWorld> as_built;
};

// The default robot and drives, and the as-built world of `site` with `spec`'s
// deviations, its surface texture drawn from `surface_seed`.
World LoadWorld(const sim::Site& site, const sim::AsBuiltSpec& spec, std::uint64_t surface_seed);
// The scenario's site and as_built deviations; the surface seed derived from
// the scenario's seed (stream "surface").
World LoadWorld(const Scenario& scenario);

// One simulated robot in `world`, configured and active, its hal traffic
// recorded into `log_dir` and onto `bus` (may be null; RecordingRobot).
// Consumers take clients of `mux` (or `rec` directly when there is only one).
// The rig keeps no reference to `world`.
struct SimRig {
  // Throws std::runtime_error when the robot fails to configure or activate.
  SimRig(const World& world, const sim::SimParams& params, const sim::StartPose& start, std::uint64_t seed,
         const RecordParams& record, const std::string& log_dir, mcap::Bus* bus = nullptr);
  sim::SimRobot sim;
  RecordingRobot rec;
  hal::Multiplexer mux;
};

}  // namespace waco::runner
