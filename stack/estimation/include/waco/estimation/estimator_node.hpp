#pragma once
// EstimatorNode: the state-estimation component of the stack. It takes the hal
// readings, builds the LiDAR map from the as-planned building model, de-skews
// and matches every sweep with ICP (its result becoming visible a modelled
// latency later: compute time plus a configurable delay, so lockstep runs stay
// deterministic), feeds IMU, wheel odometry and ICP poses to the moving-horizon
// estimator, and answers the controller's question "where is the base now?"
// with the estimate forward-propagated through the IMU to the asked time.
//
// Sensor faults (docs/faults.md): IMU samples pass ImuGate first (spikes and
// saturated samples are rejected and counted); the estimator leaves a stuck
// wheel encoder out of its odometry (sensor_checks.hpp); without LiDAR poses it
// dead-reckons on IMU and odometry. Its health (ok / degraded / lost, with the
// reason) comes with every estimate, and every detection is a FaultEvent.

#include <deque>
#include <functional>
#include <future>
#include <map>
#include <string>
#include <optional>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/config.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/estimation/mhe.hpp"
#include "waco/estimation/sensor_checks.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/localization/icp.hpp"
#include "waco/localization/model_map.hpp"

namespace waco::estimation {

// When the estimate is degraded (usable, a sensor out) or lost (do not move on it).
struct EstimatorHealthParams {
  double dead_reckoning_after_s = 1.0;   // no LiDAR pose applied for this long: degraded (dead reckoning)
  double lost_sigma_m = 0.10;            // largest position sigma (m, 1-sigma, worst axis) of a usable estimate
  // Dead reckoning this far (m, straight line from the estimate at the last
  // applied LiDAR pose): lost. The window's covariance is no guard on its own
  // over long dead reckoning (fault_lidar_blackout: its sigma fell from 11 to
  // 3 cm at a standstill with no LiDAR); the distance is.
  double dead_reckoning_lost_m = 2.0;
  double imu_gap_lost_s = 0.5;           // no accepted IMU sample for this long: lost (nothing to propagate)
  double fault_hold_s = 1.0;             // a rejected IMU sample keeps the estimate degraded this long
  template <class V>
  void VisitFields(V& v) {
    v("dead_reckoning_after_s", dead_reckoning_after_s);
    v("lost_sigma_m", lost_sigma_m);
    v("dead_reckoning_lost_m", dead_reckoning_lost_m);
    v("imu_gap_lost_s", imu_gap_lost_s);
    v("fault_hold_s", fault_hold_s);
  }
  void Validate() const;
};

enum class EstimatorHealth { kOk, kDegraded, kLost };
constexpr std::array<std::pair<EstimatorHealth, const char*>, 3> EnumValues(EstimatorHealth) {
  return {{{EstimatorHealth::kOk, "ok"}, {EstimatorHealth::kDegraded, "degraded"}, {EstimatorHealth::kLost, "lost"}}};
}
inline const char* ToString(EstimatorHealth h) { return common::EnumName(h); }

// One detection (or its end), at robot time t_s. Kinds: imu_spike,
// imu_saturated (the first of a burst: none for fault_hold_s before),
// wheel_stuck, wheel_readmitted, lidar_no_pose, lidar_pose_back,
// localization_lost, localization_recovered.
struct FaultEvent {
  double t_s = 0.0;
  std::string kind;
  std::string detail;
};

struct EstimatorNodeParams {
  MheParams mhe;
  ImuGateParams imu_gate;
  EstimatorHealthParams health;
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

// Loads `estimator:` (mhe, imu_gate, health, icp, map, icp_compute_time_s,
// icp_extra_delay_s, pipeline_icp, guess_sigma_floor_m).
EstimatorNodeParams LoadEstimatorNodeParams(const YAML::Node& node, const common::ConfigContext& ctx);

struct BaseEstimate {
  double t_s = 0.0;
  common::Rigidd T_building_base;
  Eigen::Vector3d v_building_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_base_radps = Eigen::Vector3d::Zero();
  Mat6 covariance = Mat6::Identity();   // [position, rotation] of the newest keyframe
  EstimatorHealth health = EstimatorHealth::kOk;
  std::string health_reason;            // empty when ok
};

// One ICP result as the estimator handled it, when its modelled latency ended
// (the run's log records these: SetIcpObserver).
struct IcpReport {
  double t_s = 0.0;                      // robot time it was handled at
  double t_scan_s = 0.0;                 // the sweep's reference time (its first firing)
  localization::IcpResult result;
  common::Rigidd T_building_lidar_guess; // the prediction the alignment started from
  bool applied = false;                  // fused by the estimator (usable, not rejected)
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
  int imu_spikes = 0, imu_saturated = 0;   // IMU samples the gate rejected
  double max_dead_reckoning_s = 0.0;       // longest time without an applied LiDAR pose (after the first)
  double max_dead_reckoning_m = 0.0;       // and the farthest the estimate went from where that pose put it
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
  // Takes in one Read's readings; the rvalue form moves the LiDAR sweeps in
  // (about 0.6 MB each) instead of copying them and leaves none in `readings`.
  void Ingest(const hal::Readings& readings);
  void Ingest(hal::Readings&& readings);
  // Runs what is due at t: keyframes, ICP of arrived sweeps, ICP results whose
  // latency has elapsed, an estimator update.
  void Tick(double t_s);
  std::optional<BaseEstimate> Estimate(double t_s) const;
  const EstimatorNodeStats& stats() const { return stats_; }
  const MovingHorizonEstimator& mhe() const { return mhe_; }
  EstimatorHealth health() const { return health_; }
  const std::string& health_reason() const { return health_reason_; }
  const std::vector<FaultEvent>& faults() const { return faults_; }
  // Called in Tick for every ICP result handled, on the caller's thread; it must
  // not call back into the node. Observing changes nothing the node computes.
  void SetIcpObserver(std::function<void(const IcpReport&)> observer) { icp_observer_ = std::move(observer); }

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
    common::Rigidd T_guess;            // for the observer
  };
  std::function<void(const IcpReport&)> icp_observer_;
  std::deque<PendingPose> pending_;
  // Health: evaluated at the end of every Tick; events on every change.
  void UpdateHealth(double t);
  void IngestSamples(const hal::Readings& r);   // all but the LiDAR sweeps
  void NoteImuReject(const hal::ImuSample& s, ImuVerdict v);
  void Report(double t, const std::string& kind, const std::string& detail) { faults_.push_back({t, kind, detail}); }
  ImuGate imu_gate_;
  double t_last_pose_s_ = 0.0;     // the last applied LiDAR pose (or the start)
  bool pose_applied_ = false;      // in this Tick
  Eigen::Vector3d p_last_pose_ = Eigen::Vector3d::Zero();   // the base position estimated then (building frame)
  double t_last_reject_s_ = -1e300;
  bool dead_reckoning_ = false;
  bool was_usable_ = false;      // an estimate was usable once (the start's prior is not)
  bool lost_reported_ = false;
  std::array<bool, hal::kNumWheels> stuck_reported_{};
  EstimatorHealth health_ = EstimatorHealth::kOk;
  std::string health_reason_;
  std::vector<FaultEvent> faults_;
  EstimatorNodeStats stats_;
};

}  // namespace waco::estimation
