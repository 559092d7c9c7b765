#include "mission_results.hpp"

#include <algorithm>
#include <cmath>

#include "waco/common/stats.hpp"
#include "waco/runner/task_results.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

json StatsJson(const std::vector<double>& v) {
  const common::Summary s = common::Summarize(v);
  return {{"median", s.median}, {"p99", s.p99}, {"max", s.max}, {"mean", s.mean}, {"count", s.count}};
}

bool IsArmBody(const std::string& body) {
  return body.rfind("arm_link_", 0) == 0 || body.rfind("lds_", 0) == 0 || body.rfind("marker", 0) == 0 ||
         body == "flange" || body == "tool_body" || body == "ee";
}

// One task_status entry.
json TaskJson(const manager::ManagedTask& t, const MissionTrace& trace, std::size_t i) {
  json tj = {{"id", t.id},
             {"type", manager::ToString(t.type)},
             {"status", task_interface::ToString(t.status)},
             {"reason", t.reason},
             {"location", t.location},
             {"group", t.group},
             {"t_start_s", t.t_start_s},
             {"t_end_s", t.t_end_s}};
  if (!trace.truth_at_end(i).is_null()) tj["truth_at_end"] = trace.truth_at_end(i);
  if (t.reach_error_m >= 0) {
    tj["estimated_reach_error_m"] = t.reach_error_m;
    tj["estimated_reach_error_deg"] = t.reach_error_rad * 180 / M_PI;
  }
  if (t.hal_result && trace.hal_truth(i))
    tj["hal"] = HalJson(*t.hal_result, t.hal_result->T_building_base.p - t.hal_result->correction_m, *trace.hal_truth(i));
  return tj;
}

// Dots no mark owns (a second touch while retracting, a touch while driving).
json StrayDots(const std::vector<sim::DotEvent>& dots, const std::vector<manager::ManagedTask>& tasks) {
  json stray = json::array();
  for (const auto& d : dots) {
    bool owned = false;
    for (const auto& t : tasks)
      for (const auto& m : t.marks) owned = owned || InMarkWindow(d, m);
    if (!owned) stray.push_back({{"t_s", d.t_s}, {"xyz_m", Vec(d.p_building_m)}, {"component", d.component}});
  }
  return stray;
}

}  // namespace

TaskTally WriteTaskResults(const Scenario& s, const manager::Manager& mgr, const TruthView& sim,
                           const MissionTrace& trace, const json& rejected, json& r) {
  TaskTally tally;
  json task_list = json::array(), dots_json = json::array();
  const auto& dots = sim.dots();
  for (std::size_t i = 0; i < mgr.tasks().size(); ++i) {
    const auto& t = mgr.tasks()[i];
    if (t.type == manager::TaskType::kNavigate) {
      ++tally.goals;
      tally.goals_reached += t.status == manager::TaskStatus::kDone;
    }
    if (t.type == manager::TaskType::kReach && trace.truth_at_end(i).contains("ee_error_m"))
      tally.last_reach = trace.truth_at_end(i);
    if (t.status == manager::TaskStatus::kFailed) ++tally.failed;
    const json meta = {{"task", t.id}, {"location", t.location}, {"group", t.group}};
    for (const auto& m : t.marks) dots_json.push_back(MarkResult(m, DotOfMark(dots, m), t.geometry, meta));
    task_list.push_back(TaskJson(t, trace, i));
  }
  r["stray_dots"] = StrayDots(dots, mgr.tasks());
  r["task_status"] = task_list;
  r["tasks_rejected"] = rejected;
  r["tasks"] = dots_json;
  tally.dots_missing = SummarizeTasks(dots_json, s.site, r);
  return tally;
}

void WriteMotionResults(const manager::Manager& mgr, const TruthView& sim, const MissionTrace& trace,
                        const GroundTruthRecorder& gt, const MotionMetrics& motion, const TaskTally& tally, json& r) {
  // The simulator's probe (when enabled) measures every body; the ray probe the base.
  double min_clear = trace.base_clearance_m(), arm_min_clear = 1e9;
  for (const auto& [body, d] : sim.min_clearance_m()) {
    double& m = IsArmBody(body) ? arm_min_clear : min_clear;
    m = std::min(m, d);
  }
  const auto& st = mgr.stats();
  r["navigation"] = {{"goals", tally.goals},
                     {"goals_reached", tally.goals_reached},
                     {"collisions", sim.contacts().size()},
                     {"min_clearance_m", min_clear},
                     {"min_clearance_source", "base: rays at 0.12/0.35/0.6 m every 0.25 s against the as-built world"},
                     {"base_min_clearance_at", trace.base_clearance_at()},
                     {"replans", st.replans},
                     {"planning_time_ms", StatsJson(st.planning_ms)},
                     {"map_updates", st.map_updates},
                     {"map_update_ms", StatsJson(st.map_update_ms)},
                     {"distance_travelled_m", gt.distance_travelled_m()}};
  json mpc = {{"solve_time_ms", StatsJson(mgr.motion().solve_ms())},
              {"solve_cpu_time_ms", StatsJson(mgr.motion().solve_cpu_ms())},
              {"controller_step_us", StatsJson(mgr.motion().controller_us())},
              {"tracking_error_max_rad", mgr.tracking_error_max_rad()},
              {"torque_error_max_Nm", mgr.torque_error_max_Nm()},
              {"motion", motion.Summary()}};
  if (!tally.last_reach.is_null()) {
    mpc["final_ee_error_m"] = tally.last_reach["ee_error_m"];
    mpc["final_ee_error_deg"] = tally.last_reach["ee_error_deg"];
  }
  r["mpc"] = mpc;
  r["limits"] = motion.LimitsSummary();
  json events = json::array();
  for (const auto& e : mgr.events()) events.push_back({{"t_s", e.t_s}, {"what", e.what}});
  r["events"] = events;
  json contacts = json::array();
  for (const auto& k : sim.contacts())
    contacts.push_back(
        {{"t_s", k.t_s}, {"robot_link", k.robot_link}, {"world_geom", k.world_geom}, {"penetration_m", k.penetration_m}});
  r["contacts"] = contacts;
  r["sim_time_s"] = sim.Now();
  r["mujoco_warnings"] = sim.mujoco_warnings();
  r["manager_mode"] = manager::ToString(mgr.mode());
}

std::string MissionStatus(const std::string& run_status, const TruthView& sim, const manager::Manager& mgr,
                          const TaskTally& tally, const json& rejected) {
  if (run_status != "ok") return run_status;
  if (!sim.contacts().empty()) return "collision";
  if (!mgr.Done()) return "incomplete";
  if (tally.failed > 0 || !rejected.empty()) return "tasks_failed";
  if (tally.dots_missing > 0) return "dots_missing";
  return "ok";
}

}  // namespace waco::runner
