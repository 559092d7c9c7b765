#pragma once
// Mission runs: the stack's Manager does the scenario's work in one continuous
// simulation: navigation goals (given or drawn at random), building tasks
// (reach a tool pose, mark a pattern), the paper's experiment loop (random
// start, approach, one dot, leave, next location), with scripted operator
// commands. The estimator (or, for motion tests, ground truth) feeds the
// manager; the runner measures against ground truth what the stack cannot see:
// where the dots landed, the true end-effector error of a reach, contacts and
// the robot's clearance to the as-built world, limit violations, and whether
// base and arm moved at the same time.

#include <nlohmann/json.hpp>

#include "waco/runner/run.hpp"
#include "waco/runner/scenario.hpp"

namespace waco::runner {

// Runs the mission; fills `results` and returns the overall status ("ok" when
// every task is done and nothing touched the world).
std::string RunMission(const Scenario& scenario, const RunOptions& options, nlohmann::json& results);

// Free base poses for navigation goals: `count` poses in the site, each at least
// min_distance_m from the previous one, with min_clearance_m of free floor
// around it in the as-built world (horizontal rays at three heights).
std::vector<NavigationGoal> DrawRandomGoals(const sim::AsBuiltWorld& world, const RandomGoals& spec,
                                            const sim::StartPose& start, std::uint64_t seed);

}  // namespace waco::runner
