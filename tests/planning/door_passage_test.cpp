// Why no path passes a door: a partition with a door between two rooms, the
// door open, closed (its opening occupied), narrower than the robot, and a
// blockage elsewhere that no door explains.

#include "waco/planning/door_passage.hpp"

#include <gtest/gtest.h>

#include "waco/planning/occupancy_map.hpp"

namespace waco::planning {
namespace {

// A closed room [0, 10] x [0, 6] split at x = 5 by a 0.2 m partition with a
// gap of `gap_m` centred at y = 3; `leaf` fills the gap (a closed door).
std::shared_ptr<const ObstacleGrid> Rooms(double gap_m, bool leaf, bool wall_beyond = false) {
  OccupancyMap map(OccupancyMapParams{}, nullptr);
  auto box = [&](double x0, double y0, double x1, double y1) {
    map.SetBox({Eigen::Vector3d(x0, y0, 0.3), Eigen::Vector3d(x1, y1, 1.0)}, true);
  };
  box(-0.2, -0.2, 10.2, 0.0);
  box(-0.2, 6.0, 10.2, 6.2);
  box(-0.2, 0.0, 0.0, 6.0);
  box(10.0, 0.0, 10.2, 6.0);
  box(4.9, 0.0, 5.1, 3.0 - 0.5 * gap_m);
  box(4.9, 3.0 + 0.5 * gap_m, 5.1, 6.0);
  if (leaf) box(4.95, 3.0 - 0.5 * gap_m, 5.05, 3.0 + 0.5 * gap_m);   // SetBox takes voxels by their centres
  if (wall_beyond) box(6.9, 0.0, 7.1, 6.0);   // a second partition, without a door
  return map.Grid();
}

Door TheDoor(double width_m) {
  Door d;
  d.label = "Tür Küche (1Haus0waco0twi0000000J)";
  d.centre_m = Eigen::Vector2d(5.0, 3.0);
  d.along = Eigen::Vector2d::UnitY();
  d.width_m = width_m;
  d.depth_m = 0.2;
  return d;
}

const Pose2 kStart{2.0, 3.0, 0.0};
const Eigen::Vector2d kGoal(8.0, 3.0);

TEST(DoorPassage, AClosedDoorIsNamedAsClosed) {
  const std::string why = ExplainNoPath(*Rooms(1.3, true), FootprintParams{}, kStart, kGoal, 0.1, {TheDoor(1.3)});
  EXPECT_NE(why.find("door Tür Küche (1Haus0waco0twi0000000J) is closed"), std::string::npos) << why;
}

TEST(DoorPassage, ANarrowDoorIsNamedWithBothWidths) {
  const std::string why = ExplainNoPath(*Rooms(0.8, false), FootprintParams{}, kStart, kGoal, 0.1, {TheDoor(0.8)});
  EXPECT_NE(why.find("is 0.8 m wide, narrower than the robot's footprint plus margin (1.01 m)"), std::string::npos)
      << why;
}

TEST(DoorPassage, ADoorNarrowedInTheMapIsNamedWithItsClearWidth) {
  // A 1.3 m door whose jambs the map shows 0.15 m further in (scan noise, a frame).
  const std::string why = ExplainNoPath(*Rooms(1.0, false), FootprintParams{}, kStart, kGoal, 0.1, {TheDoor(1.3)});
  EXPECT_NE(why.find("m clear between its jambs in the map, the robot needs 1.01 m"), std::string::npos) << why;
}

TEST(DoorPassage, NoDoorExplainsAWayBlockedElsewhere) {
  // The door is open, but the goal lies behind a second partition without one.
  EXPECT_EQ(ExplainNoPath(*Rooms(1.3, false, true), FootprintParams{}, kStart, kGoal, 0.1, {TheDoor(1.3)}), "");
  // And without doors there is nothing to say.
  EXPECT_EQ(ExplainNoPath(*Rooms(1.3, true), FootprintParams{}, kStart, kGoal, 0.1, {}), "");
}

TEST(DoorPassage, DoorsOfAModelTakeWidthDirectionAndHostWall) {
  common::BuildingModel m;
  auto box = [&](const std::string& name, common::ComponentKind kind, Eigen::Vector3d lo, Eigen::Vector3d hi) {
    std::vector<Eigen::Vector3d> v;
    for (int i = 0; i < 8; ++i) v.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    m.AddComponent(name, kind, v, {{0, 1, 3}, {0, 3, 2}, {4, 7, 5}, {4, 6, 7}, {0, 5, 1}, {0, 4, 5},
                                   {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}});
  };
  box("partition", common::ComponentKind::kWall, {4.9, 0, 0}, {5.1, 2.35, 2.8});
  box("leaf", common::ComponentKind::kDoor, {4.98, 2.35, 0}, {5.02, 3.65, 2.09});
  m.mutable_components()[1].host_wall = "partition";
  const std::vector<Door> doors = DoorsOf(m);
  ASSERT_EQ(doors.size(), 1u);
  EXPECT_EQ(doors[0].label, "leaf");
  EXPECT_NEAR(doors[0].width_m, 1.3, 1e-9);   // no product width: the leaf's extent
  EXPECT_NEAR(doors[0].along.y(), 1.0, 1e-12);
  EXPECT_NEAR(doors[0].depth_m, 0.3, 1e-9);   // the default depth beats the 0.2 m partition
  EXPECT_NEAR(doors[0].centre_m.x(), 5.0, 1e-9);
}

}  // namespace
}  // namespace waco::planning
