// RRT* in SE(2) on the seeded hall: paths between random free poses, statuses
// for walled-in goals and invalid poses, reproducibility, the motion model.

#include "waco/planning/planner.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "planning/planning_fixtures.hpp"
#include "waco/planning/occupancy_map.hpp"
#include "waco/planning/trajectory.hpp"

namespace waco::planning {
namespace {

using test::HallMap;

// Every motion of the path checked again, at a finer step than the planner's.
void ExpectPathValid(const FootprintChecker& checker, const std::vector<Pose2>& path, bool allow_reverse) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    EXPECT_TRUE(checker.MotionValid(path[i], path[i + 1], allow_reverse, 0.005)) << "motion " << i;
}

TEST(Planner, FindsPathsBetweenRandomFreePosesInTheHall) {
  const auto grid = HallMap().Grid();
  PlannerParams params;
  Planner planner(params);
  const FootprintChecker checker(grid, params.footprint);
  common::Rng rng(11);
  std::vector<double> first_ms;
  for (int q = 0; q < 8; ++q) {
    const Pose2 s = test::RandomFreePose(checker, test::HallBox(), rng);
    Pose2 g = test::RandomFreePose(checker, test::HallBox(), rng);
    while (std::hypot(g.x_m - s.x_m, g.y_m - s.y_m) < 6.0) g = test::RandomFreePose(checker, test::HallBox(), rng);
    GoalRegion goal;
    goal.pose = g;
    const PlanResult r = planner.Plan(grid, s, goal);
    ASSERT_EQ(r.status, PlanStatus::kSolved) << "query " << q << ": " << ToString(r.status);
    ASSERT_GE(r.path.size(), 2u);
    EXPECT_NEAR(r.path.front().x_m, s.x_m, 1e-9);
    EXPECT_NEAR(r.path.front().y_m, s.y_m, 1e-9);
    EXPECT_TRUE(goal.Contains(r.path.back()));
    EXPECT_EQ(r.path.back().x_m, g.x_m) << "on the approach pose itself";
    EXPECT_EQ(r.path.back().yaw_rad, g.yaw_rad);
    EXPECT_GT(r.first_solution_s, 0.0);
    EXPECT_LE(r.first_solution_s, r.planning_s);
    ExpectPathValid(checker, r.path, params.allow_reverse);
    // No shorter than the straight line, no detour beyond reason in an open hall.
    const double straight = std::hypot(g.x_m - s.x_m, g.y_m - s.y_m) / params.limits.v_max_mps;
    EXPECT_GE(r.cost_s, straight - 1e-9);
    EXPECT_LT(r.cost_s, 3.0 * straight + 2 * M_PI / params.limits.omega_max_radps);
    first_ms.push_back(1000 * r.first_solution_s);
    std::printf("query %d: (%.1f, %.1f) -> (%.1f, %.1f): first %.1f ms, total %.1f ms, %zu waypoints, %.1f s, %d solutions\n", q,
                s.x_m, s.y_m, g.x_m, g.y_m, 1000 * r.first_solution_s, 1000 * r.planning_s, r.path.size(), r.cost_s,
                r.solutions);
  }
}

// A ring of boxes around the goal: no path, and no path through the ring.
TEST(Planner, ReportsNoPathWhenTheGoalIsWalledIn) {
  OccupancyMap map(OccupancyMapParams{}, &test::HallSite().model);
  const Eigen::Vector2d c(20.0, 4.0);
  auto wall = [&](double x0, double y0, double x1, double y1) {
    map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, 0.2), Eigen::Vector3d(x1, y1, 1.0)), true);
  };
  wall(c.x() - 1.5, c.y() - 1.5, c.x() + 1.5, c.y() - 1.3);
  wall(c.x() - 1.5, c.y() + 1.3, c.x() + 1.5, c.y() + 1.5);
  wall(c.x() - 1.5, c.y() - 1.5, c.x() - 1.3, c.y() + 1.5);
  wall(c.x() + 1.3, c.y() - 1.5, c.x() + 1.5, c.y() + 1.5);
  GoalRegion goal;
  goal.pose = {c.x(), c.y(), 0.0};
  const Pose2 start{4.0, 3.0, 0.0};
  {
    Planner planner(PlannerParams{});
    const PlanResult r = planner.Plan(map.Grid(), start, goal);
    EXPECT_EQ(r.status, PlanStatus::kNoPath);
    EXPECT_TRUE(r.proven_unreachable);
    EXPECT_TRUE(r.path.empty());   // proven_unreachable: OMPL never ran (its time: waco bench planning)
  }
  {
    // Without the flood fill RRT* runs to its time limit and still returns no
    // path (never an approximate one that ends at the ring).
    PlannerParams p;
    p.reachability_check = false;
    p.first_solution_iterations = 0;   // the time limit alone
    p.time_limit_s = 0.3;
    Planner planner(p);
    const PlanResult r = planner.Plan(map.Grid(), start, goal);
    EXPECT_EQ(r.status, PlanStatus::kNoPath);
    EXPECT_FALSE(r.proven_unreachable);
    EXPECT_TRUE(r.path.empty());
    EXPECT_LT(r.first_solution_s, 0.0);
    EXPECT_GE(r.planning_s, 0.3);
  }
  {
    // With an iteration budget RRT* gives up after its iterations, the same on
    // any machine (the time limit is only its safety net; the time is printed).
    PlannerParams p;
    p.reachability_check = false;
    p.first_solution_iterations = 5000;
    Planner planner(p);
    const PlanResult r = planner.Plan(map.Grid(), start, goal);
    EXPECT_EQ(r.status, PlanStatus::kNoPath);
    EXPECT_LT(r.first_solution_s, 0.0);
    std::printf("%d iterations without a solution: %.2f s\n", p.first_solution_iterations, r.planning_s);
  }
  // A 1.5 m gap in the ring (wider than the 1.04 m footprint with margin): reachable.
  map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(c.x() - 0.75, c.y() - 1.6, 0.0), Eigen::Vector3d(c.x() + 0.75, c.y() - 1.2, 2.0)),
             false);
  Planner planner(PlannerParams{});
  const PlanResult r = planner.Plan(map.Grid(), start, goal);
  EXPECT_EQ(r.status, PlanStatus::kSolved);
  ExpectPathValid(FootprintChecker(map.Grid(), PlannerParams{}.footprint), r.path, true);
}

TEST(Planner, ReportsInvalidStartAndGoal) {
  Planner planner(PlannerParams{});
  const auto grid = HallMap().Grid();
  GoalRegion goal;
  goal.pose = {4.0, 3.0, 0.0};
  EXPECT_EQ(planner.Plan(grid, {12.0, 5.0, 0.0}, goal).status, PlanStatus::kInvalidStart) << "on column_2";
  goal.pose = {8.1, 5.0, 0.0};   // straddling the partition
  EXPECT_EQ(planner.Plan(grid, {4.0, 3.0, 0.0}, goal).status, PlanStatus::kInvalidGoal);
  // A goal region that reaches free space is fine even if its centre is not.
  goal.pose = {7.6, 5.0, 0.0};   // front (7.6 + 0.435 + margin) inside the partition
  goal.position_tolerance_m = 0.3;
  ASSERT_FALSE(FootprintChecker(grid, PlannerParams{}.footprint).IsValid(goal.pose));
  const PlanResult r = planner.Plan(grid, {4.0, 3.0, 0.0}, goal);
  EXPECT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_TRUE(goal.Contains(r.path.back()));
}

TEST(Planner, IsReproducibleForAFixedSeed) {
  const auto grid = HallMap().Grid();
  GoalRegion goal;
  goal.pose = {20.0, 12.0, 1.0};
  // Tie the result to the seed, not to how fast this machine found it.
  PlannerParams p;
  p.optimize_after_first_s = 0.0;
  p.time_limit_s = 5.0;
  Planner a(p), b(p);
  const PlanResult ra = a.Plan(grid, {3.0, 3.0, 0.0}, goal);
  const PlanResult rb = b.Plan(grid, {3.0, 3.0, 0.0}, goal);
  ASSERT_EQ(ra.status, PlanStatus::kSolved);
  ASSERT_EQ(ra.path.size(), rb.path.size());
  for (std::size_t i = 0; i < ra.path.size(); ++i) {
    EXPECT_EQ(ra.path[i].x_m, rb.path[i].x_m);
    EXPECT_EQ(ra.path[i].yaw_rad, rb.path[i].yaw_rad);
  }
}

// The base cannot turn in place with its front 0.2 m from a wall; it leaves in
// reverse, and the motion model says so.
TEST(Planner, LeavesAPoseInFrontOfAWallInReverse) {
  const auto grid = HallMap().Grid();
  PlannerParams p;
  const FootprintChecker checker(grid, p.footprint);
  // Facing wall_A (south, y = 0): front at 0.435 + 0.05 margin.
  const Pose2 start{3.0, 0.435 + 0.05 + 0.15, -M_PI / 2};
  ASSERT_TRUE(checker.IsValid(start));
  EXPECT_FALSE(checker.MotionValid(start, {3.0, start.y_m, M_PI / 2}, true, 0.01)) << "no room to turn";
  GoalRegion goal;
  goal.pose = {3.0, 4.0, M_PI / 2};
  Planner planner(p);
  const PlanResult r = planner.Plan(grid, start, goal);
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  const BaseTrajectory traj = TimeParameterize(r.path, p.limits, true, 0.0);
  double first_v = 0.0;
  for (const auto& s : traj.samples())
    if (std::abs(s.v_mps) > 1e-6) {
      first_v = s.v_mps;
      break;
    }
  EXPECT_LT(first_v, 0.0) << "backs away from the wall first";
  ExpectPathValid(checker, r.path, true);
}

// Parallel to a wall with the margin overlapping it (the bare base free): the
// heading leads nowhere, a small turn and a drive out does. The escape is the
// path's first motion, free for the bare base, and it ends farther from the wall.
TEST(Planner, EscapesSidewaysFromAWallBesideTheBase) {
  const auto grid = HallMap().Grid();
  PlannerParams p;
  FootprintParams bare_fp = p.footprint;
  bare_fp.margin_m = 0.0;
  const FootprintChecker checker(grid, p.footprint), bare(grid, bare_fp);
  // Along wall_A (y = 0; its face voxels span y 0..0.05), the right side 2 cm
  // from them: inside the 5 cm margin.
  const Pose2 start{3.0, -p.footprint.y_min_m + 0.07, 0.0};
  ASSERT_FALSE(checker.IsValid(start));
  ASSERT_TRUE(bare.IsValid(start));
  for (double d : {-0.5, 0.5}) ASSERT_FALSE(checker.IsValid({start.x_m + d, start.y_m, 0.0})) << "straight does not help";
  GoalRegion goal;
  goal.pose = {6.0, 4.0, M_PI / 2};
  Planner planner(p);
  const PlanResult r = planner.Plan(grid, start, goal);
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_EQ(r.path[0].x_m, start.x_m);
  EXPECT_EQ(r.path[0].y_m, start.y_m);
  const Pose2& out = r.path[1];
  EXPECT_TRUE(checker.IsValid(out));
  EXPECT_GT(out.y_m, start.y_m + 0.01) << "away from the wall";
  EXPECT_LE(std::hypot(out.x_m - start.x_m, out.y_m - start.y_m), p.max_escape_m + 1e-9);
  EXPECT_LE(std::abs(out.yaw_rad - start.yaw_rad), p.max_escape_turn_rad + 1e-9);
  EXPECT_TRUE(bare.MotionValid(start, out, true, 0.005));
  for (std::size_t i = 1; i + 1 < r.path.size(); ++i)
    EXPECT_TRUE(checker.MotionValid(r.path[i], r.path[i + 1], true, 0.005)) << "motion " << i;
  // Without the turn the escape is the old straight one, and fails here.
  PlannerParams straight = p;
  straight.max_escape_turn_rad = 0.0;
  EXPECT_EQ(Planner(straight).Plan(grid, start, goal).status, PlanStatus::kInvalidStart);
}

// A wall within a cell of the base: the coarse map says the bare base overlaps
// it (the cell spans y -0.50..-0.45, the base reaches -0.455). The start may
// escape, no deeper into the cell; with no overlap allowed it is a stop.
TEST(Planner, EscapesFromAStartThatOverlapsACellOfAWallBesideIt) {
  OccupancyMap map(OccupancyMapParams{}, nullptr);
  map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(1.0, -0.5, 0.2), Eigen::Vector3d(5.0, -0.45, 1.0)), true);
  PlannerParams p;
  FootprintParams bare_fp = p.footprint;
  bare_fp.margin_m = 0.0;
  const Pose2 start{3.0, 0.0, 0.0};
  ASSERT_FALSE(FootprintChecker(map.Grid(), bare_fp).IsValid(start));
  GoalRegion goal;
  goal.pose = {7.0, 2.0, 0.0};
  const PlanResult r = Planner(p).Plan(map.Grid(), start, goal);
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_GT(r.path[1].y_m, start.y_m) << "away from the wall";
  const FootprintChecker checker(map.Grid(), p.footprint);
  EXPECT_TRUE(checker.IsValid(r.path[1]));
  PlannerParams strict = p;
  strict.max_escape_overlap_m = 0.0;
  EXPECT_EQ(Planner(strict).Plan(map.Grid(), start, goal).status, PlanStatus::kInvalidStart);
}

// The map of navigation_random_goals (seed 8) where the robot stood for its
// last ten goals: the base faces west just south of a partition's end, the end
// inside its 10 cm margin on the right. The cheapest escape (a 15 deg turn past
// -180 deg and 2.5 cm back) ended in no_path; escapes now end escape_clearance_m
// clear of the margin. That no_path came from the escape's heading reaching
// OMPL unwrapped (below -pi), not from the pose: wrapped, it plans as well.
TEST(Planner, EscapesBesideAWallsEndToAPoseItCanTurnFrom) {
  const double res = 0.05;
  const Eigen::Vector2d origin(4.0, -0.75);
  const int nx = 140, ny = 120;
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(nx) * ny, 0);
  auto fill = [&](double x0, double x1, double y0, double y1) {   // cells whose centres lie in the box
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) {
        const double x = origin.x() + (ix + 0.5) * res, y = origin.y() + (iy + 0.5) * res;
        if (x > x0 && x < x1 && y > y0 && y < y1) cells[static_cast<std::size_t>(iy) * nx + ix] = 1;
      }
  };
  fill(4.0, 11.0, -0.25, 0.05);   // the hall's south wall
  fill(7.95, 8.25, 2.5, 5.25);    // the partition, its ragged end as the LiDAR drew it
  fill(8.0, 8.25, 2.45, 2.5);
  fill(8.0, 8.05, 2.4, 2.45);
  fill(8.15, 8.2, 2.4, 2.45);
  const auto grid = std::make_shared<const ObstacleGrid>(res, origin, nx, ny, std::move(cells));
  PlannerParams p;
  p.footprint.margin_m = 0.1;   // the manager's navigation margin
  p.first_solution_iterations = 20000;
  FootprintParams bare_fp = p.footprint;
  bare_fp.margin_m = 0.0;
  const FootprintChecker checker(grid, p.footprint), bare(grid, bare_fp);
  const Pose2 start{7.806, 1.876, -3.123};
  ASSERT_FALSE(checker.IsValid(start));
  ASSERT_TRUE(bare.IsValid(start));
  GoalRegion goal;
  goal.pose = {5.948, 1.818, 2.860};
  const PlanResult r = Planner(p).Plan(grid, start, goal);
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  ASSERT_GE(r.path.size(), 3u);
  FootprintParams roomy_fp = p.footprint;
  roomy_fp.margin_m += p.escape_clearance_m;
  EXPECT_TRUE(FootprintChecker(grid, roomy_fp).IsValid(r.path[1])) << "the escape ends clear of the margin";
  EXPECT_TRUE(bare.MotionValid(start, r.path[1], true, 0.005));
  for (std::size_t i = 1; i + 1 < r.path.size(); ++i)
    EXPECT_TRUE(checker.MotionValid(r.path[i], r.path[i + 1], true, 0.005)) << "motion " << i;
  // The old choice, the cheapest pose just valid (a 15 deg turn to -193.9 deg),
  // left the planner stuck only because its heading went to OMPL unwrapped,
  // outside SO(2)'s [-pi, pi): RRT* had no valid start. Wrapped, it plans too.
  PlannerParams tight = p;
  tight.escape_clearance_m = 0.0;
  const PlanResult t = Planner(tight).Plan(grid, start, goal);
  ASSERT_EQ(t.status, PlanStatus::kSolved);
  ASSERT_GE(t.path.size(), 3u);
  EXPECT_NEAR(t.path[1].yaw_rad, common::WrapAngle(start.yaw_rad - 15 * M_PI / 180), 1e-9);
  for (const Pose2& q : t.path) EXPECT_LE(std::abs(q.yaw_rad), M_PI);
  EXPECT_TRUE(bare.MotionValid(start, t.path[1], true, 0.005));
  for (std::size_t i = 1; i + 1 < t.path.size(); ++i)
    EXPECT_TRUE(checker.MotionValid(t.path[i], t.path[i + 1], true, 0.005)) << "motion " << i;
}

// Without a building model: an empty map plans straight; a wall seen later is
// driven around within the margin the planner keeps around start and goal.
TEST(Planner, PlansOnAMapBuiltFromScratch) {
  OccupancyMap map(OccupancyMapParams{}, nullptr);
  Planner planner(PlannerParams{});
  GoalRegion goal;
  goal.pose = {7.0, 0.0, 0.0};
  const PlanResult open = planner.Plan(map.Grid(), {3.0, 0.0, 0.0}, goal);
  ASSERT_EQ(open.status, PlanStatus::kSolved);
  EXPECT_NEAR(open.cost_s, 4.0 / PlannerParams{}.limits.v_max_mps, 0.2) << "straight ahead";
  map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(5.0, -1.0, 0.2), Eigen::Vector3d(5.2, 1.0, 1.0)), true);
  const PlanResult around = planner.Plan(map.Grid(), {3.0, 0.0, 0.0}, goal);
  ASSERT_EQ(around.status, PlanStatus::kSolved);
  ExpectPathValid(FootprintChecker(map.Grid(), PlannerParams{}.footprint), around.path, true);
  double max_abs_y = 0;
  for (const auto& p : around.path) max_abs_y = std::max(max_abs_y, std::abs(p.y_m));
  EXPECT_GT(max_abs_y, 1.0 + 0.45);
}

// Headings at and beyond +-180 deg (a goal of 180 deg aborted inside OMPL's
// SO(2) space, whose bounds are [-pi, pi)): the plan succeeds, and the path
// ends on the goal's heading modulo a turn.
TEST(Planner, PlansToGoalsWithHeadingsAtAndBeyondAHalfTurn) {
  const auto grid = HallMap().Grid();
  PlannerParams p;
  p.optimize_after_first_iterations = 200;
  const FootprintChecker checker(grid, p.footprint);
  for (const double start_yaw : {0.0, M_PI, -M_PI, 3 * M_PI})
    for (const double goal_yaw : {M_PI, -M_PI, 3 * M_PI, 200.0 * M_PI / 180.0, -7.0, 540.0 * M_PI / 180.0, 1e6}) {
      SCOPED_TRACE(testing::Message() << "start yaw " << start_yaw << ", goal yaw " << goal_yaw);
      const Pose2 start{3.0, 3.0, start_yaw};
      GoalRegion goal;
      goal.pose = {6.0, 4.0, goal_yaw};
      ASSERT_TRUE(checker.IsValid(start) && checker.IsValid(goal.pose));
      Planner planner(p);
      const PlanResult r = planner.Plan(grid, start, goal);
      ASSERT_EQ(r.status, PlanStatus::kSolved) << ToString(r.status);
      ASSERT_GE(r.path.size(), 2u);
      EXPECT_TRUE(goal.Contains(r.path.back()));
      EXPECT_NEAR(r.path.back().x_m, goal.pose.x_m, 1e-9);
      EXPECT_NEAR(r.path.back().y_m, goal.pose.y_m, 1e-9);
      EXPECT_NEAR(common::WrapAngle(r.path.back().yaw_rad - goal_yaw), 0.0, 1e-9);
      for (const Pose2& q : r.path) {
        EXPECT_TRUE(std::isfinite(q.yaw_rad));
        EXPECT_LE(std::abs(q.yaw_rad), M_PI + 1e-12) << "headings leave the planner wrapped";
      }
      ExpectPathValid(checker, r.path, p.allow_reverse);
    }
}

// NaN and infinite poses are refused with a status, before OMPL sees them.
TEST(Planner, RefusesNonFiniteStartsAndGoals) {
  const auto grid = HallMap().Grid();
  Planner planner(PlannerParams{});
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  GoalRegion goal;
  goal.pose = {6.0, 4.0, M_PI};
  for (const Pose2& bad : {Pose2{3.0, 3.0, nan}, Pose2{3.0, 3.0, inf}, Pose2{3.0, 3.0, -inf}, Pose2{nan, 3.0, 0.0}}) {
    EXPECT_EQ(planner.Plan(grid, bad, goal).status, PlanStatus::kInvalidStart);
    GoalRegion g = goal;
    g.pose = bad;
    const PlanResult r = planner.Plan(grid, {3.0, 3.0, 0.0}, g);
    EXPECT_EQ(r.status, PlanStatus::kInvalidGoal);
    EXPECT_TRUE(r.path.empty());
  }
}

}  // namespace
}  // namespace waco::planning
