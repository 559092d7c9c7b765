#pragma once
// BaseTrajectory: a planned path turned into a time-parameterized reference for
// the base, the base reference that seeds the whole-body MPC (paper Sec.
// III-D.2: x_b, y_b, theta_b and the inputs v_b, dtheta_b).
//
// Each turn-drive-turn motion of the path is driven as the planner checked it:
// turn in place, drive straight, turn in place, each segment from rest to rest
// with a trapezoidal (or, when short, triangular) profile under the base's
// limits (|v| <= v_max, |dv/dt| <= a_max, |omega| <= omega_max,
// |domega/dt| <= alpha_max). Stopping at each waypoint keeps the base on the
// checked poses; after shortcutting a site-scale path has a handful of them.
//
// Frame: building; times on the robot clock (s).

#include <vector>

#include "waco/planning/motion.hpp"
#include "waco/planning/planner.hpp"

namespace waco::planning {

struct BaseSample {
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double v_mps = 0.0;        // forward speed along the base's x axis (negative: reverse)
  double omega_radps = 0.0;  // yaw rate
  Pose2 pose() const { return {x_m, y_m, yaw_rad}; }
};

class BaseTrajectory {
 public:
  BaseTrajectory() = default;
  BaseTrajectory(std::vector<BaseSample> samples, std::vector<Pose2> waypoints);

  bool empty() const { return samples_.empty(); }
  const std::vector<BaseSample>& samples() const { return samples_; }
  const std::vector<Pose2>& waypoints() const { return waypoints_; }
  double start_time_s() const { return samples_.empty() ? 0.0 : samples_.front().t_s; }
  double end_time_s() const { return samples_.empty() ? 0.0 : samples_.back().t_s; }
  double duration_s() const { return end_time_s() - start_time_s(); }

  // Linear interpolation between samples (yaw the short way round); before the
  // start the first sample, after the end the last, both at rest.
  BaseSample At(double t_s) const;
  // Index of the last sample at or before t (0 before the start).
  std::size_t IndexAt(double t_s) const;

 private:
  std::vector<BaseSample> samples_;
  std::vector<Pose2> waypoints_;
};

// Samples every `sample_period_s` plus every segment boundary (so that the
// waypoints are samples). Throws std::invalid_argument for an empty path or a
// non-positive period.
BaseTrajectory TimeParameterize(const std::vector<Pose2>& path, const BaseLimits& limits, bool allow_reverse,
                                double t_start_s, double sample_period_s = 0.05);

// Rest-to-rest trapezoidal profile over `distance` (>= 0) with speed and
// acceleration limits: duration, and position / speed at time t.
struct TrapezoidProfile {
  double distance = 0.0, v_peak = 0.0, t_accel = 0.0, t_cruise = 0.0, a = 0.0;
  TrapezoidProfile(double distance, double v_max, double a_max);
  double Duration() const { return 2.0 * t_accel + t_cruise; }
  double Position(double t) const;
  double Speed(double t) const;
};

// The first sample from index `from` on whose pose the checker rejects; -1
// when the rest of the trajectory is free. Samples are at most v_max *
// sample_period apart (2.5 cm, 1.7 deg at the defaults).
long FirstCollision(const FootprintChecker& checker, const BaseTrajectory& trajectory, std::size_t from);

}  // namespace waco::planning
