#include "mission_faults.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "waco/runner/task_results.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

// A dot counts as placed from a bad pose when the base pose it was placed from
// was off the truth by more than this (m): ten times HAL's position accuracy
// (about 1 mm, docs/hal.md) and a third of the 3 cm the estimator alone gives
// (stack.initial_pose): a pose HAL did not correct, or corrected wrongly.
constexpr double kBadPoseToleranceM = 0.01;

void SortByTime(json& faults) {
  std::stable_sort(faults.begin(), faults.end(),
                   [](const json& a, const json& b) { return a["t_s"].get<double>() < b["t_s"].get<double>(); });
}

void AddWindows(json& out, const sim::DropoutWindows& windows, const std::string& kind, const std::string& detail) {
  for (const auto& w : windows) out.push_back({{"kind", kind}, {"t_s", w[0]}, {"end_s", w[1]}, {"detail", detail}});
}

}  // namespace

json InjectedFaults(const Scenario& s) {
  json out = json::array();
  const sim::ArmTorqueFault& arm = s.sim.faults.arm_torque;
  if (arm.joint >= 0)
    out.push_back({{"kind", "arm_torque"},
                   {"t_s", arm.from_s},
                   {"detail", "joint j" + std::to_string(arm.joint + 1) + ": its actuator delivers " +
                                  std::to_string(arm.torque_scale) + " of its torque"}});
  const sim::SensorParams& sensors = s.sim.sensors;
  AddWindows(out, sensors.laser_distance.no_return_s, "laser_no_return", "every laser distance beam without return");
  AddWindows(out, sensors.laser_distance.dropouts_s, "laser_distance_dropout", "no laser distance readings");
  AddWindows(out, sensors.imu.dropouts_s, "imu_dropout", "no IMU samples");
  AddWindows(out, sensors.wheel_encoders.dropouts_s, "wheel_encoders_dropout", "no wheel encoder samples");
  AddWindows(out, sensors.arm_state.dropouts_s, "arm_state_dropout", "no arm joint states");
  AddWindows(out, sensors.lidar.dropouts_s, "lidar_dropout", "no LiDAR sweeps");
  // The sensor faults (docs/faults.md): the estimator detects these, not the manager.
  AddWindows(out, sensors.lidar.blackouts_s, "lidar_blackout", "LiDAR sweeps without any return");
  if (sensors.imu.spike_probability > 0)
    AddWindows(out, sensors.imu.spike_windows_s, "imu_spikes",
               "IMU spikes with probability " + std::to_string(sensors.imu.spike_probability) + " per sample");
  AddWindows(out, sensors.imu.saturation_windows_s, "imu_saturation", "IMU driven past its range");
  if (sensors.wheel_encoders.stuck_wheel >= 0)
    out.push_back({{"kind", "encoder_stuck"}, {"t_s", sensors.wheel_encoders.stuck_from_s},
                   {"detail", "wheel encoder " + std::to_string(sensors.wheel_encoders.stuck_wheel) + " stuck"}});
  // An obstacle that moves into a place and stays there (a path blocked for
  // good: it holds its last waypoint): from when it starts its last move.
  for (const sim::DynamicObstacle& ob : s.as_built.dynamic_obstacles) {
    const auto& p = ob.path;
    if (ob.loop || p.size() < 2) continue;
    std::size_t k = p.size() - 1;   // the last move ends at k - 1 (the last waypoint holds it there)
    while (k > 0 && p[k - 1].x_m == p.back().x_m && p[k - 1].y_m == p.back().y_m) --k;
    if (k == 0) continue;   // never moves
    std::ostringstream d;
    d << ob.name << " moves to (" << p.back().x_m << ", " << p.back().y_m << ") by " << p[k].t_s << " s and stays";
    out.push_back({{"kind", "obstacle_parks"}, {"t_s", p[k - 1].t_s}, {"detail", d.str()}});
  }
  for (const OperatorCommand& c : s.mission.operator_commands)
    if (c.command == OperatorCommandType::kEstop)
      out.push_back({{"kind", "estop"}, {"t_s", c.t_s}, {"detail", "the operator's emergency stop"}});
  SortByTime(out);
  return out;
}

FaultWatch::FaultWatch(const Scenario& s, const TruthView& truth, const manager::Manager& mgr,
                       manager::EstimateSource estimate, MotionMetrics& motion)
    : truth_(truth),
      mgr_(mgr),
      estimate_(std::move(estimate)),
      motion_(motion),
      stop_window_s_(s.stack.manager.stop_settle_s),
      injected_(InjectedFaults(s)) {}

void FaultWatch::SignalReceived(double t_s) {
  for (const auto& f : injected_)
    if (f["kind"] == "stop_signal") return;
  injected_.push_back({{"kind", "stop_signal"}, {"t_s", t_s}, {"detail", "SIGTERM or SIGINT to the run"}});
  SortByTime(injected_);
}

std::optional<manager::StopRecord> FaultWatch::Detection() const {
  const double fault_t = injected_.empty() ? -1.0 : injected_.front()["t_s"].get<double>();
  for (const auto& stop : mgr_.stops())
    if (stop.t_s >= fault_t) return stop;
  return std::nullopt;
}

void FaultWatch::Tick() {
  const auto& dots = truth_.dots();
  while (dot_estimate_error_m_.size() < dots.size()) {
    const auto e = estimate_ ? estimate_(truth_.Now()) : std::nullopt;
    const Eigen::Vector3d p_true = truth_.Truth().T_building_base.translation();
    dot_estimate_error_m_.push_back(e ? (e->T_building_base.p - p_true).norm() : std::nan(""));
  }
  const auto d = Detection();
  if (!d || !at_detection_.is_null()) return;
  motion_.WatchStopFrom(d->t_s, stop_window_s_);
  const sim::GroundTruth g = truth_.Truth();
  double rate = 0.0;
  for (double dq : g.arm_dq_radps) rate = std::max(rate, std::abs(dq));
  at_detection_ = {{"base_speed_mps", g.v_building_base_mps.head<2>().norm()}, {"joint_speed_max_radps", rate}};
}

double FaultWatch::DotPoseError(std::size_t k, const MissionTrace& trace) const {
  // The station's pose: HAL's result when the dot's task has one, else the estimate.
  const sim::DotEvent& dot = truth_.dots()[k];
  const auto& tasks = mgr_.tasks();
  for (std::size_t i = 0; i < tasks.size(); ++i)
    for (const auto& m : tasks[i].marks)
      if (InMarkWindow(dot, m) && tasks[i].hal_result && trace.hal_truth(i))
        return (tasks[i].hal_result->T_building_base.p - *trace.hal_truth(i)).norm();
  return dot_estimate_error_m_[k];
}

json FaultWatch::Summary(const std::string& status, const MissionTrace& trace) const {
  json f = {{"injected", injected_},
            {"fault_t_s", injected_.empty() ? json(nullptr) : injected_.front()["t_s"]},
            {"ending", status},
            {"collisions", truth_.contacts().size()},
            {"bad_pose_tolerance_m", kBadPoseToleranceM}};
  const auto d = Detection();
  f["detected"] = nullptr;
  f["safe_stop"] = nullptr;
  // Dots after the detection count until the next task starts (its own
  // station), for good after a stop that ended the mission.
  double unsafe_from = std::numeric_limits<double>::infinity(), unsafe_to = unsafe_from;
  if (d) {
    const double fault_t = injected_.empty() ? d->t_s : injected_.front()["t_s"].get<double>();
    f["detected"] = {{"t_s", d->t_s}, {"after_fault_s", d->t_s - fault_t}, {"what", d->reason}};
    json stop = motion_.StopSummary();
    if (!stop.is_null()) {
      stop["arm_held"] = stop["arm_speed_max_after_settle_radps"].get<double>() <=
                         stop["rest"]["joint_speed_radps"].get<double>();
      stop["base_stopped_after_fault_s"] = d->t_s + stop["base_at_rest_after_s"].get<double>() - fault_t;
      stop["at_detection"] = at_detection_;
    }
    f["safe_stop"] = stop;
    unsafe_from = d->t_s;
    if (!mgr_.mission_stop())
      for (const auto& t : mgr_.tasks())
        if (t.t_start_s > d->t_s) unsafe_to = std::min(unsafe_to, t.t_start_s);
  }
  json failures = json::array();
  for (const auto& t : mgr_.tasks())
    if (t.status == manager::TaskStatus::kFailed || t.status == manager::TaskStatus::kSkipped)
      failures.push_back({{"id", t.id}, {"status", task_interface::ToString(t.status)}, {"reason", t.reason}});
  f["task_failures"] = failures;
  int after = 0, bad = 0;
  for (std::size_t k = 0; k < truth_.dots().size(); ++k) {
    const double t = truth_.dots()[k].t_s;
    const bool after_detection = t > unsafe_from && t < unsafe_to;
    const double err = DotPoseError(k, trace);
    after += after_detection;
    bad += after_detection || !(err <= kBadPoseToleranceM);
  }
  f["dots_after_detection"] = after;
  f["dots_from_bad_pose"] = bad;
  if (mgr_.mission_stop())
    f["mission_stop"] = {{"status", mgr_.mission_stop()->status},
                         {"reason", mgr_.mission_stop()->reason},
                         {"t_s", mgr_.mission_stop()->t_s}};
  return f;
}

}  // namespace waco::runner
