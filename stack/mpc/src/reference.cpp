#include "waco/mpc/reference.hpp"

#include <algorithm>
#include <cmath>

namespace waco::mpc {

double AlphaSchedule::At(double t_s) const {
  if (!(transition_s > 0.0)) return t_s >= t_start_s ? to : from;
  const double z = std::clamp((t_s - t_start_s) / transition_s, 0.0, 1.0);
  return from + (to - from) * z * z * (3.0 - 2.0 * z);
}

void AlphaSchedule::SwitchTo(double t_s, double target, double transition) {
  from = At(t_s);
  to = target;
  t_start_s = t_s;
  transition_s = transition;
}

AlphaSchedule AlphaSchedule::Constant(double alpha) {
  AlphaSchedule a;
  a.from = a.to = alpha;
  return a;
}

Eigen::Vector3d InterpolateBasePlan(const std::vector<BasePlanSample>& plan, double t) {
  if (plan.empty()) return Eigen::Vector3d::Zero();
  auto pose = [](const BasePlanSample& s) { return Eigen::Vector3d(s.x_m, s.y_m, s.yaw_rad); };
  if (t <= plan.front().t_s) return pose(plan.front());
  if (t >= plan.back().t_s) return pose(plan.back());
  const auto it = std::upper_bound(plan.begin(), plan.end(), t,
                                   [](double tt, const BasePlanSample& s) { return tt < s.t_s; });
  const BasePlanSample& b = *it;
  const BasePlanSample& a = *(it - 1);
  const double span = b.t_s - a.t_s;
  const double w = span > 0 ? (t - a.t_s) / span : 1.0;
  Eigen::Vector3d out;
  out.x() = a.x_m + w * (b.x_m - a.x_m);
  out.y() = a.y_m + w * (b.y_m - a.y_m);
  out.z() = a.yaw_rad + w * common::WrapAngle(b.yaw_rad - a.yaw_rad);
  return out;
}

Pose InterpolateTowards(const Pose& from, const Pose& goal, double max_distance_m, double max_angle_rad) {
  const double dist = (goal.p - from.p).norm();
  const double angle = from.q.angularDistance(goal.q);
  double f = 1.0;
  if (dist > max_distance_m) f = std::min(f, max_distance_m / dist);
  if (angle > max_angle_rad) f = std::min(f, max_angle_rad / angle);
  if (f >= 1.0) return goal;
  Pose out;
  out.p = from.p + f * (goal.p - from.p);
  out.q = from.q.slerp(f, goal.q).normalized();
  return out;
}

void ResolveReference(const Reference& ref, const Pose& ee_now, const StateVector& x0, double t0, int stages,
                      double dt, const JointVector& default_joints, const JointVector& posture_joints,
                      const ReferenceParams& params, double horizon_s,
                      std::vector<StageReference>& out) {
  out.resize(static_cast<std::size_t>(stages) + 1);
  const bool has_goal = ref.ee_goal.has_value();
  Pose ee_ref = ee_now;
  if (has_goal)
    ee_ref = InterpolateTowards(ee_now, *ref.ee_goal, params.nominal_speed_mps * horizon_s,
                                params.nominal_rate_radps * horizon_s);
  for (int k = 0; k <= stages; ++k) {
    StageReference& s = out[k];
    s.t_s = t0 + k * dt;
    s.alpha = has_goal ? std::clamp(ref.alpha.At(s.t_s), 0.0, 1.0) : 0.0;
    Eigen::Vector3d base = x0.head<3>();
    if (!ref.base_plan.empty()) {
      base = InterpolateBasePlan(ref.base_plan, s.t_s - ref.base_plan_delay_s);
      // Same turn as the state, so that the residual needs no wrapping far from the plan.
      base.z() = x0[kItheta] + common::WrapAngle(base.z() - x0[kItheta]);
    }
    s.x_j.head<3>() = base;
    s.x_j.tail<kNq>() = ref.plan_joints ? *ref.plan_joints : default_joints;
    s.x_d = s.x_j;
    s.x_d.tail<kNq>() = posture_joints;
    s.ee = ee_ref;
    s.T_planar_base = ref.T_planar_base;
  }
}

}  // namespace waco::mpc
