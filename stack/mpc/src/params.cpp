#include "waco/mpc/params.hpp"

#include "waco/common/data_path.hpp"
#include <cmath>
#include <stdexcept>

namespace waco::mpc {

namespace {

template <class Vec>
void RequireWeights(const Vec& w, const std::string& field) {
  for (int i = 0; i < w.size(); ++i)
    if (!(w[i] >= 0.0) || !std::isfinite(w[i]))
      throw std::invalid_argument(field + "[" + std::to_string(i) + "] = " + std::to_string(w[i]) + ": must be >= 0");
}

template <class P>
void ValidateTerm(const P& p) {
  common::RequireNonNegative(p.weight, "weight");
  RequireWeights(p.weights, "weights");
}

}  // namespace

void BaseTrackingTermParams::Validate() const { ValidateTerm(*this); }
void EeTrackingTermParams::Validate() const { ValidateTerm(*this); }
void DefaultPostureTermParams::Validate() const { ValidateTerm(*this); }
void InputTermParams::Validate() const {
  ValidateTerm(*this);
  // u'Ru must keep Q_uu positive definite.
  if (enabled && !(weight > 0.0)) throw std::invalid_argument("weight = " + std::to_string(weight) + ": must be > 0");
  for (int i = 0; i < weights.size(); ++i)
    if (enabled && !(weights[i] > 0.0))
      throw std::invalid_argument("weights[" + std::to_string(i) + "] = " + std::to_string(weights[i]) +
                                  ": must be > 0 (R positive definite)");
}
void EeTerminalTermParams::Validate() const { ValidateTerm(*this); }
void BaseTerminalTermParams::Validate() const { ValidateTerm(*this); }

void LimitsParams::Validate() const {
  common::RequirePositive(barrier_mu, "barrier_mu");
  common::RequireInRange(barrier_delta, 1e-9, 0.5, "barrier_delta");
  if (!(barrier_activation > 2.0 * barrier_delta))
    throw std::invalid_argument("barrier_activation must exceed twice barrier_delta");
  common::RequirePositive(base_speed_max_mps, "base_speed_max_mps");
  common::RequirePositive(base_yaw_rate_max_radps, "base_yaw_rate_max_radps");
  common::RequireInRange(joint_velocity_scale, 1e-3, 1.0, "joint_velocity_scale");
  common::RequireInRange(joint_position_margin_rad, 0.0, 0.5, "joint_position_margin_rad");
}

void ReferenceParams::Validate() const {
  common::RequirePositive(nominal_speed_mps, "nominal_speed_mps");
  common::RequirePositive(nominal_rate_radps, "nominal_rate_radps");
}

void SolverParams::Validate() const {
  if (max_line_search_steps < 1)
    throw std::invalid_argument("max_line_search_steps = " + std::to_string(max_line_search_steps) + ": must be >= 1");
  common::RequireInRange(line_search_shrink, 0.05, 0.95, "line_search_shrink");
  common::RequireInRange(armijo, 0.0, 0.5, "armijo");
  common::RequirePositive(regularization_init, "regularization_init");
  common::RequirePositive(regularization_min, "regularization_min");
  common::RequirePositive(regularization_max, "regularization_max");
  if (!(regularization_min <= regularization_init && regularization_init <= regularization_max))
    throw std::invalid_argument("regularization_init = " + std::to_string(regularization_init) +
                                ": must lie in [regularization_min, regularization_max]");
  if (!(regularization_factor > 1.0))
    throw std::invalid_argument("regularization_factor = " + std::to_string(regularization_factor) + ": must be > 1");
  common::RequireNonNegative(convergence_rel_tol, "convergence_rel_tol");
  common::RequireNonNegative(convergence_abs_tol, "convergence_abs_tol");
}

void MpcParams::Validate() const {
  common::RequirePositive(horizon_s, "horizon_s");
  common::RequirePositive(dt_s, "dt_s");
  if (dt_s > horizon_s)
    throw std::invalid_argument("dt_s = " + std::to_string(dt_s) + ": must not exceed horizon_s = " +
                                std::to_string(horizon_s));
  const double n = horizon_s / dt_s;
  if (std::abs(n - std::round(n)) > 1e-6)
    throw std::invalid_argument("dt_s = " + std::to_string(dt_s) + ": must divide horizon_s = " +
                                std::to_string(horizon_s));
  if (std::round(n) > 1000) throw std::invalid_argument("dt_s = " + std::to_string(dt_s) + ": more than 1000 stages");
  if (iterations_per_cycle < 1)
    throw std::invalid_argument("iterations_per_cycle = " + std::to_string(iterations_per_cycle) + ": must be >= 1");
  if (integrator != "rk2" && integrator != "euler")
    throw std::invalid_argument("integrator = '" + integrator + "': must be 'rk2' or 'euler'");
  for (int j = 0; j < default_joints_rad.size(); ++j) {
    if (!std::isfinite(default_joints_rad[j]))
      throw std::invalid_argument("default_joints_rad[" + std::to_string(j) + "]: must be finite");
    if (!std::isfinite(posture_joints_rad[j]))
      throw std::invalid_argument("posture_joints_rad[" + std::to_string(j) + "]: must be finite");
  }
  terms.base_tracking.Validate();
  terms.ee_tracking.Validate();
  terms.default_posture.Validate();
  terms.input.Validate();
  terms.ee_terminal.Validate();
  terms.base_terminal.Validate();
  limits.Validate();
  reference.Validate();
  solver.Validate();
}

int MpcParams::NumStages() const { return static_cast<int>(std::lround(horizon_s / dt_s)); }

MpcParams LoadMpcParams(const YAML::Node& node, const common::ConfigContext& ctx) {
  MpcParams p;
  common::LoadParams(node, ctx, p);
  return p;
}

MpcParams LoadMpcParamsFile(const std::string& path) {
  const common::YamlSection sec = common::LoadYamlSection(path, "mpc");
  return LoadMpcParams(sec.node, sec.ctx);
}

std::string DefaultMpcConfigPath() { return common::DataPath("stack/mpc/config/mpc.yaml"); }

}  // namespace waco::mpc
