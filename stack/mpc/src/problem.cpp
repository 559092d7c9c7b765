#include "waco/mpc/problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace waco::mpc {

OptimalControlProblem::OptimalControlProblem(const WholeBodyModel& model, const Limits& limits)
    : model_(model), limits_(limits) {}

void OptimalControlProblem::AddStageTerm(std::unique_ptr<CostTerm> term) {
  for (const auto& t : stage_)
    if (t->name() == term->name()) throw std::invalid_argument("stage term '" + term->name() + "' added twice");
  stage_.push_back(std::move(term));
}

void OptimalControlProblem::AddTerminalTerm(std::unique_ptr<CostTerm> term) {
  for (const auto& t : terminal_)
    if (t->name() == term->name()) throw std::invalid_argument("terminal term '" + term->name() + "' added twice");
  terminal_.push_back(std::move(term));
}

double OptimalControlProblem::StageCost(const StageReference& ref, const StateVector& x, const InputVector& u,
                                        double dt, CostQuadratic* quad) const {
  if (quad) quad->SetZero();
  double c = 0.0;
  for (const auto& t : stage_) c += t->Evaluate(ref, x, u, dt, quad);
  if (quad) quad->c = c;
  return c;
}

double OptimalControlProblem::TerminalCost(const StageReference& ref, const StateVector& x, CostQuadratic* quad) const {
  if (quad) quad->SetZero();
  const InputVector u = InputVector::Zero();
  double c = 0.0;
  for (const auto& t : terminal_) c += t->Evaluate(ref, x, u, 1.0, quad);
  if (quad) quad->c = c;
  return c;
}

double OptimalControlProblem::TermValue(const std::string& name, const StageReference& ref, const StateVector& x,
                                        const InputVector& u, double dt, bool terminal) const {
  const auto& list = terminal ? terminal_ : stage_;
  for (const auto& t : list)
    if (t->name() == name) return t->Evaluate(ref, x, u, terminal ? 1.0 : dt, nullptr);
  return 0.0;
}

void OptimalControlProblem::InputBounds(const StateVector& x, double dt, InputVector& lo, InputVector& hi) const {
  lo = -limits_.u_max;
  hi = limits_.u_max;
  for (int j = 0; j < kNq; ++j) {
    const double q = x[kIq + j];
    const double ql = limits_.q_lower[j], qh = limits_.q_upper[j];
    const int i = kIdq + j;
    double l = lo[i], h = hi[i];
    if (std::isfinite(ql)) l = std::max(l, (ql - q) / dt);
    if (std::isfinite(qh)) h = std::min(h, (qh - q) / dt);
    if (l > h) {   // outside by more than one step at full speed: move back in as fast as allowed
      if (q < ql) l = h = hi[i];
      else l = h = lo[i];
    }
    lo[i] = l;
    hi[i] = h;
  }
}

InputVector OptimalControlProblem::Project(const StateVector& x, const InputVector& u, double dt) const {
  InputVector lo, hi;
  InputBounds(x, dt, lo, hi);
  return u.cwiseMax(lo).cwiseMin(hi);
}

const CostTerm* OptimalControlProblem::FindTerm(const std::string& name) const {
  for (const auto& t : stage_)
    if (t->name() == name) return t.get();
  for (const auto& t : terminal_)
    if (t->name() == name) return t.get();
  return nullptr;
}

std::vector<std::string> OptimalControlProblem::StageTermNames() const {
  std::vector<std::string> n;
  for (const auto& t : stage_) n.push_back(t->name());
  return n;
}

std::vector<std::string> OptimalControlProblem::TerminalTermNames() const {
  std::vector<std::string> n;
  for (const auto& t : terminal_) n.push_back(t->name());
  return n;
}

Limits MakeLimits(const WholeBodyModel& model, const LimitsParams& p) {
  Limits L;
  L.u_max[kIv] = p.base_speed_max_mps;
  L.u_max[kIomega] = p.base_yaw_rate_max_radps;
  for (int j = 0; j < kNq; ++j) {
    L.u_max[kIdq + j] = p.joint_velocity_scale * model.joint_velocity_limit()[j];
    if (std::isfinite(model.joint_lower()[j])) L.q_lower[j] = model.joint_lower()[j] + p.joint_position_margin_rad;
    if (std::isfinite(model.joint_upper()[j])) L.q_upper[j] = model.joint_upper()[j] - p.joint_position_margin_rad;
    if (!(L.q_lower[j] < L.q_upper[j]))
      throw std::invalid_argument("limits.joint_position_margin_rad = " + std::to_string(p.joint_position_margin_rad) +
                                  ": leaves no range for joint " + std::to_string(j + 1));
  }
  return L;
}

std::unique_ptr<OptimalControlProblem> BuildProblem(const WholeBodyModel& model, const MpcParams& params) {
  params.Validate();
  const Limits limits = MakeLimits(model, params.limits);
  auto problem = std::make_unique<OptimalControlProblem>(model, limits);
  const CostTermsParams& t = params.terms;
  auto weights = [](double w, const auto& v) { return Eigen::VectorXd(w * v); };
  if (t.base_tracking.enabled)
    problem->AddStageTerm(std::make_unique<BaseTrackingTerm>(model, weights(t.base_tracking.weight, t.base_tracking.weights)));
  if (t.ee_tracking.enabled)
    problem->AddStageTerm(
        std::make_unique<EeTrackingTerm>("ee_tracking", model, weights(t.ee_tracking.weight, t.ee_tracking.weights)));
  if (t.default_posture.enabled)
    problem->AddStageTerm(
        std::make_unique<DefaultPostureTerm>(model, weights(t.default_posture.weight, t.default_posture.weights)));
  if (t.input.enabled) problem->AddStageTerm(std::make_unique<InputTerm>(weights(t.input.weight, t.input.weights)));
  if (t.ee_terminal.enabled)
    problem->AddTerminalTerm(
        std::make_unique<EeTrackingTerm>("ee_terminal", model, weights(t.ee_terminal.weight, t.ee_terminal.weights)));
  if (t.base_terminal.enabled)
    problem->AddTerminalTerm(
        std::make_unique<BaseTrackingTerm>(model, weights(t.base_terminal.weight, t.base_terminal.weights), "base_terminal"));

  const RelaxedBarrier barrier{params.limits.barrier_mu, params.limits.barrier_delta, params.limits.barrier_activation};
  if (params.limits.joint_position_barrier) {
    std::vector<BoxBarrierTerm::Box> boxes;
    for (int j = 0; j < kNq; ++j)
      if (std::isfinite(limits.q_lower[j]) && std::isfinite(limits.q_upper[j]))
        boxes.push_back({true, kIq + j, limits.q_lower[j], limits.q_upper[j]});
    if (!boxes.empty()) {
      problem->AddStageTerm(std::make_unique<BoxBarrierTerm>("joint_position_limits", barrier, boxes));
      problem->AddTerminalTerm(std::make_unique<BoxBarrierTerm>("joint_position_limits", barrier, boxes));
    }
  }
  if (params.limits.input_barrier) {
    std::vector<BoxBarrierTerm::Box> boxes;
    for (int i = 0; i < kNu; ++i) boxes.push_back({false, i, -limits.u_max[i], limits.u_max[i]});
    problem->AddStageTerm(std::make_unique<BoxBarrierTerm>("input_limits", barrier, boxes));
  }
  return problem;
}

}  // namespace waco::mpc
