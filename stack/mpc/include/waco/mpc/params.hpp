#pragma once
// Configuration of the whole-body MPC: one Params struct per concern, defaults
// from the paper (Sec. III-D.2) or OCS2's mobile-manipulator example where the
// paper gives no number, loaded from YAML (stack/mpc/config/mpc.yaml) through
// common::LoadParams (unknown keys are errors; `*_rad` fields may be given as
// `*_deg`).
//
// Each cost term is Q = weight * diag(weights), `weights` one per residual entry;
// a term with enabled: false is not added to the problem.

#include <string>

#include "waco/common/config.hpp"
#include "waco/mpc/types.hpp"

namespace waco::mpc {

template <int N>
using WeightVector = Eigen::Matrix<double, N, 1>;

// C_j: (x - x_j)' Q_j (x - x_j) over the state (x_b, y_b, theta_b, q0..q5);
// paper: Q_j = identity.
struct BaseTrackingTermParams {
  bool enabled = true;
  double weight = 1.0;
  WeightVector<kNx> weights = WeightVector<kNx>::Ones();
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("weight", weight);
    v("weights", weights);
  }
  void Validate() const;
};

// First part of C_ee: (xi(x) [-] x_ee)' Q_ee (xi(x) [-] x_ee) over [position (m),
// quaternion-distance vector]; paper: Q_ee = identity.
struct EeTrackingTermParams {
  bool enabled = true;
  double weight = 1.0;
  WeightVector<6> weights = WeightVector<6>::Ones();
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("weight", weight);
    v("weights", weights);
  }
  void Validate() const;
};

// Second part of C_ee: (x - x_d)' Q_d (x - x_d) over the state; paper:
// Q_d = 0.01 diag(0,0,0,3,10,10,0,5,0).
struct DefaultPostureTermParams {
  bool enabled = true;
  double weight = 0.01;
  WeightVector<kNx> weights = (WeightVector<kNx>() << 0, 0, 0, 3, 10, 10, 0, 5, 0).finished();
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("weight", weight);
    v("weights", weights);
  }
  void Validate() const;
};

// u' R u over the input (v_b, dtheta_b, dq0..dq5); every weight > 0; paper:
// R = identity.
struct InputTermParams {
  bool enabled = true;
  double weight = 1.0;
  WeightVector<kNu> weights = WeightVector<kNu>::Ones();
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("weight", weight);
    v("weights", weights);
  }
  void Validate() const;
};

// Phi_ee: the end-effector pose residual at the end of the horizon, weighted
// by alpha(T); paper: Q_ee,T = 10 identity.
struct EeTerminalTermParams {
  bool enabled = true;
  double weight = 10.0;
  WeightVector<6> weights = WeightVector<6>::Ones();
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("weight", weight);
    v("weights", weights);
  }
  void Validate() const;
};

// Not in the paper (off by default): C_j at the end of the horizon, weighted by
// (1 - alpha(T)); reduces the base's lag behind a moving plan
// (docs/mpc_control.md).
struct BaseTerminalTermParams {
  bool enabled = false;
  double weight = 10.0;
  WeightVector<kNx> weights = WeightVector<kNx>::Ones();
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("weight", weight);
    v("weights", weights);
  }
  void Validate() const;
};

struct CostTermsParams {
  BaseTrackingTermParams base_tracking;
  EeTrackingTermParams ee_tracking;
  DefaultPostureTermParams default_posture;
  InputTermParams input;
  EeTerminalTermParams ee_terminal;
  BaseTerminalTermParams base_terminal;
  template <class V>
  void VisitFields(V& v) {
    v("base_tracking", base_tracking);
    v("ee_tracking", ee_tracking);
    v("default_posture", default_posture);
    v("input", input);
    v("ee_terminal", ee_terminal);
    v("base_terminal", base_terminal);
  }
};

// Inequality limits. They are enforced twice: as relaxed log barriers in the cost
// (OCS2: mu 0.01, delta 1e-3), so that the optimizer stays clear of them, and by
// projection of the inputs in every roll-out, so that they hold exactly in every
// returned solution. Joint position and velocity limits come from the URDF.
struct LimitsParams {
  double barrier_mu = 0.01;               // barrier weight mu (cost units)
  double barrier_delta = 1e-3;            // quadratic extension below this (half box widths; cost_terms.hpp)
  double barrier_activation = 0.3;        // the barrier acts within this (half widths) of a limit; 1e6: everywhere (OCS2)
  bool joint_position_barrier = true;     // "joint_position_limits" term (j2, j3; the others are continuous)
  bool input_barrier = true;              // "input_limits" term
  // Base speed limits (not in the paper; the wheels reach 1 m/s: 6 rad/s x 0.165 m).
  double base_speed_max_mps = 0.5;        // |v_b| (m/s)
  double base_yaw_rate_max_radps = 0.8;   // |dtheta_b| (rad/s)
  double joint_velocity_scale = 1.0;      // fraction of the URDF velocity limits (36/48 deg/s), 0.001..1
  double joint_position_margin_rad = 0.0; // kept inside the URDF position limits (rad)
  template <class V>
  void VisitFields(V& v) {
    v("barrier_mu", barrier_mu);
    v("barrier_delta", barrier_delta);
    v("barrier_activation", barrier_activation);
    v("joint_position_barrier", joint_position_barrier);
    v("input_barrier", input_barrier);
    v("base_speed_max_mps", base_speed_max_mps);
    v("base_yaw_rate_max_radps", base_yaw_rate_max_radps);
    v("joint_velocity_scale", joint_velocity_scale);
    v("joint_position_margin_rad", joint_position_margin_rad);
  }
  void Validate() const;
};

// Reference handling (paper: "if the desired target cannot be reached within the
// current time horizon, the references are interpolated and for each roll-out a
// reference is chosen such that it can be reached in the given time, assuming some
// nominal speed"). The nominal speeds are not given in the paper.
struct ReferenceParams {
  double nominal_speed_mps = 0.2;     // end-effector translation the horizon may cover per second (m/s)
  double nominal_rate_radps = 0.5;    // end-effector rotation the horizon may cover per second (rad/s)
  template <class V>
  void VisitFields(V& v) {
    v("nominal_speed_mps", nominal_speed_mps);
    v("nominal_rate_radps", nominal_rate_radps);
  }
  void Validate() const;
};

// iLQR with Gauss-Newton cost Hessians (OCS2's SLQ/iLQR family).
struct SolverParams {
  int max_line_search_steps = 10;         // step lengths tried per iteration (1, shrink, shrink^2...); then kNoDescent
  double line_search_shrink = 0.5;        // step length factor per line-search step (0.05..0.95)
  double armijo = 1e-4;                   // accepted when the decrease >= armijo * expected
  double regularization_init = 1e-6;      // Levenberg-Marquardt rho on Q_uu's diagonal, at start and after a reset
  double regularization_min = 1e-9;       // rho never shrinks below this
  double regularization_max = 1e6;        // a backward pass still failing at this rho: kNumericalFailure
  double regularization_factor = 10.0;    // rho grows by it on failure, shrinks by it on an accepted step (> 1)
  double convergence_rel_tol = 1e-7;      // relative cost change for kConverged
  double convergence_abs_tol = 1e-10;     // expected decrease for kConverged
  template <class V>
  void VisitFields(V& v) {
    v("max_line_search_steps", max_line_search_steps);
    v("line_search_shrink", line_search_shrink);
    v("armijo", armijo);
    v("regularization_init", regularization_init);
    v("regularization_min", regularization_min);
    v("regularization_max", regularization_max);
    v("regularization_factor", regularization_factor);
    v("convergence_rel_tol", convergence_rel_tol);
    v("convergence_abs_tol", convergence_abs_tol);
  }
  void Validate() const;
};

struct MpcParams {
  double horizon_s = 1.0;           // prediction horizon T (s); paper: 1 s
  double dt_s = 0.05;               // stage length (s); must divide the horizon (20 stages)
  int iterations_per_cycle = 1;     // iLQR iterations per MPC cycle (real-time iteration, as OCS2's SLQ)
  std::string integrator = "rk2";   // rk2 (midpoint unicycle) | euler
  // Arm part of x_j while following the base plan (rad, Kinova's convention):
  // Kinova's home posture with j1 facing forward, the simulator's start posture
  // (deg 103 163 43 265 257 288).
  JointVector default_joints_rad =
      (JointVector() << 103.0, 163.0, 43.0, 265.0, 257.0, 288.0).finished() * (3.14159265358979323846 / 180.0);
  // x_d of the default-posture term (rad): the marking posture, tool horizontal
  // and square to a wall 0.9 m in front of base_link, 1.0 m above the floor
  // (found by IK; docs/mpc_control.md).
  JointVector posture_joints_rad =
      (JointVector() << -10.2, 104.4, 83.4, 134.4, 143.4, 37.4).finished() * (3.14159265358979323846 / 180.0);
  CostTermsParams terms;
  LimitsParams limits;
  ReferenceParams reference;
  SolverParams solver;
  template <class V>
  void VisitFields(V& v) {
    v("horizon_s", horizon_s);
    v("dt_s", dt_s);
    v("iterations_per_cycle", iterations_per_cycle);
    v("integrator", integrator);
    v("default_joints_rad", default_joints_rad);
    v("posture_joints_rad", posture_joints_rad);
    v("terms", terms);
    v("limits", limits);
    v("reference", reference);
    v("solver", solver);
  }
  void Validate() const;
  int NumStages() const;   // round(horizon_s / dt_s)
};

// Reads an `mpc:` mapping (the contents, not the key); throws common::ConfigError.
MpcParams LoadMpcParams(const YAML::Node& node, const common::ConfigContext& ctx);
// Reads the `mpc:` key of a YAML file.
MpcParams LoadMpcParamsFile(const std::string& path);
// The shipped default configuration (stack/mpc/config/mpc.yaml).
std::string DefaultMpcConfigPath();

}  // namespace waco::mpc
