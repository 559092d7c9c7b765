#include "waco/runner/bench.hpp"

#include <algorithm>
#include <chrono>

#include "support/sim_sweeps.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/common/data_path.hpp"
#include "waco/common/random.hpp"
#include "waco/common/stats.hpp"
#include "waco/fine_localization/calibration.hpp"
#include "waco/fine_localization/hal_poses.hpp"
#include "waco/localization/deskew.hpp"
#include "waco/localization/icp.hpp"
#include "waco/planning/bench.hpp"
#include "waco/runner/bench_mpc.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/peer_icp.hpp"
#include "waco/runner/run.hpp"
#include "waco/runner/scripted_driver.hpp"
#include "waco/runner/stations.hpp"
#include "waco/runner/world.hpp"
#include "waco/sim/sensors/laser_distance_model.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::runner {

namespace {

using Clock = std::chrono::steady_clock;
using common::Max;
using common::Median;

std::vector<DriverStep> BenchDrive() {
  auto step = [](DriverAction a, double dur, double v, double w) {
    DriverStep s;
    s.action = a;
    s.duration_s = dur;
    s.v_mps = v;
    s.omega_radps = w;
    return s;
  };
  DriverStep arm;
  arm.action = DriverAction::kArm;
  arm.duration_s = 3.0;
  arm.q_rad = {4.2, 2.2, 1.2, 4.0, 1.8, 3.0};
  DriverStep lds;
  lds.action = DriverAction::kLds;
  lds.count = 20;
  lds.trigger_hz = 10.0;
  std::vector<DriverStep> steps = {step(DriverAction::kDrive, 3.0, 0.5, 0.0), step(DriverAction::kArc, 3.0, 0.3, 0.4),
                                   arm, step(DriverAction::kTurn, 3.0, 0.0, -0.6), lds,
                                   step(DriverAction::kDrive, 3.0, -0.3, 0.0)};
  return steps;
}

}  // namespace

nlohmann::json BenchSim(const BenchOptions& opt) {
  const sim::Site site = sim::LoadSite(common::DataPath("scenes/hall/site.yaml"));
  const World w = LoadWorld(site, sim::AsBuiltSpec{}, 1);
  const common::RobotModel& robot = w.robot;
  const auto& world = w.as_built;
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
  sim::SimRobot phys(robot, w.drives, world, quiet, start, 3);
  phys.Configure();
  phys.Activate();
  const int n_steps = 5000;
  auto t0 = Clock::now();
  for (int i = 0; i < n_steps; ++i) phys.Step();
  const double phys_s = std::chrono::duration<double>(Clock::now() - t0).count();

  // 3. Everything: driving, arm, laser head, every sensor at its rate.
  sim::SimParams all;
  sim::SimRobot sim(robot, w.drives, world, all, start, 5);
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

namespace {

using Ms = std::vector<double>;

double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// One VLP-16 sweep for the ICP benchmark: its de-skewed points, the true pose
// and the guess ICP starts from.
struct IcpCase {
  std::vector<Eigen::Vector3f> points;
  common::Rigidd truth, guess;
};

// ICP as the estimator runs it, per sweep: times of its stages and results.
struct IcpTimes {
  Ms total_ms, err_m, deskew_ms, filter_ms, align_ms, iterations, points, nn_queries;
  std::vector<IcpCase> cases;
};

// `n` sweeps at poses across the hall, each from a guess about 2 cm and 0.3 deg
// off (what the estimator's prediction gives): filter the raw sweep, de-skew
// what is left, align.
IcpTimes TimeIcp(const localization::Icp& icp, const sim::AsBuiltWorld& world, int n) {
  sim::Vlp16Model lidar(sim::Vlp16Params{});
  common::Rng rng(21);
  IcpTimes out;
  for (int i = 0; i < n; ++i) {
    common::Rigidd truth;
    truth.R = common::RotZ(rng.Uniform(-M_PI, M_PI));
    // Free spots in the south-east and north lanes of the hall.
    truth.p = i % 2 ? Eigen::Vector3d(rng.Uniform(13.5, 21.5), rng.Uniform(1.5, 6.5), 1.1)
                    : Eigen::Vector3d(rng.Uniform(3.0, 21.0), rng.Uniform(13.5, 14.8), 1.1);
    const hal::LidarScan scan = lidar.Revolution(0.0, common::ToIsometry(truth), world, &rng);
    common::Rigidd guess = truth;
    guess.p += Eigen::Vector3d(rng.Normal(0, 0.014), rng.Normal(0, 0.014), rng.Normal(0, 0.005));
    guess.R = common::RotZ(rng.Normal(0, 0.005)) * guess.R;
    const auto t0 = Clock::now();
    const hal::LidarScan filtered = icp.FilterScan(scan);
    const auto t1 = Clock::now();
    const auto pts = localization::Deskew(filtered, 0.0, [&](double) { return truth; });
    const auto t2 = Clock::now();
    const auto res = icp.Align(pts, guess, 0.02);
    const auto t3 = Clock::now();
    out.total_ms.push_back(MsBetween(t0, t3));
    out.filter_ms.push_back(MsBetween(t0, t1));
    out.deskew_ms.push_back(MsBetween(t1, t2));
    out.align_ms.push_back(MsBetween(t2, t3));
    out.iterations.push_back(res.iterations);
    out.points.push_back(res.points);
    out.nn_queries.push_back(res.nearest_neighbour_queries);
    out.err_m.push_back((res.T_building_lidar.p - truth.p).norm());
    out.cases.push_back({pts, truth, guess});
  }
  return out;
}

// Nearest-neighbour queries as ICP makes them (the filtered sweeps at their
// guesses): ns per query with the lookup grid and with the k-d tree alone.
struct NnTimes {
  double grid_ns = 0.0, tree_ns = 0.0;
  std::size_t queries = 0;
};
NnTimes TimeNearestNeighbours(const localization::ModelMap& map, const std::vector<IcpCase>& cases) {
  std::vector<Eigen::Vector3f> queries;
  for (const auto& c : cases) {
    const Eigen::Matrix3f R = c.guess.R.cast<float>();
    const Eigen::Vector3f t = c.guess.p.cast<float>();
    for (const auto& p : c.points) queries.push_back(R * p + t);
  }
  auto time_ns = [&](bool tree) {
    std::uint32_t idx = 0;
    float d2 = 0.f;
    double sink = 0.0;
    const auto t0 = Clock::now();
    for (const auto& q : queries) {
      if (tree ? map.NearestByTree(q, idx, d2) : map.Nearest(q, idx, d2)) sink += d2;
    }
    const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / queries.size();
    return sink >= 0.0 ? ns : -1.0;   // keeps the loop
  };
  NnTimes out;
  out.grid_ns = time_ns(false);
  out.tree_ns = time_ns(true);
  out.queries = queries.size();
  return out;
}

// The peer's ICP on the same sweeps from the same guesses: {time, error} per sweep.
std::pair<Ms, Ms> TimePeerIcp(PeerIcp& peer, const std::vector<IcpCase>& cases, double max_correspondence_m) {
  Ms ms, err;
  for (const auto& c : cases) {
    const auto t0 = Clock::now();
    const common::Rigidd T = peer.Align(c.points, c.guess, max_correspondence_m, 30);
    ms.push_back(MsBetween(t0, Clock::now()));
    err.push_back((T.p - c.truth.p).norm());
  }
  return {ms, err};
}

}  // namespace

nlohmann::json BenchLocalization(const BenchOptions& opt) {
  const sim::Site site = sim::LoadSite(common::DataPath("scenes/hall/site.yaml"));
  const Scenario drive = LoadScenario(common::DataPath("scenarios/estimation_drive.yaml"));
  const auto world = LoadWorld(site, drive.as_built, 1).as_built;
  const estimation::EstimatorNodeParams params = drive.stack.estimator_params;
  const localization::ModelMap map(site.model, params.map);
  const localization::Icp icp(map, params.icp);

  // 1. ICP per sweep, including de-skew; nearest-neighbour queries; the peer.
  const IcpTimes ours = TimeIcp(icp, *world, std::max(10, opt.revolutions));
  const NnTimes nn = TimeNearestNeighbours(map, ours.cases);
  auto peer = MakePeerIcp(map.points(), map.normals());
  std::pair<Ms, Ms> peer_times;   // {ms, error_m} per sweep
  if (peer) peer_times = TimePeerIcp(*peer, ours.cases, params.icp.outlier_rejection.final_max_distance_m);

  // 2. The estimator in a 30 s stretch of the acceptance drive (update = solve +
  //    covariance), and the ICP as it runs in the loop.
  Scenario s = drive;
  s.duration_s = std::min(s.duration_s, std::max(10.0, opt.sim_seconds + 10.0));
  s.render.enabled = false;
  s.record.lidar_every_n_scans = 0;
  RunOptions ro;
  ro.out_dir = std::string("/tmp/waco_bench_localization");
  ro.render = false;
  ro.progress = false;
  const nlohmann::json r = RunScenario(s, ro);
  const auto& e = r["estimator"];

  nlohmann::json out = {{"icp_ms_median", Median(ours.total_ms)},
                        {"icp_ms_max", Max(ours.total_ms)},
                        {"icp_deskew_ms_median", Median(ours.deskew_ms)},
                        {"icp_filter_ms_median", Median(ours.filter_ms)},
                        {"icp_align_ms_median", Median(ours.align_ms)},
                        {"icp_iterations_median", Median(ours.iterations)},
                        {"icp_points_median", Median(ours.points)},
                        {"icp_nn_queries_median", Median(ours.nn_queries)},
                        {"icp_error_mm_median", 1000 * Median(ours.err_m)},
                        {"icp_sweeps", ours.total_ms.size()},
                        {"nn_query_ns_grid", nn.grid_ns},
                        {"nn_query_ns_tree", nn.tree_ns},
                        {"nn_queries", nn.queries},
                        {"icp_in_loop_ms_median", e["icp"]["ms_median"]},
                        {"mhe_update_ms_median", e["update_ms_median"]},
                        {"mhe_update_ms_p95", e["update_ms_p95"]},
                        {"mhe_solve_ms_median", e["solve_ms_median"]},
                        {"mhe_window_keyframes", s.stack.estimator_params.mhe.window_size},
                        {"drive_sim_s", r["sim_time_s"]},
                        {"drive_position_rmse_m", e["position_rmse_m"]}};
  if (peer) {
    const auto& [peer_ms, peer_err] = peer_times;
    out["peer"] = peer->name();
    out["peer_icp_ms_median"] = Median(peer_ms);
    out["peer_icp_error_mm_median"] = 1000 * Median(peer_err);
    out["peer_time_ratio"] = Median(peer_ms) / Median(ours.total_ms);
    out["peer_error_ratio"] = Median(peer_err) / std::max(1e-9, Median(ours.err_m));
  } else {
    out["peer"] = "none (install libopen3d-dev and rebuild to compare)";
  }
  return out;
}

nlohmann::json BenchHal(const BenchOptions& opt) {
  const sim::Site site = sim::LoadSite(common::DataPath("scenes/hall/site.yaml"));
  const World w = LoadWorld(site, {}, 1);
  const common::RobotModel& robot = w.robot;
  const sim::AsBuiltWorld& world = *w.as_built;
  const sim::LaserDistanceModel lds(sim::LaserDistanceParams{});
  const fine_localization::TaskGeometry task = ReferenceGeometry(site, "A");
  std::array<Eigen::Matrix3d, 3> R;
  std::array<common::Rigidd, 3> T_flange_lds;
  for (int i = 0; i < 3; ++i) {
    T_flange_lds[i] = robot.FixedTransform("flange", "lds_" + std::to_string(i));
    R[i] = T_flange_lds[i].R;
  }
  common::Rigidd truth;
  truth.R = common::RotZ(-M_PI / 2);
  truth.p = task.point_m + 0.9 * task.wall_normal;
  common::Rng rng(9);
  auto measure = [&](const std::vector<common::Rigidd>& poses) {
    std::vector<fine_localization::LaserMeasurement> beams;
    for (std::size_t k = 0; k < poses.size(); ++k)
      for (int s = 0; s < 3; ++s) {
        fine_localization::LaserMeasurement m;
        m.T_base_lds = truth.Inverse() * poses[k] * T_flange_lds[s];
        m.sensor = s;
        m.pose_index = static_cast<int>(k);
        m.range_m = lds.Measure(s, common::ToIsometry(truth * m.T_base_lds), 0.0, world, &rng);
        beams.push_back(m);
      }
    return beams;
  };
  const auto beams = measure(fine_localization::HalFlangePoses(task, fine_localization::HalPoseParams{}, R));
  const fine_localization::HighAccuracyLocalizer hal(site.model, fine_localization::HalParams{});
  common::Rigidd guess = truth;
  guess.p += Eigen::Vector3d(0.02, -0.02, 0.01);
  std::vector<double> ms, err;
  const int n = std::max(20, 10 * opt.revolutions);
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const auto r = hal.Localize(guess, beams);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    err.push_back((r.T_building_base.p - truth.p).norm());
  }
  fine_localization::HalPoseParams pp;
  pp.spread_m = 0.08;
  const fine_localization::HeadCalibrator cal(site.model, fine_localization::CalibrationParams{});
  const auto candidates = fine_localization::CalibrationFlangePoses(task, pp, 600, 1.0, R, rng);
  auto t0 = Clock::now();
  const auto chosen = cal.SelectInformativePoses(truth, candidates, T_flange_lds, 60);
  const double select_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::vector<common::Rigidd> poses;
  for (auto k : chosen) poses.push_back(candidates[k]);
  const auto cal_beams = measure(poses);
  t0 = Clock::now();
  const auto c = cal.Calibrate(guess, cal_beams);
  const double cal_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return {{"hal_solve_ms_median", Median(ms)},
          {"hal_solve_ms_max", Max(ms)},
          {"hal_beams", beams.size()},
          {"hal_position_error_mm", 1000 * Median(err)},
          {"calibration_pose_selection_ms", select_ms},
          {"calibration_solve_ms", cal_ms},
          {"calibration_beams", cal_beams.size()},
          {"calibration_ok", c.ok}};
}

nlohmann::json BenchPlanning(const BenchOptions& opt) {
  const sim::Site site = sim::LoadSite(common::DataPath("scenes/hall/site.yaml"));
  const auto sweeps = test::PlanningBenchSweeps(site, 0.5);
  planning::BenchPlanningOptions p;
  p.queries = opt.planning_queries;
  return planning::BenchPlanning(site.model, sweeps, p);
}

nlohmann::json BenchMpc(const BenchOptions& opt) {
  MpcBenchOptions m;
  m.seconds = opt.sim_seconds;
  m.ipopt_samples = opt.mpc_ipopt_samples;
  return MpcSolveBench(m);
}

}  // namespace waco::runner
