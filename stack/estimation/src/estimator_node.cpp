#include "waco/estimation/estimator_node.hpp"

#include <chrono>
#include <algorithm>
#include <cstdio>

#include "waco/common/profile.hpp"
#include "waco/concurrency/background_worker.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/localization/deskew.hpp"

namespace waco::estimation {

namespace {
using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

Extrinsics ExtrinsicsFrom(const common::RobotModel& robot, double ticks) {
  Extrinsics ex;
  const std::string root = robot.links()[robot.root_link()].name;
  ex.T_base_imu = robot.FixedTransform(root, "imu");
  ex.T_base_lidar = robot.FixedTransform(root, "lidar");
  ex.base = common::BaseGeometryFromModel(robot);
  ex.wheel_ticks_per_rev = ticks;
  return ex;
}
}  // namespace

void EstimatorHealthParams::Validate() const {
  common::RequirePositive(dead_reckoning_after_s, "dead_reckoning_after_s");
  common::RequirePositive(lost_sigma_m, "lost_sigma_m");
  common::RequirePositive(dead_reckoning_lost_m, "dead_reckoning_lost_m");
  common::RequirePositive(imu_gap_lost_s, "imu_gap_lost_s");
  common::RequirePositive(fault_hold_s, "fault_hold_s");
}

void EstimatorNodeParams::Validate() const {
  mhe.Validate();
  imu_gate.Validate();
  health.Validate();
  icp.Validate();
  map.Validate();
  common::RequireNonNegative(icp_compute_time_s, "icp_compute_time_s");
  common::RequireNonNegative(icp_extra_delay_s, "icp_extra_delay_s");
  common::RequirePositive(guess_sigma_floor_m, "guess_sigma_floor_m");
  if (icp_compute_time_s + icp_extra_delay_s > (mhe.window_size - 2) * mhe.keyframe_period_s)
    throw std::invalid_argument("ICP latency exceeds the estimator's window: its results would find no keyframe");
}

EstimatorNodeParams LoadEstimatorNodeParams(const YAML::Node& node, const common::ConfigContext& ctx) {
  EstimatorNodeParams p;
  common::FieldReader r(node, ctx);
  r("mhe", p.mhe);
  r("imu_gate", p.imu_gate);
  r("health", p.health);
  r("map", p.map);
  r("icp_compute_time_s", p.icp_compute_time_s);
  r("icp_extra_delay_s", p.icp_extra_delay_s);
  r("pipeline_icp", p.pipeline_icp);
  r("guess_sigma_floor_m", p.guess_sigma_floor_m);
  r.Known("icp");
  r.RejectUnknownKeys();
  if (node["icp"]) p.icp = localization::LoadIcpParams(node["icp"], ctx.Child("icp"));
  common::ValidateAt(p, node, ctx);
  return p;
}

EstimatorNode::EstimatorNode(const EstimatorNodeParams& params, const common::BuildingModel& model,
                             const common::RobotModel& robot, double ticks)
    : params_(params),
      map_(model, params.map),
      icp_(map_, params.icp),
      mhe_(params.mhe, ExtrinsicsFrom(robot, ticks)),
      imu_gate_(params.imu_gate) {
  params_.Validate();
}

void EstimatorNode::Initialize(double t, const common::Rigidd& T_building_base) {
  mhe_.Initialize(t, T_building_base);
  t_last_pose_s_ = t;
  p_last_pose_ = T_building_base.p;
}

namespace {
// A device at fault (or in emergency stop) delivers nothing the estimator trusts.
bool Trusted(const hal::Readings& r, hal::Device d) {
  const hal::DeviceHealth h = r.device(d).health;
  return h != hal::DeviceHealth::kFault && h != hal::DeviceHealth::kEmergencyStop;
}
}  // namespace

void EstimatorNode::Ingest(const hal::Readings& r) {
  hal::Readings copy = r;
  Ingest(std::move(copy));
}

void EstimatorNode::Ingest(hal::Readings&& r) {
  IngestSamples(r);
  if (Trusted(r, hal::Device::kLidar)) {
    for (auto& s : r.lidar_scans) scans_.emplace_back(r.t_s, std::move(s));
  } else {
    stats_.ignored_samples += static_cast<int>(r.lidar_scans.size());
  }
  r.lidar_scans.clear();
}

void EstimatorNode::IngestSamples(const hal::Readings& r) {
  if (Trusted(r, hal::Device::kImu)) {
    for (const auto& s : r.imu) {
      const ImuVerdict v = imu_gate_.Check(s);
      if (v == ImuVerdict::kAccepted) mhe_.AddImu(s);
      else NoteImuReject(s, v);
    }
  } else {
    stats_.ignored_samples += static_cast<int>(r.imu.size());
  }
  if (Trusted(r, hal::Device::kBase)) {
    for (const auto& s : r.wheel_encoders) mhe_.AddWheelEncoders(s);
  } else {
    stats_.ignored_samples += static_cast<int>(r.wheel_encoders.size());
  }
}

void EstimatorNode::NoteImuReject(const hal::ImuSample& s, ImuVerdict v) {
  int& count = v == ImuVerdict::kSaturated ? stats_.imu_saturated : stats_.imu_spikes;
  ++count;
  const bool new_burst = s.t_s - t_last_reject_s_ > params_.health.fault_hold_s;
  t_last_reject_s_ = s.t_s;
  if (!new_burst) return;
  const bool sat = v == ImuVerdict::kSaturated;
  Report(s.t_s, sat ? "imu_saturated" : "imu_spike",
         sat ? "IMU sample at its range (saturated): rejected" : "IMU sample jumps past the plausibility gate: rejected");
}

namespace {
namespace profile = common::profile;
const profile::Section kSweepPrepare("estimator.sweep_prepare");
const profile::Section kIcpFilter("icp.filter");
const profile::Section kIcpDeskew("icp.deskew");
const profile::Section kIcpAlign("icp.align");
const profile::Section kWaitIcp("wait.icp");
const profile::Section kMheUpdate("estimator.mhe_update");
}  // namespace

void EstimatorNode::ProcessScan(hal::LidarScan scan, double now) {
  profile::Scope prepare(kSweepPrepare);
  ++stats_.scans;
  const double t_ref = scan.t_start_s;
  const auto guess = mhe_.StateAt(t_ref);
  if (!guess) return;
  // Everything that reads the estimator is taken here, on the caller's thread;
  // the job reads only its own copies and the (immutable) map.
  const localization::SweepMotion motion =
      localization::SampleSweepMotion(scan, t_ref, [&](double t) { return mhe_.LidarPose(*mhe_.StateAt(t)); });
  const common::Rigidd T_guess = mhe_.LidarPose(*guess);
  const Mat6 cov = mhe_.NewestPoseCovariance();
  const double sigma = std::max(params_.guess_sigma_floor_m, std::sqrt(cov.topLeftCorner<3, 3>().eigenvalues().real().maxCoeff()));
  auto job = [this, scan = std::move(scan), motion, T_guess, sigma] {
    const auto t0 = Clock::now();
    IcpOutcome o;
    hal::LidarScan filtered;
    {
      profile::Scope stage(kIcpFilter);
      filtered = icp_.FilterScan(scan);
    }
    std::vector<Eigen::Vector3f> points;
    {
      profile::Scope stage(kIcpDeskew);
      points = localization::Deskew(filtered, motion);
    }
    profile::Scope stage(kIcpAlign);
    o.result = icp_.Align(points, T_guess, sigma);
    o.wall_ms = MsSince(t0);
    return o;
  };
  const double due = now + params_.icp_compute_time_s + params_.icp_extra_delay_s;
  std::future<IcpOutcome> outcome;
  if (params_.pipeline_icp) {
    outcome = concurrency::BackgroundWorker::Shared().Submit(std::move(job));
  } else {
    std::promise<IcpOutcome> done;
    done.set_value(job());
    outcome = done.get_future();
  }
  pending_.push_back({due, t_ref, std::move(outcome), T_guess});
}

EstimatorNode::~EstimatorNode() {
  for (auto& p : pending_)   // a job still running reads this node's matcher
    if (p.outcome.valid()) p.outcome.wait();
}

void EstimatorNode::Tick(double t) {
  if (!mhe_.initialized()) return;
  bool changed = mhe_.CreateDueKeyframes() > 0;
  // A sweep is matched once its first keyframe exists and the IMU covers the sweep.
  while (!scans_.empty()) {
    const hal::LidarScan& s = scans_.front().second;
    if (s.t_start_s < mhe_.oldest_keyframe_time() - 1e-6) {   // too old for the window
      scans_.pop_front();
      continue;
    }
    if (mhe_.newest_keyframe_time() < s.t_start_s - 1e-6) break;
    const double arrived = scans_.front().first;
    ProcessScan(std::move(scans_.front().second), arrived);
    scans_.pop_front();
  }
  while (!pending_.empty() && pending_.front().due_s <= t + 1e-9) {
    PendingPose p = std::move(pending_.front());
    pending_.pop_front();
    const IcpOutcome o = [&] {
      profile::Scope wait(kWaitIcp);
      return p.outcome.get();   // waits for the worker if it is behind
    }();
    stats_.icp_ms.push_back(o.wall_ms);
    ++stats_.icp_status[localization::ToString(o.result.status)];
    bool applied = false;
    if (!localization::Usable(o.result.status)) {
      ++stats_.icp_failed;
    } else {
      ++stats_.icp_ok;
      const PoseUpdate u = mhe_.AddLidarPose(p.t_scan, o.result.T_building_lidar, o.result.covariance);
      applied = u == PoseUpdate::kApplied;
      if (applied) {
        changed = true;
        t_last_pose_s_ = t;
        pose_applied_ = true;
      } else {
        ++stats_.icp_rejected;
      }
    }
    if (icp_observer_) icp_observer_({t, p.t_scan, o.result, p.T_guess, applied});
  }
  if (changed) {
    const auto t0 = Clock::now();
    profile::Scope update(kMheUpdate);
    mhe_.Optimize();
    stats_.update_ms.push_back(MsSince(t0));
    stats_.solve_ms.push_back(mhe_.stats().last_solve_ms);
    stats_.covariance_ms.push_back(mhe_.stats().last_covariance_ms);
    stats_.iterations.push_back(mhe_.stats().last_iterations);
  }
  UpdateHealth(t);
}

namespace {
std::string Fixed(double v, const char* unit, double scale = 1.0, int decimals = 1) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f %s", decimals, v * scale, unit);
  return buf;
}
void Append(std::string& to, const std::string& what) { to += (to.empty() ? "" : "; ") + what; }
}  // namespace

void EstimatorNode::UpdateHealth(double t) {
  const EstimatorHealthParams& hp = params_.health;
  // Dead reckoning: no LiDAR pose for a while.
  const double no_pose_s = t - t_last_pose_s_;
  stats_.max_dead_reckoning_s = std::max(stats_.max_dead_reckoning_s, no_pose_s);
  const auto now = mhe_.StateAt(t);
  const Eigen::Vector3d p_now = now ? mhe_.BasePose(*now).p : p_last_pose_;
  if (pose_applied_) p_last_pose_ = p_now;
  pose_applied_ = false;
  const double drift_m = (p_now - p_last_pose_).norm();
  stats_.max_dead_reckoning_m = std::max(stats_.max_dead_reckoning_m, drift_m);
  if (!dead_reckoning_ && no_pose_s > hp.dead_reckoning_after_s) {
    dead_reckoning_ = true;
    Report(t, "lidar_no_pose", "no LiDAR pose for " + Fixed(no_pose_s, "s") + ": dead reckoning on IMU and odometry");
  } else if (dead_reckoning_ && no_pose_s <= hp.dead_reckoning_after_s) {
    dead_reckoning_ = false;
    Report(t, "lidar_pose_back", "LiDAR pose applied again");
  }
  // Stuck wheels: declared or readmitted by the odometry's check.
  const auto& stuck = mhe_.stuck_wheels();
  for (int i = 0; i < hal::kNumWheels; ++i) {
    if (stuck[i] == stuck_reported_[i]) continue;
    stuck_reported_[i] = stuck[i];
    Report(t, stuck[i] ? "wheel_stuck" : "wheel_readmitted",
           std::string("wheel encoder ") + std::to_string(i) +
               (stuck[i] ? " stands while its partner turns: left out of the odometry" : " turns again: readmitted"));
  }
  std::string lost, degraded;
  const Mat6 cov = mhe_.NewestPoseCovariance();
  const double sigma = std::sqrt(std::max(0.0, cov.topLeftCorner<3, 3>().eigenvalues().real().maxCoeff()));
  if (!(sigma <= hp.lost_sigma_m))
    Append(lost, "position sigma " + Fixed(sigma, "mm", 1e3) + " above " + Fixed(hp.lost_sigma_m, "mm", 1e3));
  const auto& imu = imu_gate_.last_accepted();
  const double imu_gap = imu ? t - imu->t_s : 0.0;
  if (imu_gap > hp.imu_gap_lost_s) Append(lost, "no usable IMU sample for " + Fixed(imu_gap, "s"));
  if (drift_m > hp.dead_reckoning_lost_m)
    Append(lost, "dead reckoning " + Fixed(drift_m, "m", 1.0, 2) + " without a LiDAR pose (limit " +
                     Fixed(hp.dead_reckoning_lost_m, "m", 1.0, 2) + ")");
  if (dead_reckoning_) Append(degraded, "no LiDAR pose for " + Fixed(no_pose_s, "s"));
  for (int i = 0; i < hal::kNumWheels; ++i)
    if (stuck[i]) Append(degraded, "wheel encoder " + std::to_string(i) + " stuck (left out)");
  if (t - t_last_reject_s_ <= hp.fault_hold_s)
    Append(degraded, "IMU samples rejected (" + std::to_string(stats_.imu_spikes) + " spikes, " +
                         std::to_string(stats_.imu_saturated) + " saturated)");
  const EstimatorHealth was = health_;
  health_ = !lost.empty() ? EstimatorHealth::kLost : !degraded.empty() ? EstimatorHealth::kDegraded : EstimatorHealth::kOk;
  health_reason_ = !lost.empty() ? lost : degraded;
  if (!lost.empty() && !was_usable_) return;   // still on the start's prior
  was_usable_ = true;
  // Before the first usable estimate (the start's wide prior) nothing is lost yet.
  if (health_ == EstimatorHealth::kLost && was != EstimatorHealth::kLost) {
    lost_reported_ = true;
    Report(t, "localization_lost", health_reason_);
  }
  if (health_ != EstimatorHealth::kLost && lost_reported_) {
    lost_reported_ = false;
    Report(t, "localization_recovered", "estimate usable again (" + std::string(ToString(health_)) + ")");
  }
}

std::optional<BaseEstimate> EstimatorNode::Estimate(double t) const {
  const auto s = mhe_.StateAt(t);
  if (!s) return std::nullopt;
  BaseEstimate e;
  e.t_s = t;
  e.T_building_base = mhe_.BasePose(*s);
  e.v_building_mps = s->v;
  // The last accepted IMU sample: a rejected spike never reaches the controller.
  const auto& imu = imu_gate_.last_accepted();
  e.omega_base_radps = Eigen::Vector3d(imu ? Eigen::Vector3d(imu->angular_velocity_radps.data()) : Eigen::Vector3d::Zero()) - s->bg;
  e.covariance = mhe_.NewestPoseCovariance();
  e.health = health_;
  e.health_reason = health_reason_;
  return e;
}

}  // namespace waco::estimation
