// End to end in simulation: the simulated Waco (MuJoCo, skid-steer slip, the
// VLP-16) in the hall with a crate the building model lacks on the way. Every
// sweep is de-skewed and inserted into the navigator's map, the follower drives
// the trajectory through the wheels, the navigator re-plans when the crate
// appears on the path. The stack's pose is the ground truth here: estimation is
// tested elsewhere, and this test is about navigation.

#include <gtest/gtest.h>

#include <deque>

#include "planning/planning_fixtures.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/localization/deskew.hpp"
#include "waco/planning/navigator.hpp"
#include "waco/planning/path_follower.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::planning {
namespace {

// Ground truth of the lidar pose over the last second, interpolated.
class TruthTrail {
 public:
  void Add(double t, const Eigen::Isometry3d& T) {
    trail_.emplace_back(t, common::FromIsometry(T));
    while (trail_.size() > 2 && trail_.front().first < t - 1.0) trail_.pop_front();
  }
  common::Rigidd At(double t) const {
    if (t <= trail_.front().first) return trail_.front().second;
    for (std::size_t i = 1; i < trail_.size(); ++i) {
      if (trail_[i].first < t) continue;
      const auto& [t0, a] = trail_[i - 1];
      const auto& [t1, b] = trail_[i];
      const double u = (t - t0) / (t1 - t0);
      common::Rigidd T;
      T.p = a.p + u * (b.p - a.p);
      T.R = Eigen::Quaterniond(a.R).slerp(u, Eigen::Quaterniond(b.R)).toRotationMatrix();
      return T;
    }
    return trail_.back().second;
  }

 private:
  std::deque<std::pair<double, common::Rigidd>> trail_;
};

// The crate is in the way from the start; a cart rolls into the lane while the
// base drives and stops where the path rejoins it.
TEST(NavigationInSimulation, DrivesAroundAnUnmodelledCrateAndACartToTheGoal) {
  sim::AsBuiltSpec spec;
  spec.objects.push_back(test::LaneCrate());
  sim::DynamicObstacle cart;
  cart.name = "cart";
  cart.size_m = {0.8, 0.6, 1.0};
  cart.path = {{4.0, 11.5, 9.0, 0.0}, {10.0, 11.5, 14.5, 0.0}};   // from the south, 0.9 m/s, then parked
  spec.dynamic_obstacles.push_back(cart);
  const auto world = waco::test::HallWorld(spec);
  sim::StartPose start;
  start.x_m = 3.0;
  start.y_m = 14.5;
  sim::SimRobot robot(waco::test::Robot(), waco::test::Drives(), world, sim::SimParams{}, start, 17);
  ASSERT_EQ(robot.Configure(), hal::Status::kOk);
  ASSERT_EQ(robot.Activate(), hal::Status::kOk);
  const common::BaseGeometry base = common::BaseGeometryFromModel(waco::test::Robot());

  NavigatorParams params;
  params.planner.optimize_after_first_iterations = 1500;   // reproducible, not bound to this machine's speed
  Navigator nav(params, &waco::test::HallSite().model);
  PathFollower follower{PathFollowerParams{}};
  auto truth_pose = [&] { return ToPose2(common::FromIsometry(robot.Truth().T_building_base)); };
  GoalRegion goal;
  goal.pose = {14.0, 14.5, 0.0};
  ASSERT_EQ(nav.SetGoal(goal, truth_pose(), robot.Now()), NavStatus::kFollowing);
  follower.SetTrajectory(nav.trajectory(), robot.Now());
  std::uint64_t followed = nav.trajectory_id();

  TruthTrail trail;
  hal::Readings readings;
  int sweeps = 0, inserted = 0;
  double map_ms = 0.0, closest_to_crate = 1e9, closest_to_cart = 1e9;
  int replans_while_driving = 0;
  BaseCommand cmd;
  const int steps_per_tick = 5;   // control at 100 Hz on 2 ms physics steps
  for (int step = 0; robot.Now() < 60.0; ++step) {
    robot.Step();
    trail.Add(robot.Now(), robot.Truth().T_building_lidar);
    if (step % steps_per_tick) continue;
    const double t = robot.Now();
    const Pose2 pose = truth_pose();
    closest_to_crate = std::min(closest_to_crate, std::hypot(pose.x_m - 8.0, pose.y_m - 14.5));
    const Eigen::Vector3d at_cart = cart.PoseAt(t);
    closest_to_cart = std::min(closest_to_cart, std::hypot(pose.x_m - at_cart.x(), pose.y_m - at_cart.y()));
    robot.Read(readings);
    for (const hal::LidarScan& scan : readings.lidar_scans) {
      ++sweeps;
      const auto points = localization::Deskew(scan, scan.t_start_s, [&](double tt) { return trail.At(tt); });
      const NavUpdate u = nav.OnScan(trail.At(scan.t_start_s), points, pose, t);
      if (u.map_updated) {
        ++inserted;
        map_ms += u.scan.compute_ms;
      }
      if (u.replanned) {
        replans_while_driving += t > 2.0;
        std::printf("t %.1f s at (%.2f, %.2f): re-plan, %s, first solution %.1f ms, waypoints", t, pose.x_m, pose.y_m,
                    ToString(u.plan->status), 1000 * u.plan->first_solution_s);
        for (const auto& w : u.plan->path) std::printf(" (%.1f, %.1f)", w.x_m, w.y_m);
        std::printf("\n");
      }
    }
    if (nav.trajectory_id() != followed) {
      followed = nav.trajectory_id();
      if (nav.trajectory().empty()) {
        follower.Stop();
      } else {
        follower.SetTrajectory(nav.trajectory(), t);
      }
    }
    cmd = follower.Update(pose, t);
    hal::Commands c;
    c.wheels = hal::WheelVelocityCommand{base.WheelVelocities(cmd.v_mps, cmd.omega_radps)};
    robot.Write(c);
    if (cmd.status == FollowStatus::kDone && nav.status() == NavStatus::kArrived) break;
  }
  const Pose2 end = truth_pose();
  std::printf("after %.1f s: at (%.3f, %.3f, %.3f), %d re-plans, %d sweeps (%d inserted, %.2f ms each), follower %s, "
              "closest to the crate's centre %.2f m, to the cart's %.2f m\n",
              robot.Now(), end.x_m, end.y_m, end.yaw_rad, nav.replans(), sweeps, inserted, map_ms / std::max(1, inserted),
              ToString(cmd.status), closest_to_crate, closest_to_cart);
  EXPECT_EQ(nav.status(), NavStatus::kArrived);
  EXPECT_TRUE(goal.Contains(end));
  EXPECT_GE(nav.replans(), 2) << "neither the crate nor the cart is in the model";
  EXPECT_GE(replans_while_driving, 1) << "the cart came later";
  EXPECT_GT(closest_to_crate, 0.5 + 0.45) << "around, not through";
  EXPECT_GT(closest_to_cart, 0.3 + 0.45);
  EXPECT_TRUE(robot.contacts().empty()) << "touched " << robot.contacts().front().world_geom << " with "
                                        << robot.contacts().front().robot_link;
  EXPECT_EQ(robot.mujoco_warnings(), 0);
  EXPECT_GT(inserted, 100);
}

}  // namespace
}  // namespace waco::planning
