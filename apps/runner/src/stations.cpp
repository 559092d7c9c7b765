#include "waco/runner/stations.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <map>

#include "waco/common/io.hpp"
#include "waco/render/offscreen.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/task_results.hpp"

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

}  // namespace

std::string RunStations(const Scenario& s, const RunOptions& opt, json& results) {
  const common::RobotModel robot = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
  const sim::DriveParams drives = sim::LoadDriveParams(sim::DefaultDrivesPath());
  auto world = std::make_shared<const sim::AsBuiltWorld>(s.site, s.as_built, common::DeriveSeed(s.seed, "surface"));
  std::optional<fine_localization::HeadCalibration> calibration;
  if (!s.stack.calibration_file.empty()) calibration = fine_localization::LoadHeadCalibration(s.stack.calibration_file);

  json stations = json::array(), tasks = json::array();
  std::string overall = "ok";
  double sim_time = 0.0;
  std::vector<std::string> renders;
  for (std::size_t si = 0; si < s.stations.size(); ++si) {
    const Station& st = s.stations[si];
    const fine_localization::TaskGeometry g = ReferenceGeometry(s.site, st.location);
    sim::StartPose start;
    const Eigen::Vector3d p = g.point_m + st.base_distance_m * g.wall_normal + st.lateral_offset_m * AlongWall(g);
    start.x_m = p.x();
    start.y_m = p.y();
    start.yaw_rad = std::atan2(-g.wall_normal.y(), -g.wall_normal.x());
    sim::SimRobot sim(robot, drives, world, s.sim, start, common::DeriveSeed(s.seed, "station:" + st.name));
    const std::string log_dir = opt.out_dir + "/log/" + st.name;
    RecordingRobot rec(sim, s.record, log_dir);
    rec.Configure();
    rec.Activate();
    manager::StationParams sp = s.stack.station;
    if (sp.stow_rad.empty()) sp.stow_rad.assign(start.arm_q_rad.begin(), start.arm_q_rad.end());
    manager::StationExecutor exec(rec, robot, s.site.model, sp,
                                  st.use_calibration ? calibration : std::optional<fine_localization::HeadCalibration>());
    // The initial base pose: the true pose after settling plus a LiDAR-grade error.
    const sim::GroundTruth g0 = sim.Truth();
    common::Rigidd T0;
    T0.R = common::RotZ(s.stack.initial_pose.yaw_error_rad) * g0.T_building_base.linear();
    T0.p = g0.T_building_base.translation() + s.stack.initial_pose.position_error_m;
    exec.SetBasePose(T0);
    std::vector<std::string> mark_ids;
    for (const StationJob& job : st.jobs) {
      const fine_localization::TaskGeometry jg = job.location.empty() ? g : ReferenceGeometry(s.site, job.location);
      if (job.type == "hal") exec.QueueHal(jg);
      else if (job.type == "calibrate") exec.QueueCalibration(jg);
      else if (job.type == "stow") exec.QueueStow();
      else {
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
    }
    ExecutorComponent comp(exec);
    GroundTruthRecorder gt(sim, log_dir);
    LockstepExecutor lock(sim);
    lock.Add("station", &comp, 0.01);
    lock.Add("ground_truth", &gt, 1.0 / s.record.ground_truth_rate_hz);
    lock.RunUntil(st.duration_s, [&]() {
      return exec.state() == manager::StationState::kDone || exec.state() == manager::StationState::kFailed ||
             sim.mujoco_warnings() > 0;
    });
    sim_time += sim.Now();
    rec.Flush();
    const bool done = exec.state() == manager::StationState::kDone;
    if (!done) overall = "station_failed";
    if (opt.progress)
      spdlog::info("{}: station {} ({}) {} after {:.1f} s{}", s.name, st.name, st.location,
                   manager::ToString(exec.state()), sim.Now(), done ? "" : ": " + exec.failure());

    // Dots: match each mark with the ground-truth dot made during its approach or press.
    json st_marks = json::array();
    const auto& dots = sim.dots();
    const json meta = {{"station", st.name}, {"location", st.location}, {"group", st.group}};
    for (const auto& m : exec.marks()) {
      const json t = MarkResult(m, DotOfMark(dots, m), g, meta);
      tasks.push_back(t);
      st_marks.push_back(t["id"]);
    }
    json stj = {{"name", st.name},
                {"location", st.location},
                {"group", st.group},
                {"status", manager::ToString(exec.state())},
                {"failure", exec.failure()},
                {"sim_time_s", sim.Now()},
                {"use_calibration", st.use_calibration && calibration.has_value()},
                {"collisions", sim.contacts().size()},
                {"marks", st_marks}};
    if (!exec.hal_results().empty())
      stj["hal"] = HalJson(exec.hal_results().back(), T0.p, sim.Truth().T_building_base.translation());
    if (exec.calibration_result()) {
      const auto& c = *exec.calibration_result();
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
      stj["calibration"] = {{"ok", c.ok}, {"message", c.message}, {"rms_residual_mm", 1000 * c.calibration.rms_residual_m},
                            {"beams_used", c.calibration.beams_used}, {"sensors", sensors}};
      if (c.ok) {
        calibration = c.calibration;
        fine_localization::SaveHeadCalibration(c.calibration, opt.out_dir + "/head_calibration.yaml");
      }
    }
    json events = json::array();
    for (const auto& e : exec.events()) events.push_back({{"t_s", e.t_s}, {"what", e.what}});
    stj["events"] = events;
    stations.push_back(stj);

    // A picture of the work: the tool at the wall with the dots.
    if (opt.render && s.render.enabled) {
      try {
        render::OffscreenRenderer renderer(sim.physics().model(), s.render.width, s.render.height);
        std::vector<render::Decoration> decor;
        for (const auto& d : dots) {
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
        renders.push_back(name);
      } catch (const std::exception& e) {
        spdlog::error("render {}: {}", st.name, e.what());
      }
    }
  }

  if (SummarizeTasks(tasks, s.site, results) > 0 && overall == "ok") overall = "dots_missing";
  results["stations"] = stations;
  results["tasks"] = tasks;
  results["station_sim_time_s"] = sim_time;
  results["sim_time_s"] = sim_time;
  results["station_renders"] = renders;
  return overall;
}

}  // namespace waco::runner
