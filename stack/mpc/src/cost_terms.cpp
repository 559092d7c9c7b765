#include "waco/mpc/cost_terms.hpp"

#include <ceres/jet.h>

#include <cmath>
#include <stdexcept>

namespace waco::mpc {

namespace {

// x - ref with the yaw and continuous joints wrapped to (-pi, pi].
void WrappedDifference(const WholeBodyModel& model, const StateVector& x, const StateVector& ref, ResidualVector& r) {
  r.resize(kNx);
  r = x - ref;
  r[kItheta] = common::WrapAngle(r[kItheta]);
  for (int j = 0; j < kNq; ++j)
    if (model.continuous(j)) r[kIq + j] = common::WrapAngle(r[kIq + j]);
}

}  // namespace

ResidualCostTerm::ResidualCostTerm(std::string name, const Eigen::VectorXd& weights)
    : CostTerm(std::move(name)), w_(weights) {
  if (w_.size() < 1 || w_.size() > kMaxResidual)
    throw std::invalid_argument(this->name() + ": residual dimension " + std::to_string(w_.size()) +
                                " outside [1, " + std::to_string(kMaxResidual) + "]");
  for (int i = 0; i < w_.size(); ++i)
    if (!(w_[i] >= 0.0) || !std::isfinite(w_[i]))
      throw std::invalid_argument(this->name() + ": weight " + std::to_string(i) + " = " + std::to_string(w_[i]) +
                                  ": must be finite and >= 0");
}

double ResidualCostTerm::Evaluate(const StageReference& ref, const StateVector& x, const InputVector& u, double scale,
                                  CostQuadratic* quad) const {
  const double m = Multiplier(ref) * scale;
  if (m == 0.0) return 0.0;
  const int n = dim();
  ResidualVector r(n);
  if (quad == nullptr) {
    Residual(ref, x, u, r, nullptr, nullptr);
    return m * r.dot(w_.cwiseProduct(r));
  }
  ResidualJacobianX Jx(n, kNx);
  ResidualJacobianU Ju(n, kNu);
  Residual(ref, x, u, r, depends_on_x_ ? &Jx : nullptr, depends_on_u_ ? &Ju : nullptr);
  const ResidualVector wr = w_.cwiseProduct(r);
  const double two_m = 2.0 * m;
  if (depends_on_x_) {
    const ResidualJacobianX WJx = w_.asDiagonal() * Jx;
    quad->lx.noalias() += two_m * Jx.transpose() * wr;
    quad->lxx.noalias() += two_m * Jx.transpose() * WJx;
    if (depends_on_u_) quad->lux.noalias() += two_m * Ju.transpose() * WJx;
  }
  if (depends_on_u_) {
    quad->lu.noalias() += two_m * Ju.transpose() * wr;
    quad->luu.noalias() += two_m * Ju.transpose() * (w_.asDiagonal() * Ju);
  }
  return m * r.dot(wr);
}

BaseTrackingTerm::BaseTrackingTerm(const WholeBodyModel& model, const Eigen::VectorXd& weights, std::string name)
    : ResidualCostTerm(std::move(name), weights), model_(model) {
  if (weights.size() != kNx) throw std::invalid_argument("base_tracking: needs 9 weights");
  depends_on_u_ = false;
}

void BaseTrackingTerm::Residual(const StageReference& ref, const StateVector& x, const InputVector&, ResidualVector& r,
                                ResidualJacobianX* Jx, ResidualJacobianU* Ju) const {
  WrappedDifference(model_, x, ref.x_j, r);
  if (Jx) *Jx = StateMatrix::Identity();
  if (Ju) Ju->setZero(kNx, kNu);
}

DefaultPostureTerm::DefaultPostureTerm(const WholeBodyModel& model, const Eigen::VectorXd& weights)
    : ResidualCostTerm("default_posture", weights), model_(model) {
  if (weights.size() != kNx) throw std::invalid_argument("default_posture: needs 9 weights");
  depends_on_u_ = false;
}

void DefaultPostureTerm::Residual(const StageReference& ref, const StateVector& x, const InputVector&,
                                  ResidualVector& r, ResidualJacobianX* Jx, ResidualJacobianU* Ju) const {
  WrappedDifference(model_, x, ref.x_d, r);
  if (Jx) *Jx = StateMatrix::Identity();
  if (Ju) Ju->setZero(kNx, kNu);
}

EeTrackingTerm::EeTrackingTerm(std::string name, const WholeBodyModel& model, const Eigen::VectorXd& weights)
    : ResidualCostTerm(std::move(name), weights), model_(model) {
  if (weights.size() != 6) throw std::invalid_argument(this->name() + ": needs 6 weights");
  depends_on_u_ = false;
}

void EeTrackingTerm::Residual(const StageReference& ref, const StateVector& x, const InputVector&, ResidualVector& r,
                              ResidualJacobianX* Jx, ResidualJacobianU* Ju) const {
  r.resize(6);
  if (Ju) Ju->setZero(6, kNu);
  if (Jx == nullptr) {
    EePoseResidual<double>(model_, x.data(), ref.ee, ref.T_planar_base, r.data());
    return;
  }
  using Jet = ceres::Jet<double, kNx>;
  Jet xj[kNx];
  for (int i = 0; i < kNx; ++i) xj[i] = Jet(x[i], i);
  Jet rj[6];
  EePoseResidual<Jet>(model_, xj, ref.ee, ref.T_planar_base, rj);
  Jx->resize(6, kNx);
  for (int i = 0; i < 6; ++i) {
    r[i] = rj[i].a;
    Jx->row(i) = rj[i].v.transpose();
  }
}

InputTerm::InputTerm(const Eigen::VectorXd& weights) : ResidualCostTerm("input", weights) {
  if (weights.size() != kNu) throw std::invalid_argument("input: needs 8 weights");
  depends_on_x_ = false;
}

void InputTerm::Residual(const StageReference&, const StateVector&, const InputVector& u, ResidualVector& r,
                         ResidualJacobianX* Jx, ResidualJacobianU* Ju) const {
  r = u;
  if (Jx) Jx->setZero(kNu, kNx);
  if (Ju) *Ju = InputHessian::Identity();
}

namespace {
// The barrier above delta and its derivatives; with a huge activation the
// linear part vanishes and -mu ln(h) (up to a constant) remains.
bool Plain(double a) { return a >= 1e6; }
}  // namespace

double RelaxedBarrier::Value(double h) const {
  const double a = activation;
  auto upper = [&](double x) { return Plain(a) ? -mu * std::log(x) : mu * (-std::log(x / a) + x / a - 1.0); };
  if (!Plain(a) && h >= a) return 0.0;
  if (h >= delta) return upper(h);
  const double d = h - delta;
  return upper(delta) + First(delta) * d + 0.5 * Second(delta) * d * d;
}

double RelaxedBarrier::First(double h) const {
  const double a = activation;
  const double lin = Plain(a) ? 0.0 : mu / a;
  if (!Plain(a) && h >= a) return 0.0;
  if (h >= delta) return -mu / h + lin;
  return -mu / delta + lin + (mu / (delta * delta)) * (h - delta);
}

double RelaxedBarrier::Second(double h) const {
  if (!Plain(activation) && h >= activation) return 0.0;
  if (h >= delta) return mu / (h * h);
  return mu / (delta * delta);
}

BoxBarrierTerm::BoxBarrierTerm(std::string name, const RelaxedBarrier& barrier, std::vector<Box> boxes)
    : CostTerm(std::move(name)), barrier_(barrier), boxes_(std::move(boxes)) {
  for (const Box& b : boxes_) {
    if (!(b.hi > b.lo) || !std::isfinite(b.lo) || !std::isfinite(b.hi))
      throw std::invalid_argument(this->name() + ": box on index " + std::to_string(b.index) +
                                  " needs finite lo < hi");
    if (b.index < 0 || b.index >= (b.on_state ? kNx : kNu))
      throw std::invalid_argument(this->name() + ": index " + std::to_string(b.index) + " out of range");
  }
}

double BoxBarrierTerm::Evaluate(const StageReference&, const StateVector& x, const InputVector& u, double scale,
                                CostQuadratic* quad) const {
  double cost = 0.0;
  for (const Box& b : boxes_) {
    const double z = b.on_state ? x[b.index] : u[b.index];
    const double w = 0.5 * (b.hi - b.lo);
    const double hlo = (z - b.lo) / w, hhi = (b.hi - z) / w;
    cost += barrier_.Value(hlo) + barrier_.Value(hhi);
    if (quad) {
      const double g = scale * (barrier_.First(hlo) - barrier_.First(hhi)) / w;
      const double H = scale * (barrier_.Second(hlo) + barrier_.Second(hhi)) / (w * w);
      if (b.on_state) {
        quad->lx[b.index] += g;
        quad->lxx(b.index, b.index) += H;
      } else {
        quad->lu[b.index] += g;
        quad->luu(b.index, b.index) += H;
      }
    }
  }
  return scale * cost;
}

}  // namespace waco::mpc
