#pragma once
// The named cost terms of the whole-body MPC, each a small class (paper Sec. III-D.2):
//
//   J = sum_k dt [ (1 - alpha) C_j + alpha C_ee + u' R u + barriers ] + alpha Phi_ee
//
//   "base_tracking"    C_j       r = x - x_j                          W = Q_j     x (1 - alpha)
//   "ee_tracking"      C_ee (1)  r = xi(x) [-] x_ee                   W = Q_ee    x alpha
//   "default_posture"  C_ee (2)  r = x - x_d                          W = Q_d     x alpha
//   "input"            u'Ru      r = u                                W = R
//   "ee_terminal"      Phi_ee    r = xi(x_N) [-] x_ee(T)              W = Q_ee,T  x alpha(T)
//   "base_terminal"    optional, off by default (not in the paper): C_j at x_N x (1 - alpha(T))
//   "joint_position_limits", "input_limits": relaxed log barriers (not in the paper's
//                      J; they enforce the limits the paper's OCS2 set-up has)
//
// Residual terms contribute m r' W r (W diagonal, m the alpha multiplier), with the
// exact gradient 2 m J' W r and the Gauss-Newton Hessian 2 m J' W J.
//
// Pose difference [-]: position difference in the building frame, then the vector
// part of the quaternion q_err = q_ref^-1 * q (the rotation from the reference to
// the actual end-effector orientation, in the reference's frame), sign-fixed to
// w >= 0, so |r_rot| = sin(angle / 2): zero only at the reference, monotonic in
// the angle up to 180 deg. It is computed from R_err = R_ref' R without extracting
// a quaternion: eps = vee(R_err - R_err') / (4 w), w = sqrt(1 + tr R_err) / 2.
// Angle differences of the base yaw and of continuous joints are wrapped to (-pi, pi].
//
// Barriers: for a box lo <= z <= hi with half-width w = (hi - lo) / 2, the pair
// B(h_lo) + B(h_hi), h_lo = (z - lo) / w, h_hi = (hi - z) / w, where B is OCS2's
// relaxed log barrier (-mu ln h for h >= delta, its quadratic extension below).
// Normalized this way the pair is zero at the centre of the box and positive
// elsewhere, so that every term of J is non-negative (the solver comparison
// reports cost ratios).

#include <memory>
#include <string>
#include <vector>

#include "waco/mpc/model.hpp"
#include "waco/mpc/reference.hpp"

namespace waco::mpc {

inline constexpr int kMaxResidual = 9;
using ResidualVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxResidual, 1>;
using ResidualJacobianX = Eigen::Matrix<double, Eigen::Dynamic, kNx, 0, kMaxResidual, kNx>;
using ResidualJacobianU = Eigen::Matrix<double, Eigen::Dynamic, kNu, 0, kMaxResidual, kNu>;

class CostTerm {
 public:
  explicit CostTerm(std::string name) : name_(std::move(name)) {}
  virtual ~CostTerm() = default;
  CostTerm(const CostTerm&) = delete;
  CostTerm& operator=(const CostTerm&) = delete;
  const std::string& name() const { return name_; }
  // The term's value at (x, u) for the node `ref`, times `scale`; when `quad` is
  // non-null, adds scale times its gradient and (Gauss-Newton) Hessian.
  virtual double Evaluate(const StageReference& ref, const StateVector& x, const InputVector& u, double scale,
                          CostQuadratic* quad) const = 0;

 private:
  std::string name_;
};

// m(ref) r(x, u)' diag(w) r(x, u).
class ResidualCostTerm : public CostTerm {
 public:
  ResidualCostTerm(std::string name, const Eigen::VectorXd& weights);
  int dim() const { return static_cast<int>(w_.size()); }
  const Eigen::VectorXd& weights() const { return w_; }
  virtual double Multiplier(const StageReference& ref) const = 0;
  // Residual and, when non-null, its Jacobians (structural zeros included).
  virtual void Residual(const StageReference& ref, const StateVector& x, const InputVector& u, ResidualVector& r,
                        ResidualJacobianX* Jx, ResidualJacobianU* Ju) const = 0;
  double Evaluate(const StageReference& ref, const StateVector& x, const InputVector& u, double scale,
                  CostQuadratic* quad) const override;

 protected:
  // Which Jacobians are structurally non-zero (skipped in the accumulation).
  bool depends_on_x_ = true;
  bool depends_on_u_ = true;

 private:
  Eigen::VectorXd w_;
};

// End-effector pose residual xi(x) [-] ref (6), templated for ceres::Jet.
template <class T>
void EePoseResidual(const WholeBodyModel& model, const T* x, const Pose& ref, const common::Rigidd& T_planar_base,
                    T* r);

class BaseTrackingTerm final : public ResidualCostTerm {
 public:
  // "base_tracking" on the stages; "base_terminal" (optional, not in the paper) at the end.
  BaseTrackingTerm(const WholeBodyModel& model, const Eigen::VectorXd& weights, std::string name = "base_tracking");
  double Multiplier(const StageReference& ref) const override { return 1.0 - ref.alpha; }
  void Residual(const StageReference& ref, const StateVector& x, const InputVector& u, ResidualVector& r,
                ResidualJacobianX* Jx, ResidualJacobianU* Ju) const override;

 private:
  const WholeBodyModel& model_;
};

class DefaultPostureTerm final : public ResidualCostTerm {
 public:
  DefaultPostureTerm(const WholeBodyModel& model, const Eigen::VectorXd& weights);
  double Multiplier(const StageReference& ref) const override { return ref.alpha; }
  void Residual(const StageReference& ref, const StateVector& x, const InputVector& u, ResidualVector& r,
                ResidualJacobianX* Jx, ResidualJacobianU* Ju) const override;

 private:
  const WholeBodyModel& model_;
};

// Stage ("ee_tracking") or terminal ("ee_terminal") end-effector pose cost.
class EeTrackingTerm final : public ResidualCostTerm {
 public:
  EeTrackingTerm(std::string name, const WholeBodyModel& model, const Eigen::VectorXd& weights);
  double Multiplier(const StageReference& ref) const override { return ref.alpha; }
  void Residual(const StageReference& ref, const StateVector& x, const InputVector& u, ResidualVector& r,
                ResidualJacobianX* Jx, ResidualJacobianU* Ju) const override;

 private:
  const WholeBodyModel& model_;
};

class InputTerm final : public ResidualCostTerm {
 public:
  explicit InputTerm(const Eigen::VectorXd& weights);
  double Multiplier(const StageReference&) const override { return 1.0; }
  void Residual(const StageReference& ref, const StateVector& x, const InputVector& u, ResidualVector& r,
                ResidualJacobianX* Jx, ResidualJacobianU* Ju) const override;
};

// OCS2's relaxed log barrier, made local: B(h) = mu (-ln(h / a) + h / a - 1)
// for delta <= h < a (zero with zero slope at the activation distance a), its
// quadratic extension below delta (C2), and 0 for h >= a. a >= 1e6 gives
// OCS2's plain barrier (-mu ln h everywhere) back, which biases the rest
// posture (docs/mpc_control.md). h is in half box widths.
struct RelaxedBarrier {
  double mu = 0.01;          // weight (LimitsParams::barrier_mu)
  double delta = 1e-3;       // start of the quadratic extension (half widths)
  double activation = 0.3;   // a: zero at and beyond this (half widths)
  double Value(double h) const;
  double First(double h) const;    // dB/dh
  double Second(double h) const;   // d2B/dh2
};

// Sum of box barriers on chosen state and input coordinates.
class BoxBarrierTerm final : public CostTerm {
 public:
  struct Box {
    bool on_state = true;   // else on the input
    int index = 0;
    double lo = 0.0, hi = 0.0;
  };
  BoxBarrierTerm(std::string name, const RelaxedBarrier& barrier, std::vector<Box> boxes);
  double Evaluate(const StageReference& ref, const StateVector& x, const InputVector& u, double scale,
                  CostQuadratic* quad) const override;
  const std::vector<Box>& boxes() const { return boxes_; }

 private:
  RelaxedBarrier barrier_;
  std::vector<Box> boxes_;
};

// ------------------------------------------------------------------ templates

template <class T>
void EePoseResidual(const WholeBodyModel& model, const T* x, const Pose& ref, const common::Rigidd& T_planar_base,
                    T* r) {
  using std::sqrt;
  const common::Rigid<T> X = model.EePose<T>(x, T_planar_base);
  for (int i = 0; i < 3; ++i) r[i] = X.p[i] - T(ref.p[i]);
  const common::Mat3<T> Re = ref.q.toRotationMatrix().transpose().cast<T>() * X.R;
  T w2 = T(1) + Re(0, 0) + Re(1, 1) + Re(2, 2);
  if (w2 < T(1e-12)) w2 = T(1e-12);   // 180 deg away: the direction is undefined
  const T inv4w = T(0.5) / sqrt(w2);   // 1 / (4 w), w = sqrt(w2) / 2
  r[3] = (Re(2, 1) - Re(1, 2)) * inv4w;
  r[4] = (Re(0, 2) - Re(2, 0)) * inv4w;
  r[5] = (Re(1, 0) - Re(0, 1)) * inv4w;
}

}  // namespace waco::mpc
