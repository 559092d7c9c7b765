// The footprint validity checker and the distance field against hand-made
// maps: exact boundaries, rotated footprints, unknown space, clearance, motions.

#include "waco/planning/obstacle_grid.hpp"

#include <gtest/gtest.h>

#include "planning/planning_fixtures.hpp"
#include "waco/planning/occupancy_map.hpp"

namespace waco::planning {
namespace {

// A map without a building model, with one box set by hand.
std::shared_ptr<const ObstacleGrid> BoxMap(const Eigen::AlignedBox3d& box) {
  OccupancyMap map(OccupancyMapParams{}, nullptr);
  map.SetBox(box, true);
  return map.Grid();
}

// A wall x in [2.0, 2.2], y in [-2, 2], in the band.
Eigen::AlignedBox3d Wall() { return {Eigen::Vector3d(2.0, -2.0, 0.3), Eigen::Vector3d(2.2, 2.0, 1.0)}; }

TEST(FootprintChecker, WallBoundaryIsExactToTheCell) {
  const FootprintParams fp;   // front edge at x + 0.435 + 0.05
  const FootprintChecker checker(BoxMap(Wall()), fp);
  const double front = fp.x_max_m + fp.margin_m;
  EXPECT_TRUE(checker.IsValid({2.0 - front - 0.005, 0.0, 0.0}));
  EXPECT_FALSE(checker.IsValid({2.0 - front + 0.005, 0.0, 0.0}));
  // Backing into it: the rear edge at x - 0.405 - 0.05.
  const double rear = -fp.x_min_m + fp.margin_m;
  EXPECT_TRUE(checker.IsValid({2.2 + rear + 0.005, 0.0, 0.0}));
  EXPECT_FALSE(checker.IsValid({2.2 + rear - 0.005, 0.0, 0.0}));
  // Sideways: the half width 0.455 + 0.05.
  const double side = fp.y_max_m + fp.margin_m;
  EXPECT_TRUE(checker.IsValid({2.0 - side - 0.005, 0.0, M_PI / 2}));
  EXPECT_FALSE(checker.IsValid({2.0 - side + 0.005, 0.0, M_PI / 2}));
  // Past the end of the wall the base is free again.
  EXPECT_TRUE(checker.IsValid({2.1, 2.0 + side + 0.01, 0.0}));
}

// A single obstacle cell near the corner of a 45-deg footprint's bounding box
// but outside the rectangle: a bounding-box or disk test would reject the pose.
TEST(FootprintChecker, RotatedFootprintIsCheckedExactly) {
  const Eigen::Vector3d cell(1.0, 1.0, 0.5);   // the 5 cm voxel [1.00, 1.05)^2
  const auto grid = BoxMap(Eigen::AlignedBox3d(cell, cell + Eigen::Vector3d(0.05, 0.05, 0.05)));
  ASSERT_EQ(grid->CountOccupied(), 1u);
  const FootprintParams fp;
  const FootprintChecker checker(grid, fp);
  // Yaw 45 deg, the cell straight ahead 0.67 m out: beyond the front edge
  // (0.485 m, 0.52 m for the cell's nearest point) but inside both the
  // circumscribed disk (0.69 m) and the footprint's world bounding box.
  const Pose2 p{1.0 - 0.45, 1.0 - 0.45, M_PI / 4};
  EXPECT_LT(std::hypot(1.025 - p.x_m, 1.025 - p.y_m), fp.CircumscribedRadius());
  EXPECT_TRUE(checker.IsValid(p));
  // Turned so that a corner points at the cell: now it overlaps.
  const double corner_angle = std::atan2(fp.y_max_m + fp.margin_m, fp.x_max_m + fp.margin_m);
  const double d = std::hypot(fp.x_max_m + fp.margin_m, fp.y_max_m + fp.margin_m) - 0.01;
  const double a = M_PI / 4;
  const Pose2 q{1.0 - d * std::cos(a), 1.0 - d * std::sin(a), a - corner_angle};
  EXPECT_FALSE(checker.IsValid(q));
}

TEST(FootprintChecker, UnknownSpaceIsFree) {
  const FootprintChecker checker(BoxMap(Wall()), FootprintParams{});
  EXPECT_TRUE(checker.IsValid({-30.0, 40.0, 0.3})) << "far outside the grid";
  // Half outside the grid, half on free cells inside.
  const auto& g = checker.grid();
  EXPECT_TRUE(checker.IsValid({g.Bounds().min().x(), 0.0, 0.0}));
}

TEST(FootprintChecker, ClearanceIsTheDistanceToTheNearestObstacle) {
  const FootprintParams fp;
  const FootprintChecker checker(BoxMap(Wall()), fp);
  const double front = fp.x_max_m + fp.margin_m;
  for (double gap : {0.1, 0.3, 0.8}) {
    // Wall cells' centres at x = 2.025; the front edge at 2.0 - gap.
    const double c = checker.Clearance({2.0 - front - gap, 0.0, 0.0});
    EXPECT_NEAR(c, gap + 0.025, 0.04) << "gap " << gap;
  }
  EXPECT_EQ(checker.Clearance({2.0 - front + 0.01, 0.0, 0.0}), 0.0) << "in collision";
  OccupancyMap empty(OccupancyMapParams{}, nullptr);
  EXPECT_TRUE(std::isinf(FootprintChecker(empty.Grid(), fp).Clearance({0, 0, 0})));
}

TEST(ObstacleGrid, DistanceFieldIsExact) {
  common::Rng rng(5);
  const int nx = 37, ny = 23;
  std::vector<std::uint8_t> cells(nx * ny, 0);
  std::vector<std::pair<int, int>> obstacles;
  for (int k = 0; k < 12; ++k) {
    const int x = static_cast<int>(rng.Below(nx)), y = static_cast<int>(rng.Below(ny));
    cells[y * nx + x] = 1;
    obstacles.emplace_back(x, y);
  }
  const ObstacleGrid g(0.05, Eigen::Vector2d(-1.0, 2.0), nx, ny, cells);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      double best = 1e300;
      for (const auto& [ox, oy] : obstacles) best = std::min(best, std::hypot(x - ox, y - oy) * 0.05);
      EXPECT_NEAR(g.DistanceToObstacle(-1.0 + (x + 0.5) * 0.05, 2.0 + (y + 0.5) * 0.05), best, 1e-5);
    }
}

// Turning in place next to a wall sweeps the corners through it: the motion
// check sees it although both end poses are valid.
TEST(FootprintChecker, TurnInPlaceNextToAWallIsChecked) {
  const FootprintParams fp;
  const FootprintChecker checker(BoxMap(Wall()), fp);
  // Facing the wall, 3 cm between front edge and wall; sideways with the same gap.
  const double front = fp.x_max_m + fp.margin_m, side = fp.y_max_m + fp.margin_m;
  const Pose2 a{2.0 - std::max(front, side) - 0.03, 0.0, 0.0};
  const Pose2 b{a.x_m, a.y_m, M_PI / 2};
  ASSERT_TRUE(checker.IsValid(a));
  ASSERT_TRUE(checker.IsValid(b));
  EXPECT_FALSE(checker.MotionValid(a, b, true, 0.025)) << "the corners swing through the wall";
  // Far enough away (the circumscribed radius) the same turn is fine.
  const Pose2 c{2.0 - fp.CircumscribedRadius() - 0.05, 0.0, 0.0};
  EXPECT_TRUE(checker.MotionValid(c, {c.x_m, c.y_m, M_PI / 2}, true, 0.025));
  // Driving into the wall is caught, driving along it is not.
  EXPECT_FALSE(checker.MotionValid(a, {a.x_m + 0.5, 0.0, 0.0}, true, 0.025));
  EXPECT_TRUE(checker.MotionValid({1.0, 2.7, 0.0}, {3.0, 2.7, 0.0}, true, 0.025));
}

TEST(FootprintParams, ValidateNamesTheField) {
  FootprintParams fp;
  fp.margin_m = -0.1;
  try {
    fp.Validate();
    FAIL() << "accepted a negative margin";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("margin_m"), std::string::npos) << e.what();
  }
  fp = FootprintParams{};
  fp.x_max_m = fp.x_min_m - 0.1;
  EXPECT_THROW(fp.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace waco::planning
