#include "waco/estimation/estimator_node.hpp"

#include <chrono>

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

void EstimatorNodeParams::Validate() const {
  mhe.Validate();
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
    : params_(params), map_(model, params.map), icp_(map_, params.icp), mhe_(params.mhe, ExtrinsicsFrom(robot, ticks)) {
  params_.Validate();
}

void EstimatorNode::Initialize(double t, const common::Rigidd& T_building_base) { mhe_.Initialize(t, T_building_base); }

namespace {
// A device at fault (or in emergency stop) delivers nothing the estimator trusts.
bool Trusted(const hal::Readings& r, hal::Device d) {
  const hal::DeviceHealth h = r.device(d).health;
  return h != hal::DeviceHealth::kFault && h != hal::DeviceHealth::kEmergencyStop;
}
}  // namespace

void EstimatorNode::Ingest(const hal::Readings& r) {
  if (Trusted(r, hal::Device::kImu)) {
    for (const auto& s : r.imu) {
      mhe_.AddImu(s);
      last_imu_ = s;
    }
  } else {
    stats_.ignored_samples += static_cast<int>(r.imu.size());
  }
  if (Trusted(r, hal::Device::kBase)) {
    for (const auto& s : r.wheel_encoders) mhe_.AddWheelEncoders(s);
  } else {
    stats_.ignored_samples += static_cast<int>(r.wheel_encoders.size());
  }
  if (Trusted(r, hal::Device::kLidar)) {
    for (const auto& s : r.lidar_scans) scans_.emplace_back(r.t_s, s);
  } else {
    stats_.ignored_samples += static_cast<int>(r.lidar_scans.size());
  }
}

void EstimatorNode::ProcessScan(hal::LidarScan scan, double now) {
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
    o.result = icp_.Align(localization::Deskew(icp_.FilterScan(scan), motion), T_guess, sigma);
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
  pending_.push_back({due, t_ref, std::move(outcome)});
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
    const IcpOutcome o = p.outcome.get();   // waits for the worker if it is behind
    stats_.icp_ms.push_back(o.wall_ms);
    ++stats_.icp_status[localization::ToString(o.result.status)];
    if (!localization::Usable(o.result.status)) {
      ++stats_.icp_failed;
      continue;
    }
    ++stats_.icp_ok;
    const PoseUpdate u = mhe_.AddLidarPose(p.t_scan, o.result.T_building_lidar, o.result.covariance);
    if (u == PoseUpdate::kApplied) changed = true;
    else ++stats_.icp_rejected;
  }
  if (changed) {
    const auto t0 = Clock::now();
    mhe_.Optimize();
    stats_.update_ms.push_back(MsSince(t0));
    stats_.solve_ms.push_back(mhe_.stats().last_solve_ms);
    stats_.covariance_ms.push_back(mhe_.stats().last_covariance_ms);
    stats_.iterations.push_back(mhe_.stats().last_iterations);
  }
}

std::optional<BaseEstimate> EstimatorNode::Estimate(double t) const {
  const auto s = mhe_.StateAt(t);
  if (!s) return std::nullopt;
  BaseEstimate e;
  e.t_s = t;
  e.T_building_base = mhe_.BasePose(*s);
  e.v_building_mps = s->v;
  e.omega_base_radps = Eigen::Vector3d(last_imu_.angular_velocity_radps.data()) - s->bg;
  e.covariance = mhe_.NewestPoseCovariance();
  return e;
}

}  // namespace waco::estimation
