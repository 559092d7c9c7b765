#include "waco/runner/stack_components.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "waco/common/io.hpp"
#include "waco/common/profile.hpp"
#include "waco/common/stats.hpp"

namespace waco::runner {

std::unique_ptr<estimation::EstimatorNode> MakeEstimatorNode(const Scenario& s, const common::RobotModel& robot,
                                                             double wheel_encoder_ticks_per_rev) {
  auto node = std::make_unique<estimation::EstimatorNode>(s.stack.estimator_params, s.stack_model, robot,
                                                          wheel_encoder_ticks_per_rev);
  common::Rigidd start;
  start.R = common::RotZ(s.start.yaw_rad + s.stack.initial_pose_error.yaw_rad);
  start.p << s.start.x_m + s.stack.initial_pose_error.x_m, s.start.y_m + s.stack.initial_pose_error.y_m,
      s.start_floor_z_m;
  node->Initialize(0.0, start);
  return node;
}

void EstimatorComponent::Tick(double t) {
  static const common::profile::Section kRead("estimator.read_robot"), kIngest("estimator.ingest"),
      kNode("estimator.node_tick");
  {
    common::profile::Scope read(kRead);
    robot_.Read(readings_);
  }
  {
    common::profile::Scope ingest(kIngest);
    node_->Ingest(std::move(readings_));   // the next Read refills it
  }
  common::profile::Scope tick(kNode);
  node_->Tick(t);
}

EstimatorMetrics::EstimatorMetrics(const TruthView& sim, const estimation::EstimatorNode& node,
                                   const MetricsParams& params, const std::string& log_dir, double flush_every_s)
    : sim_(sim), node_(node), params_(params), flush_(flush_every_s) {
  common::MakeDirectories(log_dir);
  const std::string path = log_dir + "/estimate.csv";
  out_.open(path, std::ios::trunc);
  if (!out_) throw std::runtime_error(path + ": cannot open log file for writing");
  out_ << "t_s,x_m,y_m,z_m,yaw_rad,sigma_x_m,sigma_y_m,sigma_yaw_rad,position_error_m,yaw_error_rad\n";
}

void EstimatorMetrics::Tick(double t) {
  // The estimate at the truth's own time (in lockstep that is t; over the
  // wire the newest truth is a step or two old).
  const sim::GroundTruth g = sim_.Truth();
  t = g.t_s;
  const auto e = node_.Estimate(t);
  if (!e) return;
  const Eigen::Vector3d p_true = g.T_building_base.translation();
  const double pos_err = (e->T_building_base.p - p_true).norm();
  const double yaw_err = common::WrapAngle(common::YawOf(e->T_building_base.R) - common::YawOf(g.T_building_base.linear()));
  samples_.push_back({t, pos_err, yaw_err, e->T_building_base.p, g.v_building_base_mps.norm()});
  char line[256];
  std::snprintf(line, sizeof(line), "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t, e->T_building_base.p.x(),
                e->T_building_base.p.y(), e->T_building_base.p.z(), common::YawOf(e->T_building_base.R),
                std::sqrt(e->covariance(0, 0)), std::sqrt(e->covariance(1, 1)), std::sqrt(e->covariance(5, 5)), pos_err,
                yaw_err);
  out_ << line;
  if (flush_.Due(t)) out_.flush();
}

namespace {
using common::Median;
using common::Percentile;

// The base counts as stopped below this true speed (the manager's settle speed, docs/faults.md).
constexpr double kStoppedSpeedMps = 0.02;

// The estimator's sensor-fault detections and its health (docs/faults.md). A
// localization_lost event carries, from ground truth, how long the base took
// to fall below kStoppedSpeedMps (null: it did not before the estimate came back).
template <class Samples>
nlohmann::json HealthSummary(const estimation::EstimatorNode& node, const Samples& samples) {
  nlohmann::json events = nlohmann::json::array();
  for (const auto& f : node.faults()) {
    events.push_back({{"t_s", f.t_s}, {"kind", f.kind}, {"detail", f.detail}});
    if (f.kind != "localization_lost") continue;
    nlohmann::json after = nullptr;
    for (const auto& s : samples)
      if (s.t >= f.t_s && s.v_true_mps < kStoppedSpeedMps) {
        after = s.t - f.t_s;
        break;
      }
    events.back()["base_stopped_after_s"] = after;
  }
  nlohmann::json stuck = nlohmann::json::array();
  for (int i = 0; i < hal::kNumWheels; ++i)
    if (node.mhe().stuck_wheels()[i]) stuck.push_back(i);
  const auto& st = node.stats();
  return {{"final", estimation::ToString(node.health())}, {"final_reason", node.health_reason()},
          {"events", events}, {"imu_spikes_rejected", st.imu_spikes}, {"imu_saturated_rejected", st.imu_saturated},
          {"wheels_stuck", stuck}, {"odometry_intervals_without_a_wheel", node.mhe().wheel_exclusions()},
          {"max_dead_reckoning_s", st.max_dead_reckoning_s}, {"max_dead_reckoning_m", st.max_dead_reckoning_m}};
}
}  // namespace

nlohmann::json EstimatorMetrics::Summary() const {
  double se = 0, sy = 0, maxe = 0;
  int n = 0;
  for (const auto& s : samples_) {
    if (s.t < params_.estimator_settle_s) continue;
    se += s.pos_err * s.pos_err;
    sy += s.yaw_err * s.yaw_err;
    maxe = std::max(maxe, s.pos_err);
    ++n;
  }
  nlohmann::json j;
  j["samples"] = n;
  j["position_rmse_m"] = n ? std::sqrt(se / n) : 0.0;
  j["yaw_rmse_deg"] = n ? std::sqrt(sy / n) * 180.0 / M_PI : 0.0;
  j["max_position_error_m"] = maxe;
  nlohmann::json standstill = nlohmann::json::array();
  for (const auto& w : params_.standstill_windows_s) {
    const Sample* a = nullptr;
    const Sample* b = nullptr;
    double max_dev = 0.0;
    for (const auto& s : samples_) {
      if (s.t < w[0] || s.t > w[1]) continue;
      if (!a) a = &s;
      b = &s;
      max_dev = std::max(max_dev, (s.p_est - a->p_est).norm());
    }
    if (a && b)
      standstill.push_back({{"window_s", {w[0], w[1]}}, {"drift_m", (b->p_est - a->p_est).norm()}, {"max_deviation_m", max_dev}});
  }
  j["standstill"] = standstill;
  nlohmann::json dropouts = nlohmann::json::array();
  for (const auto& w : params_.dropout_windows_s) {
    double in_max = 0.0, after = 0.0;
    for (const auto& s : samples_) {
      if (s.t >= w[0] && s.t <= w[1]) in_max = std::max(in_max, s.pos_err);
      if (s.t > w[1] + params_.recovery_time_s - 1.0 && s.t <= w[1] + params_.recovery_time_s)
        after = std::max(after, s.pos_err);
    }
    dropouts.push_back({{"window_s", {w[0], w[1]}}, {"max_position_error_m", in_max},
                        {"position_error_after_recovery_m", after}, {"recovery_time_s", params_.recovery_time_s}});
  }
  j["dropouts"] = dropouts;
  j["ignored_samples"] = node_.stats().ignored_samples;   // from devices at fault (docs/hal_iface.md)
  const auto& st = node_.stats();
  j["icp"] = {{"scans", st.scans},         {"ok", st.icp_ok},
              {"failed", st.icp_failed},   {"rejected_by_estimator", st.icp_rejected},
              {"status", st.icp_status},   {"ms_median", Median(st.icp_ms)},
              {"ms_p95", Percentile(st.icp_ms, 0.95)}};
  j["update_ms_median"] = Median(st.update_ms);
  j["update_ms_p95"] = Percentile(st.update_ms, 0.95);
  j["solve_ms_median"] = Median(st.solve_ms);
  j["covariance_ms_median"] = Median(st.covariance_ms);
  j["iterations_median"] = Median(st.iterations);
  j["iterations_p95"] = Percentile(st.iterations, 0.95);
  j["keyframes"] = node_.mhe().stats().keyframes;
  j["marginalized"] = node_.mhe().stats().marginalized;
  j["health"] = HealthSummary(node_, samples_);
  return j;
}

}  // namespace waco::runner
