#include "waco/runner/run.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <functional>
#include <memory>

#include "waco/common/base_geometry.hpp"
#include "waco/common/io.hpp"
#include "waco/common/random.hpp"
#include "waco/render/offscreen.hpp"
#include "waco/runner/renders.hpp"
#include "waco/runner/report.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/mission.hpp"
#include "waco/runner/scripted_driver.hpp"
#include "waco/runner/stack_components.hpp"
#include "waco/runner/stations.hpp"
#include "waco/hal_iface/multiplexer.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

json PoseJson(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Quaterniond q(T.linear());
  return {{"position_m", {p.x(), p.y(), p.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"yaw_rad", std::atan2(T.linear()(1, 0), T.linear()(0, 0))}};
}


}  // namespace

namespace {
// A run made of its own parts (a mission, stations): the common header, the
// part's results, wall time and real-time factor, written atomically.
json RunAndWrite(const Scenario& s, const RunOptions& opt,
                 const std::function<std::string(const Scenario&, const RunOptions&, json&)>& run) {
  const auto wall0 = std::chrono::steady_clock::now();
  json r;
  r["scenario"] = s.name;
  r["scenario_file"] = s.file;
  r["seed"] = s.seed;
  r["build"] = BuildInfo();
  r["status"] = run(s, opt, r);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r["wall_time_s"] = wall_s;
  r["real_time_factor"] = wall_s > 0 ? r["sim_time_s"].get<double>() / wall_s : 0.0;
  common::WriteFileAtomic(opt.out_dir + "/results.json", r.dump(2) + "\n");
  return r;
}
}  // namespace

json RunScenario(const Scenario& s, const RunOptions& opt) {
  common::MakeDirectories(opt.out_dir);
  if (!s.stations.empty()) return RunAndWrite(s, opt, RunStations);
  if (!s.mission.empty() || s.operator_link) return RunAndWrite(s, opt, RunMission);
  const std::string log_dir = opt.out_dir + "/log";
  const auto wall0 = std::chrono::steady_clock::now();

  const common::RobotModel robot = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
  const sim::DriveParams drives = sim::LoadDriveParams(sim::DefaultDrivesPath());
  auto world = std::make_shared<const sim::AsBuiltWorld>(s.site, s.as_built, common::DeriveSeed(s.seed, "surface"));
  sim::SimRobot sim(robot, drives, world, s.sim, s.start, s.seed);
  RecordingRobot rec(sim, s.record, log_dir);
  if (rec.Configure() != hal::Status::kOk || rec.Activate() != hal::Status::kOk)
    throw std::runtime_error("simulated robot failed to activate: " + rec.LastError());

  // Every consumer of the robot gets its own view of the readings.
  hal::Multiplexer mux(rec);
  ScriptedDriver driver(mux.NewClient("driver"), common::BaseGeometryFromModel(robot), s.driver);
  GroundTruthRecorder gt(sim, log_dir);
  LockstepExecutor exec(sim);
  exec.Add("driver", &driver, 0.01);
  std::unique_ptr<EstimatorComponent> estimator;
  std::unique_ptr<EstimatorMetrics> est_metrics;
  if (s.stack.estimator) {
    estimator = std::make_unique<EstimatorComponent>(
        mux.NewClient("estimator"), MakeEstimatorNode(s, robot, sim.Info().wheel_encoder_ticks_per_rev));
    exec.Add("estimator", estimator.get(), 0.01);
    est_metrics = std::make_unique<EstimatorMetrics>(sim, estimator->node(), s.metrics, log_dir);
    exec.Add("estimator_metrics", est_metrics.get(), 0.02);
  }
  exec.Add("ground_truth", &gt, 1.0 / s.record.ground_truth_rate_hz);

  Renders renders(s, sim, opt.out_dir, opt.render);
  std::size_t dots_seen = 0;
  bool closeup_done = false;
  double next_progress = s.duration_s / 10.0;
  std::string status = "ok";
  exec.RunUntil(s.duration_s, [&]() {
    if (sim.dots().size() > dots_seen) {
      dots_seen = sim.dots().size();
      if (!closeup_done) {
        renders.ToolCloseup("tool_closeup");
        closeup_done = true;
      }
    }
    if (opt.progress && s.duration_s >= 30.0 && sim.Now() >= next_progress) {
      spdlog::info("{}: {:.0f}% ({:.1f} of {:.1f} s simulated)", s.name, 100.0 * sim.Now() / s.duration_s, sim.Now(),
                   s.duration_s);
      next_progress += s.duration_s / 10.0;
    }
    if (sim.mujoco_warnings() > 0) {
      status = "sim_error";
      return true;
    }
    return false;
  });
  // Off-screen rendering is not simulation: its time is reported on its own.
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() - renders.seconds();
  rec.Flush();

  // Pictures: the site from above with the robot, the robot, the tool at the wall.
  const sim::GroundTruth g = sim.Truth();
  const Eigen::AlignedBox3d b = s.site.model.Bounds();
  render::CameraView overview;
  overview.lookat = Eigen::Vector3d(b.center().x(), b.center().y(), 0.0);
  overview.distance_m = 1.15 * (b.max() - b.min()).head<2>().norm();
  overview.azimuth_rad = M_PI / 2;   // looking north: the building's +y is up in the picture
  overview.elevation_rad = -1.05;
  renders.Shot("overview", overview, renders.DotDecorations());
  render::CameraView robot_view;
  robot_view.lookat = g.T_building_base.translation() + Eigen::Vector3d(0, 0, 0.6);
  robot_view.distance_m = 3.0;
  // From behind the robot and to its side: it usually faces a wall.
  robot_view.azimuth_rad = std::atan2(g.T_building_base.linear()(1, 0), g.T_building_base.linear()(0, 0)) + 0.8;
  robot_view.elevation_rad = -0.4;
  renders.Shot("robot", robot_view, renders.DotDecorations());
  if (!closeup_done) renders.ToolCloseup("tool_closeup");

  const StreamCounts& c = rec.counts();
  json dots = json::array();
  for (const auto& d : sim.dots())
    dots.push_back({{"t_s", d.t_s}, {"p_building_m", {d.p_building_m.x(), d.p_building_m.y(), d.p_building_m.z()}},
                    {"component", d.component}});
  json contacts = json::array();
  for (const auto& k : sim.contacts())
    contacts.push_back(
        {{"t_s", k.t_s}, {"robot_link", k.robot_link}, {"world_geom", k.world_geom}, {"penetration_m", k.penetration_m}});
  json events = json::array();
  for (const auto& e : driver.events()) events.push_back({{"t_s", e.t_s}, {"what", e.what}});

  json r;
  r["scenario"] = s.name;
  r["scenario_file"] = s.file;
  r["seed"] = s.seed;
  r["status"] = status;
  r["build"] = BuildInfo();
  r["sim_time_s"] = sim.Now();
  r["wall_time_s"] = wall_s;
  r["real_time_factor"] = wall_s > 0 ? sim.Now() / wall_s : 0.0;
  r["render_wall_time_s"] = renders.seconds();
  r["physics_timestep_s"] = sim.timestep_s();
  r["sensors"] = {{"imu_samples", c.imu},
                  {"wheel_encoder_samples", c.wheel_encoders},
                  {"arm_states", c.arm_states},
                  {"lidar_scans", c.lidar_scans},
                  {"lidar_points_per_scan_mean", c.lidar_scans ? double(c.lidar_points) / c.lidar_scans : 0.0},
                  {"laser_distance_readings", c.laser_readings},
                  {"laser_no_returns", c.laser_no_returns},
                  {"commands", c.commands},
                  {"rejected_commands", c.rejected_commands}};
  r["ground_truth"] = {{"final_base_pose", PoseJson(g.T_building_base)},
                       {"final_ee_pose", PoseJson(g.T_building_ee)},
                       {"distance_travelled_m", gt.distance_travelled_m()},
                       {"dots", dots},
                       {"contacts", contacts},
                       {"collisions", contacts.size()}};
  r["driver"] = {{"steps_total", s.driver.size()}, {"completed", driver.Done()}, {"hal_errors", driver.hal_errors()}};
  if (est_metrics) r["estimator"] = est_metrics->Summary();
  r["mujoco_warnings"] = sim.mujoco_warnings();
  r["renders"] = renders.written();
  if (!renders.errors().empty()) r["render_errors"] = renders.errors();
  r["events"] = events;
  common::WriteFileAtomic(opt.out_dir + "/results.json", r.dump(2) + "\n");
  return r;
}

}  // namespace waco::runner
