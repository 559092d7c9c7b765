#pragma once
// Simulated VLP-16 sweeps for the planning benchmark and its tests: revolutions
// taken standing (noise on, so nothing to de-skew) at base poses in an as-built
// world, expressed in the lidar frame with the lidar's pose in the building frame.

#include <cstdint>
#include <vector>

#include "waco/common/random.hpp"
#include "waco/planning/bench.hpp"
#include "waco/planning/motion.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/sim/site.hpp"

namespace waco::test {

// The lidar's pose in the building frame for a base pose on a floor at floor_z
// (the shipped URDF's base_link -> lidar).
common::Rigidd LidarPose(const planning::Pose2& base, double floor_z = 0.0);

// One revolution from a standing base pose.
planning::BenchSweep Sweep(const sim::AsBuiltWorld& world, const planning::Pose2& base, common::Rng& rng);

// A sweep every 0.1 s along the straight segments between waypoints at v_mps,
// heading along each segment.
std::vector<planning::BenchSweep> DriveSweeps(const sim::AsBuiltWorld& world,
                                              const std::vector<planning::Pose2>& waypoints, double v_mps,
                                              std::uint64_t seed);

// The planning benchmark's drive: the shipped hall with four clutter boxes and
// a walking person the building model lacks, 2 -> 15 -> 15 -> 22 m across the
// site at v_mps (0.5 m/s, the base's speed: about 540 sweeps).
std::vector<planning::BenchSweep> PlanningBenchSweeps(const sim::Site& site, double v_mps);

}  // namespace waco::test
