#pragma once
// What a run records into its message bus besides the hal streams (docs/logs.md,
// "Topics"; private to the runner):
//
//   RecordFixedContent  once, at t = 0: the building as planned and as built,
//                       the as-built deviations, the robot's fixed frames
//   StackRecorder       a mission's stack outputs, polled after the manager's
//                       step in every cycle and written at their robot time:
//                       the estimate (and the map -> base_link transform), ICP
//                       results (the estimator's observer), the navigation
//                       map's obstacle cells, base plans, the MPC's planned
//                       base and end-effector trajectories, HAL results, task
//                       state changes and manager and estimator events, the
//                       arm's frames from the manager's arm reading
//   TruthTopics         ground truth on /truth/..., from GroundTruthRecorder at
//                       its rate, and the marker's dots as they appear
//   StationTopics       a stations run's: the above and each station's HAL results
//
// Recording only reads: nothing here changes what the stack computes (the map
// is looked at every map_period_s, which waits for a pipelined map insertion
// as the navigator itself would at its next sweep, without applying it).
// Frames: "map" is the building frame; robot-clock seconds. One thread.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "log_channels.hpp"
#include "waco/foxglove/stack_messages.hpp"
#include "waco/manager/manager.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/world.hpp"

namespace waco::runner {

struct StackRecordParams {
  double estimate_rate_hz = 50.0;     // /stack/estimate, /stack/estimate/pose, /tf (the estimator metrics' rate)
  double arm_frames_rate_hz = 20.0;   // /tf_arm
  double mpc_rate_hz = 10.0;          // /stack/mpc/*: at most this often, when the MPC solved since
  double map_period_s = 5.0;          // /stack/map: at most this often, when the obstacle grid changed
  foxglove::MapSceneParams map;
  void Validate() const;
};

// The building (as planned: the stack's model; as built: the simulator's
// world, when given), the deviations and objects of `s.as_built`, and every
// fixed joint of the robot's URDF as a transform.
void RecordFixedContent(LogChannels& log, const Scenario& s, const World& world, bool with_truth);

class StackRecorder final : public Component {
 public:
  // All references must outlive the recorder; `estimator` (null with
  // stack.localization: truth) gets the recorder as its ICP observer. `mgr`
  // is null in a scripted-driver run: then only the estimator is recorded.
  StackRecorder(LogChannels& log, const manager::Manager* mgr, manager::EstimateSource estimate,
                estimation::EstimatorNode* estimator, const common::RobotModel& robot,
                const StackRecordParams& params = {});
  ~StackRecorder() override;   // leaves the estimator without the observer
  StackRecorder(const StackRecorder&) = delete;
  StackRecorder& operator=(const StackRecorder&) = delete;
  void Tick(double t_s) override;

 private:
  void RecordEstimate(double t_s);
  void RecordArmFrames(double t_s);
  void RecordTasks(double t_s);
  void RecordEvents(double t_s);
  void RecordPlan(double t_s);
  void RecordMpc(double t_s);
  void RecordMap(double t_s);
  void WriteTaskEvent(const foxglove::TaskEvent& e);

  LogChannels& log_;
  const manager::Manager* mgr_;
  manager::EstimateSource estimate_;
  estimation::EstimatorNode* estimator_;
  const common::RobotModel& robot_;
  StackRecordParams params_;
  std::vector<std::string> arm_joints_;
  struct Ids {
    std::uint16_t tf, estimate, estimate_pose, icp, map, plan, mpc_base, mpc_ee, hal, tasks, log, tf_arm;
  } id_{};
  double next_estimate_s_ = 0.0, next_arm_s_ = 0.0, next_mpc_s_ = 0.0, next_map_s_ = 0.0;
  std::vector<task_interface::TaskState> task_states_;
  std::vector<std::optional<Eigen::Vector3d>> hal_seen_;
  std::size_t events_seen_ = 0, faults_seen_ = 0, mpc_solves_seen_ = 0;
  std::uint64_t plan_id_ = 0, map_version_ = 0;
  bool map_recorded_ = false;
};

class TruthTopics {
 public:
  explicit TruthTopics(LogChannels& log);
  // One ground-truth sample, with the dots so far (a new one is recorded).
  void Write(const sim::GroundTruth& g, const std::vector<sim::DotEvent>& dots);

 private:
  LogChannels& log_;
  std::uint16_t truth_, base_pose_, ee_pose_, tf_, dots_;
  std::size_t dots_seen_ = 0;
};

// A stations run's log: the fixed content (at construction), ground truth
// (truth(), one set of topics for every station: each station's clock starts
// at 0 again) and each station's HAL results on /stack/hal.
class StationTopics {
 public:
  StationTopics(LogChannels& log, const Scenario& s, const World& world);
  TruthTopics& truth() { return truth_; }
  // At the station's end, robot time t_s, named by the station.
  void HalResults(double t_s, const std::string& station, const std::vector<fine_localization::HalResult>& results);

 private:
  LogChannels& log_;
  TruthTopics truth_;
  std::uint16_t hal_;
};

}  // namespace waco::runner
