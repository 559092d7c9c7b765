// The occupancy map: seeding from the building model, the floor and the height
// band (flat, as-planned ramp, as-built inclined floor), LiDAR updates that add
// unmodelled obstacles and clear what is not built, a map from scratch,
// statuses and parameters.

#include "waco/planning/occupancy_map.hpp"

#include <gtest/gtest.h>

#include "planning/planning_fixtures.hpp"
#include "waco/common/config.hpp"

namespace waco::planning {
namespace {

int CountObstacles(const ObstacleGrid& g, const Eigen::AlignedBox2d& box) {
  int n = 0;
  for (int iy = std::max(0, g.CellY(box.min().y())); iy <= std::min(g.ny() - 1, g.CellY(box.max().y())); ++iy)
    for (int ix = std::max(0, g.CellX(box.min().x())); ix <= std::min(g.nx() - 1, g.CellX(box.max().x())); ++ix)
      n += g.Occupied(ix, iy);
  return n;
}

// The obstacle grid recounted from the octree's leaves (occupied voxels with
// their centre in the band over the column's floor), cell by cell.
int CellsDifferingFromARecount(const OccupancyMap& map) {
  const auto g = map.Grid();
  const OccupancyMapParams& p = map.params();
  std::vector<std::uint8_t> recount(static_cast<std::size_t>(g->nx()) * g->ny(), 0);
  const octomap::OcTree& tree = map.octree();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    EXPECT_NEAR(it.getSize(), p.resolution_m, 1e-9) << "the tree is never pruned";
    const double f = map.FloorHeight(it.getX(), it.getY());
    if (it.getZ() <= f + p.ground_clearance_m || it.getZ() > f + p.robot_height_m) continue;
    const int ix = g->CellX(it.getX()), iy = g->CellY(it.getY());
    if (ix < 0 || iy < 0 || ix >= g->nx() || iy >= g->ny()) {
      ADD_FAILURE() << "an occupied voxel outside the grid";
      continue;
    }
    recount[static_cast<std::size_t>(iy) * g->nx() + ix] = 1;
  }
  int differ = 0;
  for (int iy = 0; iy < g->ny(); ++iy)
    for (int ix = 0; ix < g->nx(); ++ix) differ += g->Occupied(ix, iy) != (recount[static_cast<std::size_t>(iy) * g->nx() + ix] != 0);
  return differ;
}

// Every pose on a 0.5 m grid of the box, at four yaws, is valid.
int InvalidPoses(const FootprintChecker& c, const Eigen::AlignedBox2d& box) {
  int bad = 0;
  for (double x = box.min().x(); x <= box.max().x() + 1e-9; x += 0.5)
    for (double y = box.min().y(); y <= box.max().y() + 1e-9; y += 0.5)
      for (double yaw : {0.0, 0.8, 1.6, 2.4}) bad += !c.IsValid({x, y, yaw});
  return bad;
}

TEST(OccupancyMap, SeedsTheModelAndTheFloorDoesNotBlock) {
  const sim::Site room = waco::test::BoxRoomSite(8.0, 6.0, 3.0);
  const OccupancyMap map(OccupancyMapParams{}, &room.model);
  EXPECT_GT(map.seeded_voxels(), 0u);
  EXPECT_TRUE(map.VoxelOccupied({4.0, 3.0, 0.01})) << "the floor's surface is in the map";
  EXPECT_TRUE(map.VoxelOccupied({0.01, 3.0, 1.0})) << "so is the wall's";
  EXPECT_TRUE(map.VoxelOccupied({4.0, 3.0, 3.01})) << "and the ceiling's (its face at z = 3)";
  EXPECT_FALSE(map.VoxelOccupied({4.0, 3.0, 1.0})) << "the room is not";
  const auto g = map.Grid();
  // Obstacles: the walls' inner faces only, not the floor or ceiling.
  EXPECT_EQ(CountObstacles(*g, Eigen::AlignedBox2d(Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d(7.9, 5.9))), 0);
  EXPECT_GT(CountObstacles(*g, Eigen::AlignedBox2d(Eigen::Vector2d(-0.1, 0.5), Eigen::Vector2d(0.04, 5.5))), 90);
  const FootprintChecker c(g, FootprintParams{});
  EXPECT_EQ(InvalidPoses(c, Eigen::AlignedBox2d(Eigen::Vector2d(0.8, 0.8), Eigen::Vector2d(7.2, 5.2))), 0);
  EXPECT_FALSE(c.IsValid({0.3, 3.0, 0.0})) << "overlapping the wall";
}

// A room on a 2-deg ramp (0.42 m up over 12 m), modelled: the band follows
// the as-planned floor, so the ramp is driveable; the same slab not marked as a
// floor is an obstacle where it rises above the ground clearance.
TEST(OccupancyMap, AsPlannedRampIsNotAnObstacle) {
  auto ramp_room = [](common::ComponentKind floor_kind) {
    common::BuildingModel m;
    const double s = std::tan(2.0 * M_PI / 180);
    auto box = [&](const std::string& name, common::ComponentKind kind, Eigen::Vector3d lo, Eigen::Vector3d hi, bool ramp) {
      std::vector<Eigen::Vector3d> v;
      for (int i = 0; i < 8; ++i) {
        Eigen::Vector3d p((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
        if (ramp && (i & 4)) p.z() = s * p.x();
        v.push_back(p);
      }
      const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      std::vector<Eigen::Vector3i> f;
      for (const auto& quad : q) {
        f.emplace_back(quad[0], quad[1], quad[2]);
        f.emplace_back(quad[0], quad[2], quad[3]);
      }
      m.AddComponent(name, kind, v, f);
    };
    using K = common::ComponentKind;
    box("floor", floor_kind, {0, 0, -0.2}, {12, 6, 0}, true);
    box("wall_s", K::kWall, {0, -0.2, -0.2}, {12, 0, 3.5}, false);
    box("wall_n", K::kWall, {0, 6, -0.2}, {12, 6.2, 3.5}, false);
    box("wall_w", K::kWall, {-0.2, -0.2, -0.2}, {0, 6.2, 3.5}, false);
    box("wall_e", K::kWall, {12, -0.2, -0.2}, {12.2, 6.2, 3.5}, false);
    return m;
  };
  const common::BuildingModel planned = ramp_room(common::ComponentKind::kFloor);
  const OccupancyMap map(OccupancyMapParams{}, &planned);
  EXPECT_NEAR(map.FloorHeight(11.5, 3.0), 11.5 * std::tan(2.0 * M_PI / 180), 0.01);
  EXPECT_NEAR(map.FloorHeight(0.5, 3.0), 0.0175, 0.01);
  const Eigen::AlignedBox2d inside(Eigen::Vector2d(0.8, 0.8), Eigen::Vector2d(11.2, 5.2));
  EXPECT_EQ(InvalidPoses(FootprintChecker(map.Grid(), FootprintParams{}), inside), 0);
  const common::BuildingModel unknown = ramp_room(common::ComponentKind::kOther);
  const OccupancyMap flat(OccupancyMapParams{}, &unknown);
  EXPECT_GT(InvalidPoses(FootprintChecker(flat.Grid(), FootprintParams{}), inside), 100)
      << "without the floor component, the raised slab blocks";
}

// floor_C as built is inclined (the paper's location C; the smoke scenario's
// 0.3 deg roll). Sweeps over it must not turn the floor into obstacles; nor
// must a steeper 2 deg (+-6.8 cm), which a band starting at 4 cm would.
TEST(OccupancyMap, InclinedAsBuiltFloorDoesNotBlock) {
  // floor_C up to 12 cm from wall_C (y = 7.9), where 2 deg lift it by 6.4 cm.
  const Eigen::AlignedBox2d floor_c(Eigen::Vector2d(16.3, 4.3), Eigen::Vector2d(23.7, 7.78));
  auto obstacles_after_drive = [&](double roll_deg, double clearance_m) {
    sim::AsBuiltSpec spec;
    sim::ComponentDeviation tilt;
    tilt.component = "floor_C";
    tilt.rotation_rad = Eigen::Vector3d(roll_deg * M_PI / 180, 0, 0);
    spec.components.push_back(tilt);
    const auto world = waco::test::HallWorld(spec);
    OccupancyMapParams mp;
    mp.ground_clearance_m = clearance_m;
    OccupancyMap map(mp, &waco::test::HallSite().model);
    EXPECT_EQ(CountObstacles(*map.Grid(), floor_c), 0);
    for (const auto& s : test::DriveSweeps(*world, {{16.8, 6.0, 0.0}, {23.0, 6.0, 0.0}}, 2.5, 11))
      map.InsertScan(s.T_building_lidar, s.points_lidar);
    const int n = CountObstacles(*map.Grid(), floor_c);
    if (clearance_m == OccupancyMapParams{}.ground_clearance_m) {
      const FootprintChecker c(map.Grid(), FootprintParams{});
      EXPECT_EQ(InvalidPoses(c, Eigen::AlignedBox2d(Eigen::Vector2d(17.0, 5.0), Eigen::Vector2d(23.0, 6.5))), 0)
          << roll_deg << " deg";
    }
    return n;
  };
  const double clearance = OccupancyMapParams{}.ground_clearance_m;
  EXPECT_EQ(obstacles_after_drive(0.3, clearance), 0);
  EXPECT_EQ(obstacles_after_drive(2.0, clearance), 0);
  EXPECT_GT(obstacles_after_drive(2.0, 0.04), 20) << "the test would see a floor that blocks";
}

TEST(OccupancyMap, SweepsAddAnUnmodelledObstacle) {
  sim::AsBuiltSpec spec;
  sim::StaticObject crate;
  crate.name = "crate";
  crate.size_m = {0.8, 0.8, 0.8};
  crate.position_m = {10.0, 14.0, 0.4};
  spec.objects.push_back(crate);
  const auto world = waco::test::HallWorld(spec);
  OccupancyMap map(OccupancyMapParams{}, &waco::test::HallSite().model);
  const Eigen::AlignedBox2d at_crate(Eigen::Vector2d(9.55, 13.55), Eigen::Vector2d(10.45, 14.45));
  EXPECT_EQ(CountObstacles(*map.Grid(), at_crate), 0);
  const std::uint64_t v0 = map.version();
  const auto before = map.Grid();
  EXPECT_TRUE(FootprintChecker(before, FootprintParams{}).IsValid({10.0, 14.0, 0.0}));
  common::Rng rng(4);
  const BenchSweep sweep = test::Sweep(*world, {6.0, 14.0, 0.0}, rng);
  const ScanInsertStats st = map.InsertScan(sweep.T_building_lidar, sweep.points_lidar);
  EXPECT_EQ(st.status, ScanInsertStatus::kInserted);
  EXPECT_GT(st.grid_cells_changed, 0);
  EXPECT_GT(map.version(), v0);
  const auto after = map.Grid();
  EXPECT_NE(after.get(), before.get()) << "a new snapshot; the old one is unchanged";
  EXPECT_EQ(CountObstacles(*before, at_crate), 0);
  // The face towards the sensor (x = 9.6) is seen; the robot cannot stand there.
  EXPECT_GT(CountObstacles(*after, at_crate), 10);
  EXPECT_FALSE(FootprintChecker(after, FootprintParams{}).IsValid({10.0, 14.0, 0.0}));
  int face_voxels = 0;   // where the rings met the face (z = 1.1 m - 3.9 m tan(5..15 deg))
  for (double z = 0.025; z < 0.8; z += 0.05) face_voxels += map.VoxelOccupied({9.575, 14.0, z}) + map.VoxelOccupied({9.625, 14.0, z});
  EXPECT_GE(face_voxels, 4);
}

// wall_partition is in the model but not built: rays through it clear it. A
// 16-ring LiDAR crosses every voxel of the band only when close (2 deg between
// rings), so the wall disappears from the map in front of the approaching base.
TEST(OccupancyMap, SweepsClearAComponentThatIsNotBuilt) {
  sim::AsBuiltSpec spec;
  sim::ComponentDeviation gone;
  gone.component = "wall_partition";
  gone.removed = true;
  spec.components.push_back(gone);
  const auto world = waco::test::HallWorld(spec);
  OccupancyMap map(OccupancyMapParams{}, &waco::test::HallSite().model);
  const Eigen::AlignedBox2d near(Eigen::Vector2d(7.95, 4.5), Eigen::Vector2d(8.25, 5.5));
  const Eigen::AlignedBox2d all(Eigen::Vector2d(7.95, 2.5), Eigen::Vector2d(8.25, 8.5));
  const int near0 = CountObstacles(*map.Grid(), near), all0 = CountObstacles(*map.Grid(), all);
  ASSERT_GT(near0, 20);
  int cleared = 0;
  for (const auto& s : test::DriveSweeps(*world, {{3.0, 5.0, 0.0}, {7.0, 5.0, 0.0}}, 0.5, 3))
    cleared += map.InsertScan(s.T_building_lidar, s.points_lidar).cleared;
  EXPECT_GT(cleared, 1000);
  EXPECT_EQ(CellsDifferingFromARecount(map), 0) << "the incremental band counts drifted from the octree";
  const int near1 = CountObstacles(*map.Grid(), near), all1 = CountObstacles(*map.Grid(), all);
  std::printf("partition cells in the map: %d -> %d in front of the base, %d -> %d in all\n", near0, near1, all0, all1);
  EXPECT_LE(near1, near0 / 5) << "in front of the base (1.3 m from the lidar)";
  EXPECT_LT(all1, all0 * 3 / 4);
  // The walls that are there stay.
  EXPECT_GT(CountObstacles(*map.Grid(), Eigen::AlignedBox2d(Eigen::Vector2d(2.0, -0.1), Eigen::Vector2d(7.0, 0.04))), 90);
}

// A person walks across in front of the standing base and leaves: the cells
// the LiDAR saw them in are cleared by the same rings, in seconds. Voxels seen
// for 0.4 s saturate (9 misses to clear); rays cast to one endpoint per 0.2 m
// cell cross a given 5 cm voxel 5 m out in about one sweep of three. (Before
// the ray ends were drawn afresh per sweep, voxels on the sweep's seam were
// never cleared.)
TEST(OccupancyMap, TheTraceOfAPersonWhoWalkedOnIsCleared) {
  sim::AsBuiltSpec spec;
  sim::DynamicObstacle person;
  person.name = "person";
  person.path = {{0.0, 10.0, 12.0, 0.0}, {3.0, 10.0, 15.0, 0.0}, {4.0, 14.0, 15.0, 0.0}, {5.0, 14.0, 15.0, 0.0}};
  spec.dynamic_obstacles.push_back(person);
  const auto world = waco::test::HallWorld(spec);
  const sim::Vlp16Model lidar{sim::Vlp16Params{}};
  const common::Rigidd T = test::LidarPose({5.0, 14.0, 0.0});
  const Eigen::AlignedBox2d walked(Eigen::Vector2d(9.5, 11.5), Eigen::Vector2d(10.5, 15.5));   // clear of the walls
  for (double ray_voxel : {0.2, 0.1}) {
    OccupancyMapParams mp;
    mp.ray_voxel_m = ray_voxel;
    OccupancyMap map(mp, &waco::test::HallSite().model);
    common::Rng rng(1);
    int most = 0;
    double cleared_at = -1.0;
    for (int k = 0; k <= 80 && cleared_at < 0; ++k) {
      const double t = 0.1 * k;
      map.InsertScan(T, localization::RawPoints(lidar.Revolution(t, common::ToIsometry(T), *world, &rng)));
      const int n = CountObstacles(*map.Grid(), walked);
      if (t < 3.0) most = std::max(most, n);
      if (t > 3.0 && n == 0) cleared_at = t;
    }
    std::printf("ray_voxel_m %.1f: %d cells while walking, all cleared %.1f s after the person left x = 10\n", ray_voxel,
                most, cleared_at - 3.1);
    EXPECT_GT(most, 50) << "the person was in the map while walking";
    EXPECT_GT(cleared_at, 3.0) << "cleared within 8 s";
    EXPECT_LT(cleared_at - 3.1, ray_voxel > 0.15 ? 4.0 : 2.0);
  }
}

// No building model: the map is built from scratch while driving.
TEST(OccupancyMap, BuildsFromScratchWithoutAModel) {
  OccupancyMap map(OccupancyMapParams{}, nullptr);
  EXPECT_EQ(map.Grid()->nx(), 0);
  const auto world = waco::test::HallWorld();
  for (const auto& s : test::DriveSweeps(*world, {{3.0, 3.0, 0.0}, {6.0, 3.0, 0.0}}, 2.5, 21))
    map.InsertScan(s.T_building_lidar, s.points_lidar);
  const auto g = map.Grid();
  EXPECT_TRUE(g->Bounds().contains(Eigen::Vector2d(0.5, 0.5)));
  EXPECT_TRUE(g->Bounds().contains(Eigen::Vector2d(9.0, 6.0)));
  // wall_A's face (y = 0) along the drive, and wall_west's (x = 0).
  EXPECT_GT(CountObstacles(*g, Eigen::AlignedBox2d(Eigen::Vector2d(1.0, -0.06), Eigen::Vector2d(6.0, 0.04))), 90);
  EXPECT_GT(CountObstacles(*g, Eigen::AlignedBox2d(Eigen::Vector2d(-0.06, 1.0), Eigen::Vector2d(0.04, 5.0))), 70);
  const FootprintChecker c(g, FootprintParams{});
  EXPECT_EQ(InvalidPoses(c, Eigen::AlignedBox2d(Eigen::Vector2d(1.5, 1.5), Eigen::Vector2d(7.0, 2.5))), 0);
  EXPECT_FALSE(c.IsValid({3.0, 0.3, 0.0}));
  EXPECT_EQ(CellsDifferingFromARecount(map), 0);
  // The floor it saw is below the band.
  EXPECT_EQ(CountObstacles(*g, Eigen::AlignedBox2d(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(7.5, 4.0))), 0);
}

TEST(OccupancyMap, InsertScanStatusesAndRanges) {
  OccupancyMap map(OccupancyMapParams{}, nullptr);
  EXPECT_EQ(map.InsertScan(Eigen::Vector3d(0, 0, 1), {}).status, ScanInsertStatus::kNoPoints);
  EXPECT_EQ(map.InsertScan(Eigen::Vector3d(1e6, 0, 1), {Eigen::Vector3f(1, 1, 1)}).status,
            ScanInsertStatus::kOriginOutOfMap);
  const OccupancyMapParams p;
  const Eigen::Vector3d o(0, 0, 1.1);
  const ScanInsertStats st = map.InsertScan(
      o, {Eigen::Vector3f(0.2f, 0.f, 1.1f),                                     // closer than min_range_m: dropped
          Eigen::Vector3f(3.f, 0.f, 1.1f),                                      // a hit
          Eigen::Vector3f(static_cast<float>(p.max_range_m + 5), 1.f, 1.1f)});   // beyond: clears only
  EXPECT_EQ(st.status, ScanInsertStatus::kInserted);
  EXPECT_EQ(st.returns_used, 2);
  EXPECT_EQ(st.hit_voxels, 1);
  EXPECT_EQ(st.rays, 2);
  EXPECT_TRUE(map.VoxelOccupied({3.0, 0.0, 1.1}));
  EXPECT_FALSE(map.VoxelOccupied({p.max_range_m + 5, 1.0, 1.1}));
  // Three sweeps through the voxel clear it (one hit = +0.85, a miss -0.41).
  for (int i = 0; i < 3; ++i) map.InsertScan(o, {Eigen::Vector3f(5.f, 0.f, 1.1f)});
  EXPECT_FALSE(map.VoxelOccupied({3.0, 0.0, 1.1}));
  EXPECT_TRUE(map.VoxelOccupied({5.0, 0.0, 1.1}));
  // octree() brings the inner nodes up to date: the root's occupancy is the max.
  EXPECT_TRUE(map.octree().isNodeOccupied(map.octree().getRoot()));
}

// The robot's own footprint is set free (what a swinging arm or a jolt left
// there); what lies outside it, and the floor below the band, stay.
TEST(OccupancyMap, ClearFootprintFreesTheBaseAndNothingElse) {
  OccupancyMap map(OccupancyMapParams{}, &test::HallSite().model);
  const Pose2 pose{4.0, 3.0, 0.4};
  FootprintParams fp;
  fp.margin_m = 0.0;
  // Junk over the base, and a box beside it (1 m off to the robot's left).
  map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(3.8, 2.8, 0.3), Eigen::Vector3d(4.2, 3.2, 1.0)), true);
  const Eigen::Vector2d beside = Eigen::Vector2d(4.0, 3.0) + Eigen::Rotation2Dd(0.4) * Eigen::Vector2d(0.0, 1.0);
  map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(beside.x() - 0.1, beside.y() - 0.1, 0.3),
                                 Eigen::Vector3d(beside.x() + 0.1, beside.y() + 0.1, 1.0)),
             true);
  const FootprintChecker before(map.Grid(), fp);
  ASSERT_FALSE(before.IsValid(pose));
  const std::uint64_t v = map.version();
  const int cleared = map.ClearFootprint(pose, fp);
  EXPECT_EQ(cleared, 8 * 8 * 14) << "every voxel of the junk: 8 x 8 columns, 14 voxels of 5 cm in 0.3..1.0 m";
  EXPECT_GT(map.version(), v);
  EXPECT_TRUE(FootprintChecker(map.Grid(), fp).IsValid(pose));
  EXPECT_FALSE(map.VoxelOccupied({4.0, 3.0, 0.5}));
  EXPECT_TRUE(map.VoxelOccupied({beside.x(), beside.y(), 0.5})) << "outside the footprint";
  EXPECT_EQ(CellsDifferingFromARecount(map), 0);
  EXPECT_EQ(map.ClearFootprint(pose, fp), 0) << "nothing left to clear";
}

TEST(OccupancyMapParams, ValidateAndLoadNameTheField) {
  OccupancyMapParams p;
  p.ray_voxel_m = 0.01;   // below the voxel size
  try {
    p.Validate();
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ray_voxel_m"), std::string::npos) << e.what();
  }
  OccupancyMapParams q;
  common::LoadParams(YAML::Load("{resolution_m: 0.1, max_range_m: 10, exclude_components: [window_west]}"),
                     {"nav.yaml", "map"}, q);
  EXPECT_EQ(q.resolution_m, 0.1);
  EXPECT_EQ(q.exclude_components.size(), 1u);
  try {
    common::LoadParams(YAML::Load("{max_rang_m: 10}"), {"nav.yaml", "map"}, q);
    FAIL() << "accepted an unknown key";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("max_rang_m"), std::string::npos) << e.what();
  }
  OccupancyMapParams bad;
  bad.exclude_components = {"no_such_wall"};
  EXPECT_THROW(OccupancyMap(bad, &waco::test::HallSite().model), std::invalid_argument);
}

}  // namespace
}  // namespace waco::planning
