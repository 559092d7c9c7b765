#include "support/truth_estimate.hpp"

namespace waco::test {

std::function<std::optional<estimation::BaseEstimate>(double t_s)> GroundTruthEstimate(const sim::SimRobot& sim) {
  const sim::SimRobot* sp = &sim;
  return [sp](double t) -> std::optional<estimation::BaseEstimate> {
    const sim::GroundTruth g = sp->Truth();
    estimation::BaseEstimate e;
    e.t_s = t;
    e.T_building_base = common::FromIsometry(g.T_building_base);
    e.v_building_mps = g.v_building_base_mps;
    e.omega_base_radps = g.T_building_base.linear().transpose() * g.omega_building_base_radps;
    e.covariance = estimation::Mat6::Identity() * 1e-8;
    return e;
  };
}

}  // namespace waco::test
