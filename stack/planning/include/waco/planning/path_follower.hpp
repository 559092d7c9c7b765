#pragma once
// PathFollower: a small, replaceable tracking controller that drives a
// BaseTrajectory with the base, so that navigation runs end to end before the
// whole-body MPC exists (the MPC takes the same trajectory as its base
// reference and replaces this class).
//
// Control law: the unicycle tracking controller of Kanayama et al. (1990), with
// the errors in the base frame (e_x forward, e_y left, e_yaw):
//   v     = v_ref cos(e_yaw) + k_x e_x
//   omega = omega_ref + k_y v_ref e_y + k_yaw sin(e_yaw)
// clamped to the speed limits and slewed by the acceleration limits. The
// reference time advances more slowly, down to not at all, as the base falls
// behind the reference or off it ("wait for me"), and the feed-forward
// (v_ref, omega_ref) is scaled alike: a skid-steer base that slips in turns
// (docs/robot_model.md) falls behind the clock, and a reference that ran on
// would pull it off the checked path. A base
// ahead of the reference (a re-plan restarts it from rest) does not hold it.
//
// Frame: building; the estimate is T_building_base projected on the plane.

#include "waco/planning/trajectory.hpp"

namespace waco::planning {

struct PathFollowerParams {
  double k_x_per_s = 1.0;      // gain on the forward error e_x (1/s)
  double k_y_per_m2 = 4.0;     // gain on the lateral error, k_y v_ref e_y (1/m^2)
  double k_yaw_per_s = 2.5;    // gain on sin(e_yaw) (1/s)
  // Command limits (m/s, rad/s, m/s^2, rad/s^2): above the trajectory's, so
  // that feedback can make up for slip.
  double v_max_mps = 0.7;
  double omega_max_radps = 1.2;
  double a_max_mps2 = 1.0;
  double alpha_max_radps2 = 3.0;
  // Reference time scale 1 below the first error, 0 above the second (m, rad).
  double slow_position_error_m = 0.05;
  double stop_position_error_m = 0.20;
  double slow_yaw_error_rad = 0.10;
  double stop_yaw_error_rad = 0.40;
  // Done when the reference has ended and the base is within these of its end (m, rad).
  double goal_position_tolerance_m = 0.03;
  double goal_yaw_tolerance_rad = 0.03;
  template <class V>
  void VisitFields(V& v) {
    v("k_x_per_s", k_x_per_s);
    v("k_y_per_m2", k_y_per_m2);
    v("k_yaw_per_s", k_yaw_per_s);
    v("v_max_mps", v_max_mps);
    v("omega_max_radps", omega_max_radps);
    v("a_max_mps2", a_max_mps2);
    v("alpha_max_radps2", alpha_max_radps2);
    v("slow_position_error_m", slow_position_error_m);
    v("stop_position_error_m", stop_position_error_m);
    v("slow_yaw_error_rad", slow_yaw_error_rad);
    v("stop_yaw_error_rad", stop_yaw_error_rad);
    v("goal_position_tolerance_m", goal_position_tolerance_m);
    v("goal_yaw_tolerance_rad", goal_yaw_tolerance_rad);
  }
  void Validate() const;
};

enum class FollowStatus { kIdle, kTracking, kSettling, kDone };
const char* ToString(FollowStatus s);

struct BaseCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
  FollowStatus status = FollowStatus::kIdle;
  double reference_time_s = 0.0;   // where on the trajectory the reference is
  double position_error_m = 0.0;
  double yaw_error_rad = 0.0;
};

class PathFollower {
 public:
  explicit PathFollower(const PathFollowerParams& params);
  // Starts tracking from the trajectory's start (the follower keeps a copy).
  void SetTrajectory(const BaseTrajectory& trajectory, double t_s);
  // Ramps down to rest and holds.
  void Stop();
  // The command for the estimate at robot time t (call at the control rate).
  BaseCommand Update(const Pose2& T_building_base, double t_s);
  const BaseTrajectory& trajectory() const { return trajectory_; }

 private:
  PathFollowerParams params_;
  BaseTrajectory trajectory_;
  bool active_ = false;
  double tau_ = 0.0;        // reference time on the trajectory's clock
  double last_t_ = 0.0;
  double v_ = 0.0, omega_ = 0.0;   // last command, for the slew limits
};

}  // namespace waco::planning
