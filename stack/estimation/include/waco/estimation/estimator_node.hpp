#pragma once
// EstimatorNode: the state-estimation component of the stack. It takes the hal
// readings, builds the LiDAR map from the as-planned building model, de-skews
// and matches every sweep with ICP (its result becoming visible a modelled
// latency later: compute time plus a configurable delay, so lockstep runs stay
// deterministic), feeds IMU, wheel odometry and ICP poses to the moving-horizon
// estimator, and answers the controller's question "where is the base now?"
// with the estimate forward-propagated through the IMU to the asked time.

#include <deque>
#include <future>
#include <map>
#include <string>
#include <optional>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/estimation/mhe.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/localization/icp.hpp"
#include "waco/localization/model_map.hpp"

namespace waco::estimation {

struct EstimatorNodeParams {
  MheParams mhe;
  localization::IcpParams icp;
  localization::ModelMapParams map;
  double icp_compute_time_s = 0.02;   // modelled compute time of one ICP (s; lockstep)
  double icp_extra_delay_s = 0.0;     // configurable transport delay on top (s)
  // ICP (de-skew, filter, align) of a sweep runs on the background worker
  // (concurrency::BackgroundWorker::Shared()) from the sweep's processing until its
  // result is due (the modelled latency above), where it is joined: results are
  // bit-identical to running it inline, and the second core does the work.
  // false: inline.
  bool pipeline_icp = true;
  double guess_sigma_floor_m = 0.02;  // floor of the prediction's sigma for ICP's outlier gate (m)
  void Validate() const;
};

// Loads `estimator:` (mhe, icp, map, icp_compute_time_s, icp_extra_delay_s,
// pipeline_icp, guess_sigma_floor_m).
EstimatorNodeParams LoadEstimatorNodeParams(const YAML::Node& node, const common::ConfigContext& ctx);

struct BaseEstimate {
  double t_s = 0.0;
  common::Rigidd T_building_base;
  Eigen::Vector3d v_building_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_base_radps = Eigen::Vector3d::Zero();
  Mat6 covariance = Mat6::Identity();   // [position, rotation] of the newest keyframe
};

struct EstimatorNodeStats {
  std::vector<double> icp_ms;          // wall time per ICP (de-skew + filter + align)
  std::vector<double> update_ms;       // wall time per estimator update (solve + covariance)
  std::vector<double> solve_ms, covariance_ms, iterations;
  int scans = 0, icp_ok = 0, icp_failed = 0, icp_rejected = 0;
  std::map<std::string, int> icp_status;
  // Samples not fused because their device reported a fault or an emergency
  // stop at the time of the read (docs/hal_iface.md, device-health policy).
  int ignored_samples = 0;
};

class EstimatorNode {
 public:
  EstimatorNode(const EstimatorNodeParams& params, const common::BuildingModel& model,
                const common::RobotModel& robot, double wheel_ticks_per_rev);
  // Waits for its pipelined ICP jobs.
  ~EstimatorNode();
  // Pinned: a pipelined ICP job refers to this node's map and matcher.
  EstimatorNode(const EstimatorNode&) = delete;
  EstimatorNode& operator=(const EstimatorNode&) = delete;
  // Starts the estimator at t with a rough start pose (global localization is out of scope).
  void Initialize(double t_s, const common::Rigidd& T_building_base);
  void Ingest(const hal::Readings& readings);
  // Runs what is due at t: keyframes, ICP of arrived sweeps, ICP results whose
  // latency has elapsed, an estimator update.
  void Tick(double t_s);
  std::optional<BaseEstimate> Estimate(double t_s) const;
  const EstimatorNodeStats& stats() const { return stats_; }
  const MovingHorizonEstimator& mhe() const { return mhe_; }

 private:
  // Starts the ICP of a sweep (on the worker when pipelined); its result joins
  // in Tick when due.
  void ProcessScan(hal::LidarScan scan, double now);
  struct IcpOutcome {
    localization::IcpResult result;
    double wall_ms = 0.0;
  };
  EstimatorNodeParams params_;
  localization::ModelMap map_;
  localization::Icp icp_;
  MovingHorizonEstimator mhe_;
  std::deque<std::pair<double, hal::LidarScan>> scans_;   // arrival time, sweep
  struct PendingPose {
    double due_s;
    double t_scan;
    std::future<IcpOutcome> outcome;   // pipelined: the worker's; inline: ready
  };
  std::deque<PendingPose> pending_;
  hal::ImuSample last_imu_;
  EstimatorNodeStats stats_;
};

}  // namespace waco::estimation
