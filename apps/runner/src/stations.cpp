#include "waco/runner/stations.hpp"

#include "waco/runner/hil.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>

#include "waco/common/io.hpp"
#include "waco/render/offscreen.hpp"
#include "stack_recorder.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/task_results.hpp"
#include "waco/runner/world.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

Eigen::Vector3d AlongWall(const fine_localization::TaskGeometry& g) {
  return g.lateral_direction.normalized();
}

class ExecutorComponent final : public Component {
 public:
  explicit ExecutorComponent(manager::StationExecutor& e) : e_(e) {}
  void Tick(double t) override { e_.Tick(t); }

 private:
  manager::StationExecutor& e_;
};

// What the stations add up to, station after station.
struct StationsSoFar {
  json stations = json::array(), tasks = json::array();
  std::string overall = "ok";
  double sim_time_s = 0.0;
  std::vector<std::string> renders;
  std::optional<fine_localization::HeadCalibration> calibration;   // the latest good one
};

// The base parked base_distance_m in front of the station's point (and
// lateral_offset_m along the wall), facing the wall.
sim::StartPose StationStart(const Station& st, const fine_localization::TaskGeometry& g) {
  sim::StartPose start;
  const Eigen::Vector3d p = g.point_m + st.base_distance_m * g.wall_normal + st.lateral_offset_m * AlongWall(g);
  start.x_m = p.x();
  start.y_m = p.y();
  start.yaw_rad = std::atan2(-g.wall_normal.y(), -g.wall_normal.x());
  return start;
}

// A mark job's dots: a rows x cols grid centred on the point, spacing_m apart.
void QueueMarks(const Station& st, const StationJob& job, const fine_localization::TaskGeometry& jg,
                manager::StationExecutor& exec) {
  for (int r = 0; r < job.rows; ++r)
    for (int c = 0; c < job.cols; ++c) {
      manager::MarkJob mj;
      mj.geometry = jg;
      mj.geometry.point_m = jg.point_m + (c - 0.5 * (job.cols - 1)) * job.spacing_m * AlongWall(jg) +
                            (0.5 * (job.rows - 1) - r) * job.spacing_m * Eigen::Vector3d::UnitZ();
      mj.id = st.name + "/" + job.location + "/" + std::to_string(r) + std::to_string(c);
      exec.QueueMark(mj);
    }
}

void QueueJobs(const Scenario& s, const Station& st, const fine_localization::TaskGeometry& g,
               manager::StationExecutor& exec) {
  for (const StationJob& job : st.jobs) {
    const fine_localization::TaskGeometry jg = job.location.empty() ? g : ReferenceGeometry(s.site, job.location);
    switch (*job.type) {   // validated: always set
      case StationJobType::kHal: exec.QueueHal(jg); break;
      case StationJobType::kCalibrate: exec.QueueCalibration(jg); break;
      case StationJobType::kStow: exec.QueueStow(); break;
      case StationJobType::kMark: QueueMarks(st, job, jg, exec); break;
    }
  }
}

// The self-calibration's estimate of each sensor against the injected error.
json CalibrationJson(const fine_localization::CalibrationResult& c, const Scenario& s) {
  json sensors = json::array();
  for (int k = 0; k < 3; ++k) {
    const auto& sc = c.calibration.sensors[k];
    const auto& inj = s.sim.sensors.laser_distance.calibration_error[k];
    sensors.push_back({{"sensor", "lds_" + std::to_string(k)},
                       {"estimated_rotation_deg", Vec(sc.rotation_rad * 180 / M_PI)},
                       {"injected_rotation_deg", Vec(inj.rotation_rad * 180 / M_PI)},
                       {"rotation_sigma_deg", Vec(sc.rotation_sigma_rad * 180 / M_PI)},
                       {"estimated_offset_mm", Vec(1000 * sc.offset_m)},
                       {"injected_offset_mm", Vec(1000 * inj.offset_m)},
                       {"offset_sigma_mm", Vec(1000 * sc.offset_sigma_m)}});
  }
  return {{"ok", c.ok}, {"message", c.message}, {"rms_residual_mm", 1000 * c.calibration.rms_residual_m},
          {"beams_used", c.calibration.beams_used}, {"sensors", sensors}};
}

// A picture of the work: the tool at the wall with the dots. Returns the file
// name, or "" when rendering is off or failed.
std::string RenderWork(const Scenario& s, const RunOptions& opt, const Station& st,
                       const fine_localization::TaskGeometry& g, const sim::SimRobot& sim) {
  if (!opt.render || !s.render.enabled) return "";
  try {
    render::OffscreenRenderer renderer(sim.physics().model(), s.render.width, s.render.height);
    std::vector<render::Decoration> decor;
    for (const auto& d : sim.dots()) {
      render::Decoration dec;
      dec.position_m = d.p_building_m + 0.002 * g.wall_normal;
      dec.size_m = Eigen::Vector3d::Constant(0.004);
      dec.rgba = Eigen::Vector4f(0.05f, 0.1f, 0.9f, 1.f);
      decor.push_back(dec);
    }
    render::CameraView v;
    v.lookat = g.point_m;
    v.distance_m = 1.0;
    v.azimuth_rad = std::atan2(-g.wall_normal.y(), -g.wall_normal.x()) + 0.6;
    v.elevation_rad = -0.25;
    const std::string name = st.name + "_work.png";
    render::WritePng(renderer.Render(sim.physics().data(), v, decor), opt.out_dir + "/" + name);
    return name;
  } catch (const std::exception& e) {
    spdlog::error("render {}: {}", st.name, e.what());
    return "";
  }
}

// The station's results: its status, marks (each dot appended to acc.tasks),
// HAL and calibration figures, events.
json StationJson(const Scenario& s, const Station& st, const fine_localization::TaskGeometry& g,
                 const manager::StationExecutor& exec, const sim::SimRobot& sim, const common::Rigidd& T0,
                 bool calibration_used, StationsSoFar& acc) {
  json st_marks = json::array();
  const json meta = {{"station", st.name}, {"location", st.location}, {"group", st.group}};
  for (const auto& m : exec.marks()) {
    const json t = MarkResult(m, DotOfMark(sim.dots(), m), g, meta);
    acc.tasks.push_back(t);
    st_marks.push_back(t["id"]);
  }
  json stj = {{"name", st.name},
              {"location", st.location},
              {"group", st.group},
              {"status", manager::ToString(exec.state())},
              {"failure", exec.failure()},
              {"sim_time_s", sim.Now()},
              {"use_calibration", calibration_used},
              {"collisions", sim.contacts().size()},
              {"marks", st_marks}};
  if (!exec.hal_results().empty())
    stj["hal"] = HalJson(exec.hal_results().back(), T0.p, sim.Truth().T_building_base.translation());
  if (exec.calibration_result()) stj["calibration"] = CalibrationJson(*exec.calibration_result(), s);
  json events = json::array();
  for (const auto& e : exec.events()) events.push_back({{"t_s", e.t_s}, {"what", e.what}});
  stj["events"] = events;
  return stj;
}

// One station: a fresh simulation with the base parked at its point, its jobs
// run until done, failed or its duration is up.
void RunStation(const Scenario& s, const RunOptions& opt, const World& world, const Station& st, StationsSoFar& acc,
                StationTopics& topics) {
  const fine_localization::TaskGeometry g = ReferenceGeometry(s.site, st.location);
  const sim::StartPose start = StationStart(st, g);
  const std::string log_dir = opt.out_dir + "/log/" + st.name;
  SimRig rig(world, s.sim, start, common::DeriveSeed(s.seed, "station:" + st.name), s.record, log_dir, opt.bus);
  manager::StationParams sp = s.stack.station;
  if (sp.stow_rad.empty()) sp.stow_rad.assign(start.arm_q_rad.begin(), start.arm_q_rad.end());
  manager::StationExecutor exec(rig.rec, world.robot, s.stack_model, sp,
                                st.use_calibration ? acc.calibration : std::optional<fine_localization::HeadCalibration>());
  // The initial base pose: the true pose after settling plus a LiDAR-grade error.
  const sim::GroundTruth g0 = rig.sim.Truth();
  common::Rigidd T0;
  T0.R = common::RotZ(s.stack.initial_pose.yaw_error_rad) * g0.T_building_base.linear();
  T0.p = g0.T_building_base.translation() + s.stack.initial_pose.position_error_m;
  exec.SetBasePose(T0);
  QueueJobs(s, st, g, exec);
  ExecutorComponent comp(exec);
  const SimTruth truth(rig.sim);
  GroundTruthRecorder gt(truth, log_dir, s.record.flush_every_s, &topics.truth());
  LockstepExecutor lock(rig.sim);
  lock.Add("station", &comp, 0.01);
  lock.Add("ground_truth", &gt, 1.0 / s.record.ground_truth_rate_hz);
  lock.RunUntil(st.duration_s, [&]() {
    return exec.state() == manager::StationState::kDone || exec.state() == manager::StationState::kFailed ||
           rig.sim.mujoco_warnings() > 0 || StopRequested();
  });
  if (StopRequested()) acc.overall = "interrupted";
  acc.sim_time_s += rig.sim.Now();
  topics.HalResults(rig.sim.Now(), st.name, exec.hal_results());
  rig.rec.Deactivate();
  rig.rec.Flush();
  const bool done = exec.state() == manager::StationState::kDone;
  if (!done) acc.overall = "station_failed";
  if (opt.progress)
    spdlog::info("{}: station {} ({}) {} after {:.1f} s{}", s.name, st.name, st.location,
                 manager::ToString(exec.state()), rig.sim.Now(), done ? "" : ": " + exec.failure());
  acc.stations.push_back(
      StationJson(s, st, g, exec, rig.sim, T0, st.use_calibration && acc.calibration.has_value(), acc));
  if (exec.calibration_result() && exec.calibration_result()->ok) {
    acc.calibration = exec.calibration_result()->calibration;
    fine_localization::SaveHeadCalibration(*acc.calibration, opt.out_dir + "/head_calibration.yaml");
  }
  if (const std::string name = RenderWork(s, opt, st, g, rig.sim); !name.empty()) acc.renders.push_back(name);
}

}  // namespace

std::string RunStations(const Scenario& s, const RunOptions& opt, json& results) {
  const World world = LoadWorld(s);
  StationsSoFar acc;
  if (!s.stack.calibration_file.empty()) acc.calibration = fine_localization::LoadHeadCalibration(s.stack.calibration_file);
  LogChannels log(opt.bus);   // the run's log besides the hal streams (docs/logs.md)
  StationTopics topics(log, s, world);
  for (const Station& st : s.stations) RunStation(s, opt, world, st, acc, topics);
  results["recording"]["stack"] = log.Summary();
  if (SummarizeTasks(acc.tasks, s.site, results) > 0 && acc.overall == "ok") acc.overall = "dots_missing";
  results["stations"] = acc.stations;
  results["tasks"] = acc.tasks;
  results["station_sim_time_s"] = acc.sim_time_s;
  results["sim_time_s"] = acc.sim_time_s;
  results["station_renders"] = acc.renders;
  return acc.overall;
}

}  // namespace waco::runner
