#pragma once
// Helpers shared by the planning tests: the seeded hall map, simulated sweeps in
// the building frame, random free poses, the home posture.

#include <memory>
#include <vector>

#include "support/fixtures.hpp"
#include "waco/common/random.hpp"
#include "waco/localization/deskew.hpp"
#include "waco/planning/bench.hpp"
#include "waco/planning/occupancy_map.hpp"
#include "waco/planning/planner.hpp"
#include "support/sim_sweeps.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"

namespace waco::planning::test {

using waco::test::HallSite;
using waco::test::HallWorld;
using waco::test::Robot;

// The seeded hall map, built once (tests that change a map build their own).
inline const OccupancyMap& HallMap() {
  static const OccupancyMap map(OccupancyMapParams{}, &HallSite().model);
  return map;
}

inline std::vector<double> HomePosture() {
  const auto& robot = Robot();
  std::vector<double> q(robot.joints().size(), 0.0);
  const sim::StartPose start;
  for (int i = 0; i < 6; ++i) q[robot.JointIndex("j" + std::to_string(i + 1))] = start.arm_q_rad[i];
  return q;
}

// Simulated sweeps: the benchmark's own (tests/support/sim_sweeps), so tests and `waco bench
// planning` insert the same data.
using waco::test::DriveSweeps;
using waco::test::LidarPose;
using waco::test::Sweep;

inline Pose2 RandomFreePose(const FootprintChecker& checker, const Eigen::AlignedBox2d& box, common::Rng& rng) {
  for (;;) {
    const Pose2 p{rng.Uniform(box.min().x(), box.max().x()), rng.Uniform(box.min().y(), box.max().y()),
                  rng.Uniform(-M_PI, M_PI)};
    if (checker.IsValid(p)) return p;
  }
}

// A 1 m crate the model lacks, on the north lane of the hall at (8, 14.5).
inline sim::StaticObject LaneCrate() {
  sim::StaticObject crate;
  crate.name = "crate";
  crate.size_m = {1.0, 1.0, 1.0};
  crate.position_m = {8.0, 14.5, 0.5};
  return crate;
}

inline Eigen::AlignedBox2d HallBox() { return Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(24, 16)); }

}  // namespace waco::planning::test
