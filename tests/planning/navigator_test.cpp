// Re-planning on map updates: a sweep that puts a box on the path triggers a new
// plan around it; a walled-off goal gives a status and no path, and the
// navigator retries when the way opens; the update-rate policy; arrival.

#include "waco/planning/navigator.hpp"

#include <gtest/gtest.h>

#include "planning/planning_fixtures.hpp"
#include "waco/common/config.hpp"

namespace waco::planning {
namespace {

double MinDistanceTo(const BaseTrajectory& t, double x, double y) {
  double best = 1e300;
  for (const auto& s : t.samples()) best = std::min(best, std::hypot(s.x_m - x, s.y_m - y));
  return best;
}

// The north lane of the hall (y 12.2..16 between column_4 and the north wall).
const Pose2 kStart{3.0, 14.5, 0.0};
const Pose2 kGoalPose{14.0, 14.5, 0.0};

// A goal a thousand kilometres away is refused before any planning, naming how
// far outside the map it lies (issue #23: it cost 7 s of planning per
// simulated second); one just outside the hall's map is still planned for.
TEST(Navigator, RefusesAGoalFarOutsideTheMapWithoutPlanning) {
  Navigator nav(NavigatorParams{}, &waco::test::HallSite().model);
  GoalRegion far;
  far.pose = {1e6, 14.5, 0.0};
  EXPECT_EQ(nav.SetGoal(far, kStart, 0.0), NavStatus::kInvalidGoal);
  EXPECT_NE(nav.no_path_reason().find("m outside the known map (limit 20 m"), std::string::npos) << nav.no_path_reason();
  ASSERT_TRUE(nav.last_plan().has_value());
  EXPECT_EQ(nav.last_plan()->planning_s, 0.0) << "nothing was planned";
  EXPECT_TRUE(nav.trajectory().samples().empty());

  GoalRegion near = far;
  near.pose = {3.0, nav.map().Grid()->Bounds().max().y() + 1.0, 0.0};   // 1 m past the map's edge
  const NavStatus s = nav.SetGoal(near, kStart, 1.0);
  EXPECT_NE(s, NavStatus::kInvalidGoal) << nav.no_path_reason();
  EXPECT_EQ(nav.no_path_reason().find("outside the known map"), std::string::npos);
}

TEST(Navigator, ReplansWhenASweepPutsABoxOnThePath) {
  Navigator nav(NavigatorParams{}, &waco::test::HallSite().model);
  GoalRegion goal;
  goal.pose = kGoalPose;
  ASSERT_EQ(nav.SetGoal(goal, kStart, 0.0), NavStatus::kFollowing);
  const BaseTrajectory first = nav.trajectory();
  const std::uint64_t id = nav.trajectory_id();
  ASSERT_LT(MinDistanceTo(first, 8.0, 14.5), 0.5) << "the open lane is the way";

  // A crate the model lacks, on the lane, seen from the start.
  sim::AsBuiltSpec spec;
  spec.objects.push_back(test::LaneCrate());
  const auto world = waco::test::HallWorld(spec);
  common::Rng rng(8);
  const BenchSweep sweep = test::Sweep(*world, kStart, rng);
  const NavUpdate u = nav.OnScan(sweep.T_building_lidar, sweep.points_lidar, kStart, 0.1);
  EXPECT_TRUE(u.map_updated);
  EXPECT_GT(u.scan.grid_cells_changed, 0);
  ASSERT_GE(u.collision_index, 0) << "the old trajectory runs into the crate";
  EXPECT_NEAR(first.samples()[u.collision_index].x_m, 7.5 - 0.485, 0.15) << "where the front meets the crate's face";
  EXPECT_TRUE(u.replanned);
  ASSERT_TRUE(u.plan.has_value());
  EXPECT_EQ(u.plan->status, PlanStatus::kSolved);
  EXPECT_EQ(nav.status(), NavStatus::kFollowing);
  EXPECT_EQ(nav.replans(), 1);
  EXPECT_NE(nav.trajectory_id(), id);
  // The new trajectory starts where the base is, now, and is free on the new map.
  EXPECT_NEAR(nav.trajectory().samples().front().x_m, kStart.x_m, 1e-9);
  EXPECT_EQ(nav.trajectory().start_time_s(), 0.1);
  const FootprintChecker checker(nav.map().Grid(), NavigatorParams{}.planner.footprint);
  EXPECT_EQ(FirstCollision(checker, nav.trajectory(), 0), -1);
  EXPECT_GT(MinDistanceTo(nav.trajectory(), 8.0, 14.5), 0.5 + 0.45) << "around the crate";
  EXPECT_TRUE(goal.Contains(nav.trajectory().samples().back().pose()));

  // The same view again: nothing new on the path, no re-plan.
  const BenchSweep again = test::Sweep(*world, kStart, rng);
  const NavUpdate v = nav.OnScan(again.T_building_lidar, again.points_lidar, kStart, 0.2);
  EXPECT_EQ(v.collision_index, -1);
  EXPECT_FALSE(v.replanned);
  EXPECT_EQ(nav.replans(), 1);
}

TEST(Navigator, ReportsNoPathWhenTheGoalIsWalledOffAndRetries) {
  NavigatorParams p;
  p.blocked_retry_period_s = 1.0;
  Navigator nav(p, &waco::test::HallSite().model);
  GoalRegion goal;
  goal.pose = kGoalPose;
  ASSERT_EQ(nav.SetGoal(goal, kStart, 0.0), NavStatus::kFollowing);
  // Something closes the lane across its full width (y 12.2 .. 16).
  const Eigen::AlignedBox3d barrier(Eigen::Vector3d(10.0, 8.5, 0.2), Eigen::Vector3d(10.3, 16.0, 1.0));
  // ... and the column_3 gap to the south side of the hall, too: the goal is walled off.
  const Eigen::AlignedBox3d south(Eigen::Vector3d(10.0, 8.5, 0.2), Eigen::Vector3d(16.0, 8.8, 1.0));
  const Eigen::AlignedBox3d east(Eigen::Vector3d(16.0, 8.5, 0.2), Eigen::Vector3d(16.3, 16.0, 1.0));
  nav.map().SetBox(barrier, true);
  nav.map().SetBox(south, true);
  nav.map().SetBox(east, true);
  const NavUpdate u = nav.OnMapUpdated(kStart, 1.0);
  EXPECT_GE(u.collision_index, 0);
  EXPECT_TRUE(u.replanned);
  EXPECT_EQ(u.plan->status, PlanStatus::kNoPath);
  EXPECT_EQ(nav.status(), NavStatus::kNoPath);
  EXPECT_TRUE(nav.trajectory().empty()) << "no path rather than one through the barrier";
  // Too soon to retry.
  EXPECT_FALSE(nav.OnMapUpdated(kStart, 1.5).replanned);
  // The barrier goes (a cart moved on): the next retry finds the way.
  nav.map().SetBox(barrier, false);
  const NavUpdate w = nav.OnMapUpdated(kStart, 2.1);
  EXPECT_TRUE(w.replanned);
  EXPECT_EQ(nav.status(), NavStatus::kFollowing);
  EXPECT_FALSE(nav.trajectory().empty());
  EXPECT_EQ(nav.replans(), 2);
}

TEST(Navigator, InsertsEveryNthSweepAndReportsArrival) {
  NavigatorParams p;
  p.map_update_every_n_scans = 3;
  Navigator nav(p, &waco::test::HallSite().model);
  GoalRegion goal;
  goal.pose = {5.0, 14.5, 0.0};
  ASSERT_EQ(nav.SetGoal(goal, kStart, 0.0), NavStatus::kFollowing);
  const auto world = waco::test::HallWorld();
  common::Rng rng(2);
  const BenchSweep s = test::Sweep(*world, kStart, rng);
  int inserted = 0;
  for (int i = 0; i < 7; ++i) inserted += nav.OnScan(s.T_building_lidar, s.points_lidar, kStart, 0.1 * i).map_updated;
  EXPECT_EQ(inserted, 3) << "sweeps 0, 3, 6";
  EXPECT_EQ(nav.map().scans_inserted(), 3);
  // Walking the base along the trajectory: progress follows, then arrival.
  const BaseTrajectory t = nav.trajectory();
  for (const auto& smp : t.samples()) {
    EXPECT_NE(nav.status(), NavStatus::kArrived) << "not before the goal region";
    if (goal.Contains(smp.pose())) break;
    nav.OnMapUpdated(smp.pose(), smp.t_s);
  }
  nav.OnMapUpdated(t.samples().back().pose(), t.end_time_s());
  EXPECT_GE(nav.progress_index() + 5, t.samples().size());
  EXPECT_EQ(nav.status(), NavStatus::kArrived);
  // A goal inside a column: invalid goal, no trajectory.
  GoalRegion bad;
  bad.pose = {12.0, 11.0, 0.0};
  EXPECT_EQ(nav.SetGoal(bad, goal.pose, 50.0), NavStatus::kInvalidGoal);
  EXPECT_TRUE(nav.trajectory().empty());
  nav.ClearGoal();
  EXPECT_EQ(nav.status(), NavStatus::kIdle);
}

// Voxels left inside the base (an arm self-hit the filter missed) would make
// every later start invalid while the robot stands still; each insertion
// clears them, and the navigator plans again.
TEST(Navigator, ClearsItsOwnFootprintOnEachInsertion) {
  Navigator nav(NavigatorParams{}, &waco::test::HallSite().model);
  nav.map().SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(kStart.x_m - 0.2, kStart.y_m - 0.2, 0.6),
                                       Eigen::Vector3d(kStart.x_m + 0.2, kStart.y_m + 0.2, 0.9)),
                   true);
  GoalRegion goal;
  goal.pose = kGoalPose;
  ASSERT_EQ(nav.SetGoal(goal, kStart, 0.0), NavStatus::kInvalidStart);
  const auto world = waco::test::HallWorld();
  common::Rng rng(4);
  const BenchSweep s = test::Sweep(*world, kStart, rng);
  const NavUpdate u = nav.OnScan(s.T_building_lidar, s.points_lidar, kStart, 1.5);
  EXPECT_EQ(u.footprint_cleared, 8 * 8 * 6);
  EXPECT_TRUE(u.replanned);
  EXPECT_EQ(nav.status(), NavStatus::kFollowing);
  NavigatorParams off;
  off.clear_own_footprint = false;
  Navigator keeps(off, &waco::test::HallSite().model);
  keeps.map().SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(kStart.x_m - 0.2, kStart.y_m - 0.2, 0.6),
                                         Eigen::Vector3d(kStart.x_m + 0.2, kStart.y_m + 0.2, 0.9)),
                     true);
  ASSERT_EQ(keeps.SetGoal(goal, kStart, 0.0), NavStatus::kInvalidStart);
  EXPECT_EQ(keeps.OnScan(s.T_building_lidar, s.points_lidar, kStart, 1.5).footprint_cleared, 0);
  EXPECT_EQ(keeps.status(), NavStatus::kInvalidStart);
}

// Pipelined: a sweep's insertion is reported (and the trajectory checked
// against it) by the next OnScan; the outcome is the synchronous one, one
// sweep later.
TEST(Navigator, PipelinedUpdatesReportTheSweepOneCallLater) {
  NavigatorParams p;
  p.pipeline_map_updates = true;
  Navigator nav(p, &waco::test::HallSite().model);
  GoalRegion goal;
  goal.pose = kGoalPose;
  ASSERT_EQ(nav.SetGoal(goal, kStart, 0.0), NavStatus::kFollowing);
  sim::AsBuiltSpec spec;
  spec.objects.push_back(test::LaneCrate());
  const auto world = waco::test::HallWorld(spec);
  common::Rng rng(8);
  const BenchSweep sweep = test::Sweep(*world, kStart, rng);
  const NavUpdate first = nav.OnScan(sweep.T_building_lidar, sweep.points_lidar, kStart, 0.1);
  EXPECT_FALSE(first.map_updated) << "the insertion is still running";
  EXPECT_FALSE(first.replanned);
  const NavUpdate second = nav.OnScan(sweep.T_building_lidar, sweep.points_lidar, kStart, 0.2);
  EXPECT_TRUE(second.map_updated);
  EXPECT_GT(second.scan.grid_cells_changed, 0);
  EXPECT_TRUE(second.replanned) << "the old trajectory runs into the crate";
  EXPECT_EQ(nav.status(), NavStatus::kFollowing);
  EXPECT_GT(MinDistanceTo(nav.trajectory(), 8.0, 14.5), 0.5 + 0.45) << "around the crate";
  EXPECT_EQ(nav.map().scans_inserted(), 2) << "map() completes the second sweep's insertion";
}

// A start inside the margin (beside the north wall) plans with an escape whose
// first samples are invalid with the margin by design: the sweeps that follow
// must not re-plan it again and again.
TEST(Navigator, AnEscapeIsNotReplannedOnEverySweep) {
  Navigator nav(NavigatorParams{}, &waco::test::HallSite().model);
  const FootprintParams& fp = NavigatorParams{}.planner.footprint;
  // wall_north (x -0.25..2) has its face at y = 16 (face voxels 16.0..16.05):
  // the left side 2 cm from them.
  const Pose2 start{1.2, 16.0 - fp.y_max_m - 0.02, 0.0};
  ASSERT_FALSE(FootprintChecker(nav.map().Grid(), fp).IsValid(start));
  GoalRegion goal;
  goal.pose = {4.0, 13.0, 0.0};
  ASSERT_EQ(nav.SetGoal(goal, start, 0.0), NavStatus::kFollowing);
  const auto world = waco::test::HallWorld();
  common::Rng rng(5);
  const BenchSweep s = test::Sweep(*world, start, rng);
  // The first sweep adds the wall's own returns (its face voxels move): one
  // re-plan may follow; after that the map is steady and so is the plan.
  nav.OnScan(s.T_building_lidar, s.points_lidar, start, 0.1);
  const int after_first = nav.replans();
  EXPECT_LE(after_first, 1);
  for (int i = 2; i <= 6; ++i) {
    const NavUpdate u = nav.OnScan(s.T_building_lidar, s.points_lidar, start, 0.1 * i);
    EXPECT_FALSE(u.replanned) << "sweep " << i;
  }
  EXPECT_EQ(nav.replans(), after_first);
}

TEST(NavigatorParams, ValidateNamesTheField) {
  NavigatorParams p;
  p.planner.limits.v_max_mps = -1.0;
  try {
    p.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("v_max_mps"), std::string::npos) << e.what();
  }
  NavigatorParams q;
  common::LoadParams(YAML::Load(R"(
map: {resolution_m: 0.05, max_range_m: 10.0}
planner: {time_limit_s: 0.5, footprint: {margin_m: 0.08}, limits: {v_max_mps: 0.4}}
map_update_every_n_scans: 2
)"),
                     {"nav.yaml", "navigation"}, q);
  EXPECT_EQ(q.map.max_range_m, 10.0);
  EXPECT_EQ(q.planner.footprint.margin_m, 0.08);
  EXPECT_EQ(q.planner.limits.v_max_mps, 0.4);
  EXPECT_EQ(q.map_update_every_n_scans, 2);
  try {
    common::LoadParams(YAML::Load("planner: {limits: {v_max: 1}}"), {"nav.yaml", "navigation"}, q);
    FAIL();
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("navigation.planner.limits.v_max"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace waco::planning
