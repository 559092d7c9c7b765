// The as-built world's component deviations: a feathered (poured-inclined) floor
// slab meets the floor around it without a step, keeps the rigid tilt inside, and
// bad feathering requests are refused with the field named.

#include "waco/sim/as_built.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.hpp"
#include "waco/common/config.hpp"

namespace waco::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

AsBuiltSpec InclinedFloorC(double feather_m) {
  ComponentDeviation d;
  d.component = "floor_C";   // x 16..24.25, y 4..7.9, top at z = 0 (scenes/hall)
  d.rotation_rad = Eigen::Vector3d(0.6 * kDeg, 0.0, 0.0);
  d.feather_m = feather_m;
  AsBuiltSpec spec;
  spec.components.push_back(d);
  return spec;
}

// Largest height change between floor samples 1 cm apart on a straight line.
double LargestStep(const AsBuiltWorld& w, Eigen::Vector2d a, Eigen::Vector2d b) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.01));
  double worst = 0.0, prev = 0.0;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
    const auto z = w.FloorHeight(p.x(), p.y());
    EXPECT_TRUE(z.has_value()) << "no floor at " << p.transpose();
    if (!z) return 1e9;
    if (i > 0) worst = std::max(worst, std::abs(*z - prev));
    prev = *z;
  }
  return worst;
}

TEST(AsBuilt, ARigidlyTiltedSlabHasStepsAtItsEdges) {
  const auto w = test::HallWorld(InclinedFloorC(0.0));
  // Across the north edge in the gap east of wall_C, and the west edge near its north end.
  EXPECT_GT(LargestStep(*w, {23.0, 7.5}, {23.0, 8.3}), 0.015);
  EXPECT_GT(LargestStep(*w, {15.5, 7.6}, {16.5, 7.6}), 0.012);
}

TEST(AsBuilt, AFeatheredSlabMeetsTheFloorAroundItWithoutAStep) {
  const auto w = test::HallWorld(InclinedFloorC(0.5));
  // 1 cm samples on a surface of slope <= 2.4 deg (2 cm over the 0.5 m fade)
  // change by <= 0.42 mm; a tile edge adds at most twice the tolerance.
  for (const auto& [a, b] : std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>{
           {{23.0, 7.3}, {23.0, 8.3}},    // north edge (the gap east of wall_C)
           {{15.5, 7.6}, {16.8, 7.6}},    // west edge, north end (slab up 1.7 cm)
           {{15.5, 4.3}, {16.8, 4.3}},    // west edge, south end (slab down 1.7 cm)
           {{20.0, 3.5}, {20.0, 4.8}},    // south edge
           {{15.5, 3.5}, {17.0, 5.0}}})   // across the south-west corner
    EXPECT_LT(LargestStep(*w, a, b), 0.0025) << a.transpose() << " -> " << b.transpose();
  // On the edges it is the planned floor; inside the fade, the rigid tilt.
  EXPECT_NEAR(*w->FloorHeight(16.0, 7.5), 0.0, 1e-3);
  EXPECT_NEAR(*w->FloorHeight(20.0, 4.0), 0.0, 1e-3);
  const auto rigid = test::HallWorld(InclinedFloorC(0.0));
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(20.0, 7.0), Eigen::Vector2d(18.0, 5.0), Eigen::Vector2d(22.5, 6.2)})
    EXPECT_NEAR(*w->FloorHeight(p.x(), p.y()), *rigid->FloorHeight(p.x(), p.y()), 1.2e-3) << p.transpose();
  EXPECT_NEAR(*w->FloorHeight(20.0, 7.0) - *w->FloorHeight(20.0, 5.0), 2.0 * std::sin(0.6 * kDeg), 1e-3);
}

// floor_C as the scenarios incline it: tilted about its north edge (where it
// meets the floor in the gap east of wall_C), faded at its west and south edges
// only: the task area in front of wall_C keeps the full tilt.
TEST(AsBuilt, ASlabTiltedAboutAnEdgeFadesOnlyWhereAsked) {
  AsBuiltSpec spec = InclinedFloorC(1.0);
  spec.components[0].pivot_m = {20.125, 7.9, 0.0};
  spec.components[0].feather_edges = {"x_min", "y_min"};
  const auto w = test::HallWorld(spec);
  for (const auto& [a, b] : std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>{
           {{23.0, 7.3}, {23.0, 8.3}}, {{15.5, 6.0}, {17.5, 6.0}}, {{20.0, 3.5}, {20.0, 5.5}}})
    EXPECT_LT(LargestStep(*w, a, b), 0.0025) << a.transpose() << " -> " << b.transpose();
  const double slope = (*w->FloorHeight(20.0, 7.4) - *w->FloorHeight(20.0, 6.6)) / 0.8;
  EXPECT_NEAR(slope, std::sin(0.6 * kDeg), 2.5e-3 / 0.8) << "the full tilt in front of wall_C";
  EXPECT_NEAR(*w->FloorHeight(20.0, 7.0), -0.9 * std::sin(0.6 * kDeg), 1e-3);
  spec.components[0].feather_edges = {"x_min", "north"};
  EXPECT_THROW(spec.components[0].Validate(), std::invalid_argument);
}

// The physics collides every wheel with every floor box: the fade must not cost
// thousands of them. Cutting at the fade bands first gives 102 for 0.6 deg (a
// bisection of the whole slab gave 1412), the rigid middle being one box per 4 m.
TEST(AsBuilt, AFeatheredSlabIsAFewTiltedBoxes) {
  const auto w = test::HallWorld(InclinedFloorC(0.5));
  int boxes = 0;
  for (const auto& p : w->pieces()) {
    if (p.component != "floor_C") continue;
    ++boxes;
    EXPECT_TRUE(p.is_box);
  }
  EXPECT_GT(boxes, 9);
  EXPECT_LE(boxes, 120);
}

TEST(AsBuilt, FeatheringIsRefusedWhereItMeansNothing) {
  AsBuiltSpec spec = InclinedFloorC(0.5);
  spec.components[0].offset_m = Eigen::Vector3d(0.02, 0.0, 0.0);
  EXPECT_THROW(spec.components[0].Validate(), std::invalid_argument);
  spec = InclinedFloorC(0.5);
  spec.components[0].component = "wall_west";   // four objects, not one box
  try {
    test::HallWorld(spec);
    FAIL() << "feathering wall_west was accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("as_built.components[0].feather_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace waco::sim
