#include "waco/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace waco::planning {

TrapezoidProfile::TrapezoidProfile(double d, double v_max, double a_max) : distance(d), a(a_max) {
  if (d <= 0) return;
  if (d >= v_max * v_max / a_max) {
    v_peak = v_max;
    t_accel = v_max / a_max;
    t_cruise = (d - v_max * v_max / a_max) / v_max;
  } else {   // triangular: never reaches v_max
    v_peak = std::sqrt(d * a_max);
    t_accel = v_peak / a_max;
  }
}

double TrapezoidProfile::Position(double t) const {
  if (distance <= 0 || t <= 0) return 0.0;
  const double T = Duration();
  if (t >= T) return distance;
  if (t < t_accel) return 0.5 * a * t * t;
  const double d_acc = 0.5 * a * t_accel * t_accel;
  if (t < t_accel + t_cruise) return d_acc + v_peak * (t - t_accel);
  const double r = T - t;
  return distance - 0.5 * a * r * r;
}

double TrapezoidProfile::Speed(double t) const {
  if (distance <= 0 || t <= 0) return 0.0;
  const double T = Duration();
  if (t >= T) return 0.0;
  if (t < t_accel) return a * t;
  if (t < t_accel + t_cruise) return v_peak;
  return a * (T - t);
}

BaseTrajectory::BaseTrajectory(std::vector<BaseSample> samples, std::vector<Pose2> waypoints)
    : samples_(std::move(samples)), waypoints_(std::move(waypoints)) {}

std::size_t BaseTrajectory::IndexAt(double t) const {
  if (samples_.empty() || t <= samples_.front().t_s) return 0;
  const auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                                   [](double tt, const BaseSample& s) { return tt < s.t_s; });
  return static_cast<std::size_t>(std::distance(samples_.begin(), it)) - 1;
}

BaseSample BaseTrajectory::At(double t) const {
  if (samples_.empty()) return BaseSample{t};
  if (t <= samples_.front().t_s) {
    BaseSample s = samples_.front();
    s.t_s = t;
    s.v_mps = s.omega_radps = 0.0;
    return s;
  }
  if (t >= samples_.back().t_s) {
    BaseSample s = samples_.back();
    s.t_s = t;
    s.v_mps = s.omega_radps = 0.0;
    return s;
  }
  const std::size_t i = IndexAt(t);
  const BaseSample& a = samples_[i];
  const BaseSample& b = samples_[i + 1];
  const double u = b.t_s > a.t_s ? (t - a.t_s) / (b.t_s - a.t_s) : 0.0;
  BaseSample s;
  s.t_s = t;
  s.x_m = a.x_m + u * (b.x_m - a.x_m);
  s.y_m = a.y_m + u * (b.y_m - a.y_m);
  s.yaw_rad = common::WrapAngle(a.yaw_rad + u * common::WrapAngle(b.yaw_rad - a.yaw_rad));
  s.v_mps = a.v_mps + u * (b.v_mps - a.v_mps);
  s.omega_radps = a.omega_radps + u * (b.omega_radps - a.omega_radps);
  return s;
}

BaseTrajectory TimeParameterize(const std::vector<Pose2>& path, const BaseLimits& lim, bool allow_reverse,
                                double t_start_s, double dt) {
  if (path.empty()) throw std::invalid_argument("TimeParameterize: empty path");
  if (!(dt > 0)) throw std::invalid_argument("TimeParameterize: sample_period_s must be positive");
  lim.Validate();
  std::vector<BaseSample> out;
  double t0 = t_start_s;
  Pose2 at = path.front();
  out.push_back({t0, at.x_m, at.y_m, at.yaw_rad, 0.0, 0.0});
  // One rest-to-rest segment: a turn (angle) or a drive (signed distance).
  auto segment = [&](double amount, bool is_turn, double heading) {
    if (std::abs(amount) < 1e-9) return;
    const TrapezoidProfile prof(std::abs(amount), is_turn ? lim.omega_max_radps : lim.v_max_mps,
                                is_turn ? lim.alpha_max_radps2 : lim.a_max_mps2);
    const double sign = amount > 0 ? 1.0 : -1.0;
    const double T = prof.Duration();
    const Pose2 from = at;
    const double dir = sign > 0 ? heading : heading + M_PI;   // direction of travel
    const int n = std::max(1, static_cast<int>(std::ceil(T / dt - 1e-9)));
    for (int k = 1; k <= n; ++k) {
      const double t = k == n ? T : k * dt;
      const double s = prof.Position(t), v = sign * prof.Speed(t);
      BaseSample b;
      b.t_s = t0 + t;
      if (is_turn) {
        b.x_m = from.x_m;
        b.y_m = from.y_m;
        b.yaw_rad = common::WrapAngle(from.yaw_rad + sign * s);
        b.omega_radps = v;
      } else {
        b.x_m = from.x_m + std::cos(dir) * s;
        b.y_m = from.y_m + std::sin(dir) * s;
        b.yaw_rad = from.yaw_rad;
        b.v_mps = v;
      }
      out.push_back(b);
    }
    at = out.back().pose();
    t0 += T;
  };
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const TurnDriveTurn m = Decompose(at, path[i + 1], allow_reverse);
    segment(m.turn1_rad, true, 0.0);
    segment(m.distance_m, false, m.heading_rad);
    segment(m.turn2_rad, true, 0.0);
    // Land exactly on the waypoint (the profiles end on it up to rounding).
    out.back().x_m = path[i + 1].x_m;
    out.back().y_m = path[i + 1].y_m;
    out.back().yaw_rad = common::WrapAngle(path[i + 1].yaw_rad);
    at = path[i + 1];
  }
  return BaseTrajectory(std::move(out), path);
}

long FirstCollision(const FootprintChecker& checker, const BaseTrajectory& traj, std::size_t from) {
  const auto& s = traj.samples();
  for (std::size_t i = from; i < s.size(); ++i)
    if (!checker.IsValid(s[i].pose())) return static_cast<long>(i);
  return -1;
}

}  // namespace waco::planning
