#include "waco/runner/bench.hpp"

#include <algorithm>
#include <chrono>

#include "waco/common/base_geometry.hpp"
#include "waco/common/drives.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/scripted_driver.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::runner {

using Clock = std::chrono::steady_clock;

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::vector<DriverStep> BenchDrive() {
  auto step = [](const char* a, double dur, double v, double w) {
    DriverStep s;
    s.action = a;
    s.duration_s = dur;
    s.v_mps = v;
    s.omega_radps = w;
    return s;
  };
  DriverStep arm;
  arm.action = "arm";
  arm.duration_s = 3.0;
  arm.q_rad = {4.2, 2.2, 1.2, 4.0, 1.8, 3.0};
  DriverStep lds;
  lds.action = "lds";
  lds.count = 20;
  lds.trigger_hz = 10.0;
  std::vector<DriverStep> steps = {step("drive", 3.0, 0.5, 0.0), step("arc", 3.0, 0.3, 0.4), arm,
                                   step("turn", 3.0, 0.0, -0.6), lds, step("drive", 3.0, -0.3, 0.0)};
  return steps;
}

}  // namespace

nlohmann::json BenchSim(const BenchOptions& opt) {
  const common::RobotModel robot = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
  const common::DriveParams drives = common::LoadDriveParams(common::DefaultDrivesPath());
  const sim::Site site = sim::LoadSite(std::string(WACO_SOURCE_DIR) + "/scenes/hall/site.yaml");
  auto world = std::make_shared<const sim::AsBuiltWorld>(site, sim::AsBuiltSpec{}, 1);
  sim::StartPose start;
  start.x_m = 4.0;
  start.y_m = 3.0;

  // 1. One VLP-16 revolution from a standing pose (noise on).
  sim::Vlp16Model lidar(sim::Vlp16Params{});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 6.0, 4.0, 1.1;
  common::Rng rng(11);
  std::vector<double> rev_ms;
  std::size_t points = 0;
  for (int i = 0; i < opt.revolutions; ++i) {
    const auto t0 = Clock::now();
    points = lidar.Revolution(0.0, T, *world, &rng).points.size();
    rev_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }

  // 2. Physics alone.
  sim::SimParams quiet;
  quiet.sensors.lidar_enabled = false;
  sim::SimRobot phys(robot, drives, world, quiet, start, 3);
  phys.Configure();
  phys.Activate();
  const int n_steps = 5000;
  auto t0 = Clock::now();
  for (int i = 0; i < n_steps; ++i) phys.Step();
  const double phys_s = std::chrono::duration<double>(Clock::now() - t0).count();

  // 3. Everything: driving, arm, laser head, every sensor at its rate.
  sim::SimParams all;
  sim::SimRobot sim(robot, drives, world, all, start, 5);
  sim.Configure();
  sim.Activate();
  ScriptedDriver driver(sim, common::BaseGeometryFromModel(robot), BenchDrive());
  LockstepExecutor exec(sim);
  exec.Add("driver", &driver, 0.01);
  t0 = Clock::now();
  exec.RunUntil(opt.sim_seconds);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();

  return {{"real_time_factor", sim.Now() / wall_s},
          {"sim_time_s", sim.Now()},
          {"wall_time_s", wall_s},
          {"lidar_share_of_wall_time", sim.lidar_compute_s() / wall_s},
          {"physics_steps_per_s", n_steps / phys_s},
          {"physics_timestep_s", phys.timestep_s()},
          {"physics_only_real_time_factor", n_steps * phys.timestep_s() / phys_s},
          {"vlp16_revolution_ms", Median(rev_ms)},
          {"vlp16_revolution_ms_min", *std::min_element(rev_ms.begin(), rev_ms.end())},
          {"vlp16_points_per_revolution", points},
          {"mujoco_warnings", sim.mujoco_warnings()}};
}

}  // namespace waco::runner
