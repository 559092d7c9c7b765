#pragma once
// Mission assembly (private to the runner): the scenario's work as the manager's
// task list, in run order: navigation goals (given, then drawn at random),
// building tasks, then the experiment loop's tasks.

#include <nlohmann/json.hpp>

#include "waco/manager/manager.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/task_journal.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/task_interface/tasks.hpp"

namespace waco::runner {

// Free floor around (x, y) in the as-built world: the shortest of horizontal
// rays at three heights in 24 directions (m); 0 outside the building.
double FloorClearance(const sim::AsBuiltWorld& world, double x_m, double y_m);

// Adds every task of the scenario to `manager`, but those that `resume` (a
// resumed run's journal, or null) lists as ended. A building task the task
// interface refuses is not added; the result lists those as {id, reason}.
// Throws std::runtime_error when no free pose is found for a random goal or an
// experiment run's random start.
nlohmann::json AssembleMission(const Scenario& scenario, const sim::AsBuiltWorld& world,
                               const task_interface::TaskInterface& tasks, manager::Manager& manager,
                               const Resume* resume);

}  // namespace waco::runner
