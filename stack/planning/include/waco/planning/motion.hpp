#pragma once
// Planar poses of the base and the one motion model every part of the planner
// shares: how a skid-steer base drives from one pose to the next.
//
// The base cannot move sideways, so between two poses it turns in place to the
// travel heading, drives straight (forward, or in reverse when that turns less),
// and turns in place to the final yaw ("turn-drive-turn"). The motion validator
// of the planner checks exactly these poses, the time parameterization drives
// exactly these segments and the path follower tracks them, so the trajectory
// that is driven is the one that was checked against the map.
//
// Frame: building (z up); yaw about z, rad, in (-pi, pi]; base pose = pose of
// `base_link` projected on the floor plane.

#include <algorithm>
#include <cmath>

#include "waco/common/geometry.hpp"

namespace waco::planning {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// Planar part of a 3-D pose (x, y, heading of the x axis).
inline Pose2 ToPose2(const common::Rigidd& T_building_base) {
  return {T_building_base.p.x(), T_building_base.p.y(), common::YawOf(T_building_base.R)};
}

// One turn-drive-turn motion. Turns are signed and take the short way round
// (|turn| <= pi, exactly +pi for a half turn, as common::WrapAngle gives).
struct TurnDriveTurn {
  double turn1_rad = 0.0;    // in place, from the start yaw to heading_rad
  double distance_m = 0.0;   // along heading_rad; negative: in reverse
  double turn2_rad = 0.0;    // in place, from heading_rad to the end yaw
  double heading_rad = 0.0;  // yaw while driving
  double TotalTurn() const { return std::abs(turn1_rad) + std::abs(turn2_rad); }
};

// Below this distance (m) a motion is a pure turn: a heading is meaningless.
inline constexpr double kMinDriveDistanceM = 1e-6;

// Decomposes a -> b. With allow_reverse, the base drives backwards when that
// needs less turning in total (leaving a pose in front of a wall, say).
inline TurnDriveTurn Decompose(const Pose2& a, const Pose2& b, bool allow_reverse) {
  TurnDriveTurn m;
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  const double d = std::hypot(dx, dy);
  if (d < kMinDriveDistanceM) {
    m.heading_rad = a.yaw_rad;
    m.turn2_rad = common::WrapAngle(b.yaw_rad - a.yaw_rad);
    return m;
  }
  const double h = std::atan2(dy, dx);
  m.heading_rad = h;
  m.distance_m = d;
  m.turn1_rad = common::WrapAngle(h - a.yaw_rad);
  m.turn2_rad = common::WrapAngle(b.yaw_rad - h);
  if (allow_reverse) {
    const double hr = common::WrapAngle(h + M_PI);
    const double t1 = common::WrapAngle(hr - a.yaw_rad), t2 = common::WrapAngle(b.yaw_rad - hr);
    // A small preference for driving forward keeps ties deterministic.
    if (std::abs(t1) + std::abs(t2) < m.TotalTurn() - 1e-9) {
      m.heading_rad = hr;
      m.distance_m = -d;
      m.turn1_rad = t1;
      m.turn2_rad = t2;
    }
  }
  return m;
}

// Visits poses along a -> b: the start, then steps of at most step_rad through
// the first turn, step_m along the drive, step_rad through the second turn, and
// the end pose exactly. `visit(const Pose2&)` returns false to stop early; the
// function returns false if it was stopped.
template <class F>
bool ForEachPoseOnMotion(const Pose2& a, const TurnDriveTurn& m, double step_m, double step_rad, F&& visit) {
  Pose2 p = a;
  if (!visit(p)) return false;
  auto turn = [&](double angle) {
    const int n = static_cast<int>(std::ceil(std::abs(angle) / step_rad));
    const double y0 = p.yaw_rad;
    for (int i = 1; i <= n; ++i) {
      p.yaw_rad = common::WrapAngle(y0 + angle * i / n);
      if (!visit(p)) return false;
    }
    return true;
  };
  if (!turn(m.turn1_rad)) return false;
  p.yaw_rad = m.distance_m != 0.0 ? m.heading_rad : p.yaw_rad;
  const int n = static_cast<int>(std::ceil(std::abs(m.distance_m) / step_m));
  const double x0 = p.x_m, y0 = p.y_m;
  const double dir = m.distance_m >= 0 ? m.heading_rad : m.heading_rad + M_PI;
  const double cx = std::cos(dir) * std::abs(m.distance_m), cy = std::sin(dir) * std::abs(m.distance_m);
  for (int i = 1; i <= n; ++i) {
    p.x_m = x0 + cx * i / n;
    p.y_m = y0 + cy * i / n;
    if (!visit(p)) return false;
  }
  return turn(m.turn2_rad);
}

}  // namespace waco::planning
