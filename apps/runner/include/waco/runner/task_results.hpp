#pragma once
// Task results against ground truth, shared by station runs and mission runs:
// each commanded dot matched with the dot the simulated marker left on the
// as-built surface, its error split along the wall (lateral), vertical and along
// the normal; HAL figures; and the summaries the paper's Table I reports (mean
// absolute error and mean pairwise relative error per location).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "waco/fine_localization/hal.hpp"
#include "waco/fine_localization/hal_poses.hpp"
#include "waco/manager/station_executor.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/sim/site.hpp"

namespace waco::runner {

nlohmann::json Vec(const Eigen::Vector3d& v);

// The ground-truth dot of a mark: the first dot made while its job ran (from
// the pre-pose to the end of the press); nullptr if the marker never touched.
// A dot outside every mark's window (a second touch while retracting, a
// touch while driving) is a stray dot, never anyone's result.
const sim::DotEvent* DotOfMark(const std::vector<sim::DotEvent>& dots, const manager::MarkRecord& m);
bool InMarkWindow(const sim::DotEvent& dot, const manager::MarkRecord& m);

// One task entry: id, commanded_xyz_m, executed_xyz_m, abs_error_mm and its
// parts (or null with a failure). `meta` (station, location, group) is merged in.
nlohmann::json MarkResult(const manager::MarkRecord& m, const sim::DotEvent* dot,
                          const fine_localization::TaskGeometry& g, const nlohmann::json& meta);

// HAL figures, with the initial and final base position errors against truth.
nlohmann::json HalJson(const fine_localization::HalResult& h, const Eigen::Vector3d& p_initial_m,
                       const Eigen::Vector3d& p_truth_m);

// Writes summary (per group and location), summary_by_group (error against the
// lateral reference distance), dots_commanded and dots_placed into `results`,
// from `tasks` (entries of MarkResult). Returns the number of missing dots.
int SummarizeTasks(const nlohmann::json& tasks, const sim::Site& site, nlohmann::json& results);

// The task geometry of a site reference point: its point, outward normal, and
// the horizontal direction along the wall toward its lateral reference.
fine_localization::TaskGeometry ReferenceGeometry(const sim::Site& site, const std::string& name);

// Distance from a site reference point to its lateral reference wall's face (0
// when it has none or the location is not a reference point).
double LateralReferenceDistance(const sim::Site& site, const std::string& name);

}  // namespace waco::runner
