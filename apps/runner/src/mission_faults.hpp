#pragma once
// Mission faults (private to the runner): results.json `faults`, how a mission
// ended after an injected fault (docs/faults.md). One section for every fault
// scenario, sensor and actuator alike:
//
//   injected              the faults the scenario injects (InjectedFaults) plus a
//                         stop signal received at run time, sorted by t_s
//   fault_t_s             the first of them (null: none known)
//   detected              the manager's first safe stop at or after fault_t_s
//                         (without a known fault: its first safe stop); null: none
//   safe_stop             from ground truth at every physics step, from detected.t_s
//                         on (MotionMetrics::StopSummary) plus arm_held,
//                         base_stopped_after_fault_s and the speeds at the
//                         detection; null without a detection
//   ending                the run's status
//   task_failures         [{id, status, reason}] of tasks failed or skipped
//   collisions            contacts in ground truth
//   dots_after_detection  dots (ground truth) placed after the detection, before
//                         the next task started (or at all after a mission stop)
//   dots_from_bad_pose    those, plus dots whose station pose (HAL's result, else
//                         the estimate at the dot) was off the truth by more than
//                         bad_pose_tolerance_m
//
// Times on the robot clock (s). Single-threaded: the run's loop.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mission_trace.hpp"
#include "motion_metrics.hpp"
#include "waco/manager/manager.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

// The faults a scenario injects: sim.faults.*, the sensors' dropout and
// no-return windows, operator estop commands ({kind, t_s[, end_s], detail}).
nlohmann::json InjectedFaults(const Scenario& scenario);

class FaultWatch {
 public:
  // All references must outlive the watch; `estimate` is the manager's source.
  FaultWatch(const Scenario& scenario, const TruthView& truth, const manager::Manager& manager,
             manager::EstimateSource estimate, MotionMetrics& motion);
  // After every executor step: a new dot's estimate error, and the stop
  // measurement started at the detection.
  void Tick();
  // A stop signal (SIGTERM, SIGINT) reached the run at robot time t_s.
  void SignalReceived(double t_s);
  // results.json `faults` (see the file comment).
  nlohmann::json Summary(const std::string& status, const MissionTrace& trace) const;

 private:
  std::optional<manager::StopRecord> Detection() const;
  double DotPoseError(std::size_t dot, const MissionTrace& trace) const;

  const TruthView& truth_;
  const manager::Manager& mgr_;
  manager::EstimateSource estimate_;
  MotionMetrics& motion_;
  double stop_window_s_;                  // how long a detected stop is watched (the manager's settle)
  nlohmann::json injected_;
  std::vector<double> dot_estimate_error_m_;   // per ground-truth dot: |estimate - truth| of the base position
  nlohmann::json at_detection_;                 // the truth's base speed and largest joint rate when detected
};

}  // namespace waco::runner
