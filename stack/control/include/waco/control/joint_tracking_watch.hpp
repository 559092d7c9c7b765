#pragma once
// JointTrackingWatch: notices an arm joint that stops following its reference
// (a torque fault, an unpowered or jammed actuator). Every control cycle it
// checks two things per joint, each against a limit held for `max_time_s`:
//
//   position  the torque loop's position reference q_ref against the measured
//             position (rad, the hal's arm reading): above `max_error_rad`;
//   torque    the torque commanded for the period the reading was taken in
//             against the torque the joint's sensor measured (N m): above
//             `max_torque_error_Nm` (an actuator that does not deliver).
//
// Why both: the torque loop's velocity guard slides q_ref back toward the
// measurement when a lag cannot be closed within the velocity limit, by at
// most (v_cap - |dq_ref|) Kd / Kp (arm_controller.hpp): a joint that does not
// move at all shows no more than that lag (0.045 rad for j1 without torque in
// fault_arm_torque) while healthy joints reach a third of it (0.015 rad in
// paper_experiment's short run), so the position check alone is slow to tell
// them apart; the missing torque shows at once. The position check still
// catches a jammed joint whose actuator delivers. The defaults and the
// measured errors: docs/faults.md (results.json mpc.tracking_error_max_rad and
// mpc.torque_error_max_Nm are the largest a run saw).
//
// Single-threaded (the manager's cycle). Times on the robot clock (s).

#include <array>
#include <optional>
#include <string>

#include "waco/hal_iface/types.hpp"

namespace waco::control {

struct JointTrackingWatchParams {
  double max_error_rad = 0.03;        // rad; |q_ref - q| above this ...
  double max_torque_error_Nm = 1.0;   // N m; or |commanded - measured torque| above this ...
  double max_time_s = 0.25;           // s; ... for longer than this: the joint is not following
  template <class V>
  void VisitFields(V& v) {
    v("max_error_rad", max_error_rad);
    v("max_torque_error_Nm", max_torque_error_Nm);
    v("max_time_s", max_time_s);
  }
  void Validate() const;
};

struct TrackingFault {
  enum class Kind { kPosition, kTorque };
  Kind kind = Kind::kPosition;
  int joint = -1;           // 0..5 (j1..j6)
  double error = 0.0;       // when declared: q_ref - q (rad), or commanded - measured torque (N m)
  double since_s = 0.0;     // the error has been above the limit since then
  double t_s = 0.0;         // declared at
  // "joint j1 not following: tracking error 0.031 rad for 0.25 s" or
  // "joint j1 not delivering its torque: 6.20 N m short of the command for 0.25 s"
  std::string Describe() const;
};

class JointTrackingWatch {
 public:
  explicit JointTrackingWatch(const JointTrackingWatchParams& params);
  // One control cycle at robot time t_s: the position references, the
  // measured positions and, in torque mode, the torque commanded for the period
  // the reading was taken in with the measured torques. Returns the fault in the
  // cycle a joint's error has stayed above its limit for max_time_s (the largest
  // relative to its limit when several do), nullopt otherwise. A gap of more
  // than max_time_s since the last call starts the history afresh.
  std::optional<TrackingFault> Update(double t_s, const hal::ArmVector& q_ref_rad, const hal::ArmVector& q_rad,
                                      const std::optional<hal::ArmVector>& torque_cmd_Nm = std::nullopt,
                                      const hal::ArmVector& torque_Nm = {});
  // Forget the history (the arm is no longer tracked by the torque loop).
  void Reset() {
    position_since_s_.fill(-1.0);
    torque_since_s_.fill(-1.0);
    last_t_s_ = -1.0;
  }
  double max_error_seen_rad() const { return max_error_seen_rad_; }       // over every Update
  double max_torque_error_seen_Nm() const { return max_torque_seen_Nm_; }  // over every Update with torques

 private:
  JointTrackingWatchParams params_;
  // One joint's error against its limit: the fault when it has been above for max_time_s.
  std::optional<TrackingFault> Check(TrackingFault::Kind kind, int joint, double error, double limit, double t_s,
                                     double& since_s) const;
  std::array<double, hal::kNumArmJoints> position_since_s_{}, torque_since_s_{};
  double last_t_s_ = -1.0;
  double max_error_seen_rad_ = 0.0, max_torque_seen_Nm_ = 0.0;
};

}  // namespace waco::control
