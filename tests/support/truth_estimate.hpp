#pragma once
// Ground truth as the stack's base estimate (stack.localization: truth, and the
// motion-stack tests): the simulator's pose and velocities with a negligible
// covariance, in the form manager::EstimateSource takes.

#include <functional>
#include <optional>

#include "waco/estimation/estimator_node.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::test {

// `sim` must outlive the returned function; call it from the thread that steps `sim`.
std::function<std::optional<estimation::BaseEstimate>(double t_s)> GroundTruthEstimate(const sim::SimRobot& sim);

}  // namespace waco::test
