#pragma once
// Station runs: the scenario's `stations` as sub-runs, each a fresh simulation
// with the base parked in front of a reference point of the site, doing its jobs
// (HAL, calibration, marking) with the stack's StationExecutor. Results: every
// dot commanded against where it landed on the as-built surface (ground truth),
// HAL and calibration figures, and summaries per location (mean absolute and
// mean pairwise relative error, as the paper reports them).

#include <nlohmann/json.hpp>

#include "waco/fine_localization/hal_poses.hpp"
#include "waco/runner/run.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/task_results.hpp"

namespace waco::runner {

// Runs every station; fills `results` (stations, tasks, summary) and returns the
// overall status ("ok" when every station finished its jobs).
std::string RunStations(const Scenario& scenario, const RunOptions& options, nlohmann::json& results);

}  // namespace waco::runner
