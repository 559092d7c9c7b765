// The footprint defaults against the robot model: the rectangle encloses every
// shape of the URDF at the home posture, and the map's height band reaches
// over the robot.

#include "waco/planning/footprint.hpp"

#include <gtest/gtest.h>

#include "planning/planning_fixtures.hpp"
#include "waco/planning/occupancy_map.hpp"

namespace waco::planning {
namespace {

TEST(Footprint, DefaultsEncloseTheRobotAtItsHomePosture) {
  const RobotBox b = RobotBoxFromModel(test::Robot(), test::HomePosture());
  const FootprintParams fp;
  EXPECT_LE(fp.x_min_m, b.min_m.x() + 1e-9);
  EXPECT_GE(fp.x_max_m, b.max_m.x() - 1e-9);
  EXPECT_LE(fp.y_min_m, b.min_m.y() + 1e-9);
  EXPECT_GE(fp.y_max_m, b.max_m.y() - 1e-9);
  // ... and are that box, not a loose guess (to the millimetre).
  EXPECT_NEAR(fp.x_min_m, b.min_m.x(), 1e-3);
  EXPECT_NEAR(fp.x_max_m, b.max_m.x(), 1e-3);
  EXPECT_NEAR(fp.y_max_m, b.max_m.y(), 1e-3);
  // The wheels' collision spheres (r = 0.165 at x = +-0.24, y = +-0.29) set the
  // corners; the lidar on its mast is the top, the wheels touch the floor.
  EXPECT_NEAR(b.min_m.x(), -0.24 - 0.165, 1e-6);
  EXPECT_NEAR(b.max_m.y(), 0.29 + 0.165, 1e-6);
  EXPECT_NEAR(b.min_m.z(), 0.0, 1e-6);
  EXPECT_GT(OccupancyMapParams{}.robot_height_m, b.max_m.z() + 0.05);
  const FootprintParams measured = FootprintFromModel(test::Robot(), test::HomePosture(), 0.07);
  EXPECT_EQ(measured.margin_m, 0.07);
  EXPECT_NEAR(measured.HalfWidth(), b.max_m.y() + 0.07, 1e-9);
  std::printf("URDF box at home posture: x %.3f..%.3f, y %.3f..%.3f, z %.3f..%.3f m\n", b.min_m.x(), b.max_m.x(),
              b.min_m.y(), b.max_m.y(), b.min_m.z(), b.max_m.z());
}

// In Kinova's candle posture (every joint at pi, the arm straight up) the box
// grows upwards: the function measures, it does not return the defaults.
TEST(Footprint, MeasuresThePostureItIsGiven) {
  std::vector<double> q = test::HomePosture();
  const auto& robot = test::Robot();
  for (int i = 1; i <= 6; ++i) q[robot.JointIndex("j" + std::to_string(i))] = M_PI;
  const RobotBox home = RobotBoxFromModel(robot, test::HomePosture());
  const RobotBox candle = RobotBoxFromModel(robot, q);
  // The arm's shapes reach 1.35 m (the lidar on its mast tops the home posture at 1.12 m).
  EXPECT_GT(candle.max_m.z(), home.max_m.z() + 0.15);
  EXPECT_GT(candle.max_m.z(), OccupancyMapParams{}.robot_height_m) << "the band is for the stowed arm";
}

}  // namespace
}  // namespace waco::planning
