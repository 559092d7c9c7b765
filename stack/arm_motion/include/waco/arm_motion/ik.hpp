#pragma once
// Iterative inverse kinematics of the arm (paper Sec. III-D.3): damped least
// squares (Levenberg-Marquardt on the pose error) over the kinematic chain from
// the URDF, with the joint limits respected (limited joints are kept inside their
// range; continuous joints stay near the seed), and seeded random restarts when a
// start converges to a local minimum. Frames: the target is the pose of the tool
// frame (any frame on the chain's tip) in the chain's root frame (arm_base).

#include <optional>
#include <vector>

#include "waco/common/random.hpp"
#include "waco/common/robot_model.hpp"

namespace waco::arm_motion {

struct IkParams {
  int max_iterations = 200;               // per start (the seed, each restart)
  double position_tolerance_m = 2e-5;     // converged below both; well inside the 0.1 mm the task needs
  double rotation_tolerance_rad = 1e-4;
  double damping = 1e-3;                  // lambda of the damped least squares: J J' + lambda^2 I
  double max_step_rad = 0.3;              // per iteration, per joint
  double rotation_weight_m = 0.2;         // metres of position error worth one radian
  int restarts = 12;                      // random restarts after the seed fails
  std::uint64_t seed = 5;                 // of the restarts' random starts
  template <class V>
  void VisitFields(V& v) {
    v("max_iterations", max_iterations);
    v("position_tolerance_m", position_tolerance_m);
    v("rotation_tolerance_rad", rotation_tolerance_rad);
    v("damping", damping);
    v("max_step_rad", max_step_rad);
    v("rotation_weight_m", rotation_weight_m);
    v("restarts", restarts);
    v("seed", seed);
  }
  void Validate() const;
};

enum class IkStatus { kConverged, kNotConverged };

struct IkResult {
  IkStatus status = IkStatus::kNotConverged;
  std::vector<double> q;
  double position_error_m = 0.0;
  double rotation_error_rad = 0.0;
  int iterations = 0;   // over all starts
};

class InverseKinematics {
 public:
  InverseKinematics(const common::KinematicChain& chain, const IkParams& params);
  // Joint angles putting the chain's tip at T_root_tip, from `seed`. Continuous
  // joints are returned within pi of their seed value.
  IkResult Solve(const common::Rigidd& T_root_tip, const std::vector<double>& seed) const;
  // As Solve, but tries the seed and every restart and returns the converged
  // solution a joint move from `seed` reaches soonest (largest joint change
  // over its velocity limit): a seed whose descent fails would otherwise take
  // the first restart that converges, often another arm branch far away.
  IkResult SolveNearest(const common::Rigidd& T_root_tip, const std::vector<double>& seed) const;
  // Time (s) a joint move q0 -> q1 takes at the joints' velocity limits.
  double MoveTime(const std::vector<double>& q0, const std::vector<double>& q1) const;
  const common::KinematicChain& chain() const { return chain_; }
  bool WithinLimits(const std::vector<double>& q) const;

 private:
  IkResult Search(const common::Rigidd& target, const std::vector<double>& seed, bool nearest) const;
  bool Descend(const common::Rigidd& target, std::vector<double>& q, int& iterations, double& pos_err,
               double& rot_err) const;
  common::KinematicChain chain_;
  IkParams params_;
};

}  // namespace waco::arm_motion
