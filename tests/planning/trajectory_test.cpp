// The motion model and the time parameterization: turn-drive-turn
// decomposition, trapezoidal profiles, limits, waypoints, interpolation, and
// the remaining-path collision check.

#include "waco/planning/trajectory.hpp"

#include <gtest/gtest.h>

#include "planning/planning_fixtures.hpp"

namespace waco::planning {
namespace {

TEST(Motion, DecomposesIntoTurnDriveTurn) {
  const TurnDriveTurn m = Decompose({0, 0, 0}, {0, 2, M_PI}, false);
  EXPECT_NEAR(m.turn1_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(m.distance_m, 2.0, 1e-12);
  EXPECT_NEAR(m.turn2_rad, M_PI / 2, 1e-12);
  // Backwards costs no turning at all here.
  const TurnDriveTurn r = Decompose({0, 0, 0}, {-1, 0, 0}, true);
  EXPECT_NEAR(r.distance_m, -1.0, 1e-12);
  EXPECT_NEAR(r.TotalTurn(), 0.0, 1e-12);
  EXPECT_NEAR(Decompose({0, 0, 0}, {-1, 0, 0}, false).TotalTurn(), 2 * M_PI, 1e-12);
  // A pure turn.
  const TurnDriveTurn t = Decompose({1, 1, 3.0}, {1, 1, -3.0}, true);
  EXPECT_EQ(t.distance_m, 0.0);
  EXPECT_NEAR(t.turn2_rad, 2 * M_PI - 6.0, 1e-12) << "the short way round";
  // The poses visited end exactly at b.
  Pose2 last;
  ForEachPoseOnMotion({0, 0, 0}, Decompose({0, 0, 0}, {1, 1, 1}, true), 0.01, 0.01, [&](const Pose2& p) {
    last = p;
    return true;
  });
  EXPECT_NEAR(last.x_m, 1, 1e-12);
  EXPECT_NEAR(last.y_m, 1, 1e-12);
  EXPECT_NEAR(last.yaw_rad, 1, 1e-12);
}

TEST(TrapezoidProfile, ReachesTheDistanceWithinLimits) {
  for (double d : {0.05, 0.5, 3.0}) {
    const TrapezoidProfile p(d, 0.5, 0.5);
    EXPECT_NEAR(p.Position(p.Duration()), d, 1e-12);
    EXPECT_LE(p.v_peak, 0.5 + 1e-12);
    double prev_v = 0.0;
    for (double t = 0.0; t <= p.Duration(); t += 1e-3) {
      EXPECT_LE(p.Speed(t), 0.5 + 1e-12);
      EXPECT_LE(std::abs(p.Speed(t) - prev_v), 0.5 * 1e-3 + 1e-9);
      prev_v = p.Speed(t);
    }
  }
  // Long enough to cruise: 1 s up, 1 s down, 5 s at 0.5 m/s.
  EXPECT_NEAR(TrapezoidProfile(3.0, 0.5, 0.5).Duration(), 7.0, 1e-12);
}

TEST(BaseTrajectory, RespectsTheLimitsAndPassesThroughTheWaypoints) {
  const BaseLimits lim;
  const std::vector<Pose2> path = {{1, 1, 0}, {4, 1, 0.3}, {4, 5, 2.0}, {2, 5.5, -2.5}};
  const BaseTrajectory traj = TimeParameterize(path, lim, true, 10.0, 0.05);
  ASSERT_FALSE(traj.empty());
  EXPECT_EQ(traj.start_time_s(), 10.0);
  const auto& s = traj.samples();
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double dt = s[i].t_s - s[i - 1].t_s;
    ASSERT_GT(dt, 0.0);
    EXPECT_LE(dt, 0.05 + 1e-9);
    EXPECT_LE(std::abs(s[i].v_mps), lim.v_max_mps + 1e-9);
    EXPECT_LE(std::abs(s[i].omega_radps), lim.omega_max_radps + 1e-9);
    EXPECT_LE(std::abs(s[i].v_mps - s[i - 1].v_mps), lim.a_max_mps2 * dt + 1e-9);
    EXPECT_LE(std::abs(s[i].omega_radps - s[i - 1].omega_radps), lim.alpha_max_radps2 * dt + 1e-9);
    // Unicycle: never sideways, and never turning while driving.
    const double dx = s[i].x_m - s[i - 1].x_m, dy = s[i].y_m - s[i - 1].y_m;
    EXPECT_NEAR(-std::sin(s[i].yaw_rad) * dx + std::cos(s[i].yaw_rad) * dy, 0.0, 1e-9);
    EXPECT_TRUE(std::abs(s[i].v_mps) < 1e-12 || std::abs(s[i].omega_radps) < 1e-12);
    // The position follows the speed (trapezoidal rule, exact for linear v).
    EXPECT_NEAR(std::cos(s[i].yaw_rad) * dx + std::sin(s[i].yaw_rad) * dy, 0.5 * (s[i].v_mps + s[i - 1].v_mps) * dt, 2e-3);
  }
  for (const auto& w : path) {
    bool found = false;
    for (const auto& x : s)
      found |= std::abs(x.x_m - w.x_m) < 1e-12 && std::abs(x.y_m - w.y_m) < 1e-12 &&
               std::abs(common::WrapAngle(x.yaw_rad - w.yaw_rad)) < 1e-12 && x.v_mps == 0 && x.omega_radps == 0;
    EXPECT_TRUE(found) << "waypoint (" << w.x_m << ", " << w.y_m << ") at rest";
  }
  EXPECT_EQ(s.front().v_mps, 0.0);
  EXPECT_EQ(s.back().v_mps, 0.0);
  // At(): interpolation, clamped outside.
  const BaseSample mid = traj.At(0.5 * (s[10].t_s + s[11].t_s));
  EXPECT_NEAR(mid.x_m, 0.5 * (s[10].x_m + s[11].x_m), 1e-12);
  EXPECT_EQ(traj.At(0.0).x_m, 1.0);
  EXPECT_EQ(traj.At(1e9).y_m, 5.5);
  EXPECT_EQ(traj.At(1e9).v_mps, 0.0);
  EXPECT_EQ(traj.IndexAt(s[7].t_s), 7u);
}

TEST(BaseTrajectory, FirstCollisionFindsTheBlockedSample) {
  OccupancyMap map(OccupancyMapParams{}, nullptr);
  const BaseTrajectory traj = TimeParameterize({{0, 0, 0}, {6, 0, 0}}, BaseLimits{}, true, 0.0);
  map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, 0.0), Eigen::Vector3d(-0.9, 1, 0.5)), true);   // behind
  const FootprintChecker clear(map.Grid(), FootprintParams{});
  EXPECT_EQ(FirstCollision(clear, traj, 0), -1);
  map.SetBox(Eigen::AlignedBox3d(Eigen::Vector3d(4.0, -0.2, 0.2), Eigen::Vector3d(4.4, 0.2, 1.0)), true);
  const FootprintChecker blocked(map.Grid(), FootprintParams{});
  const long i = FirstCollision(blocked, traj, 0);
  ASSERT_GE(i, 0);
  // The front edge (x + 0.485) meets the box at x = 4.0.
  EXPECT_NEAR(traj.samples()[i].x_m, 4.0 - 0.485, 0.03);
  EXPECT_EQ(FirstCollision(blocked, traj, traj.samples().size() - 1), -1) << "past the box";
  EXPECT_EQ(FirstCollision(clear, traj, i), -1) << "the old snapshot is unchanged";
}

}  // namespace
}  // namespace waco::planning
