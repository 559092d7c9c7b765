#include "waco/runner/mission.hpp"

#include "support/truth_estimate.hpp"
#include "waco/runner/renders.hpp"
#include "waco/render/offscreen.hpp"
#include "waco/fine_localization/calibration.hpp"

#include <set>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "waco/common/random.hpp"
#include "waco/hal_iface/multiplexer.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/operator_link.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/stack_components.hpp"
#include "waco/runner/task_results.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(p * (v.size() - 1) + 0.5)));
  return v[i];
}

json Stats(const std::vector<double>& v) {
  double mean = 0;
  for (double x : v) mean += x;
  return {{"median", Percentile(v, 0.5)},
          {"p99", Percentile(v, 0.99)},
          {"max", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())},
          {"mean", v.empty() ? 0.0 : mean / v.size()},
          {"count", v.size()}};
}

// Free floor around (x, y): horizontal rays at three heights in 24 directions.
double Clearance(const sim::AsBuiltWorld& world, double x, double y) {
  double best = 1e9;
  for (double z : {0.15, 0.6, 1.3})
    for (int k = 0; k < 24; ++k) {
      const double a = 2 * M_PI * k / 24;
      const auto hit = world.static_caster().Cast(Eigen::Vector3d(x, y, z), Eigen::Vector3d(std::cos(a), std::sin(a), 0),
                                                  0.0, 40.0);
      best = std::min(best, hit ? hit->range_m : 0.0);   // no hit: outside the building
    }
  return best;
}

// Ground truth of the base's clearance: horizontal rays from the base centre at
// three heights through the as-built world (dynamic obstacles included), each
// shortened by the distance from the centre to the footprint rectangle's edge
// along it. Rays between the 48 directions can miss a thin edge; a touch is
// caught by the simulator's contacts regardless.
double BaseClearance(const sim::AsBuiltWorld& world, const sim::GroundTruth& g, double t_s,
                     const planning::FootprintParams& fp) {
  double best = 1e9;
  const Eigen::Matrix3d R = g.T_building_base.linear();
  for (double z : {0.12, 0.35, 0.6})
    for (int k = 0; k < 48; ++k) {
      const double a = 2 * M_PI * k / 48;
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      // The rectangle's edge along d, from its centre (base frame origin).
      double edge = 1e9;
      if (d.x() > 1e-9) edge = std::min(edge, fp.x_max_m / d.x());
      if (d.x() < -1e-9) edge = std::min(edge, fp.x_min_m / d.x());
      if (d.y() > 1e-9) edge = std::min(edge, fp.y_max_m / d.y());
      if (d.y() < -1e-9) edge = std::min(edge, fp.y_min_m / d.y());
      const Eigen::Vector3d dir = R * Eigen::Vector3d(d.x(), d.y(), 0.0);
      const Eigen::Vector3d o = g.T_building_base.translation() + Eigen::Vector3d(0, 0, z);
      const auto hit = world.Cast(o, dir.normalized(), t_s, 0.0, edge + 3.0, false);
      if (hit) best = std::min(best, hit->range_m - edge);
    }
  return best;
}

class ManagerComponent final : public Component {
 public:
  ManagerComponent(manager::Manager& m, std::vector<OperatorCommand> commands) : m_(m), commands_(std::move(commands)) {
    std::sort(commands_.begin(), commands_.end(),
              [](const OperatorCommand& a, const OperatorCommand& b) { return a.t_s < b.t_s; });
  }
  void Tick(double t) override {
    while (next_ < commands_.size() && commands_[next_].t_s <= t + 1e-9) {
      const std::string& c = commands_[next_++].command;
      if (c == "pause") m_.Pause(t);
      else if (c == "resume") m_.Resume(t);
      else if (c == "skip") m_.Skip(t);
      else if (c == "abort") m_.Abort(t);
    }
    m_.Tick(t);
  }

 private:
  manager::Manager& m_;
  std::vector<OperatorCommand> commands_;
  std::size_t next_ = 0;
};

// What the stack cannot see: limit violations, simultaneous base and arm motion.
class MotionMetrics final : public Component {
 public:
  MotionMetrics(const sim::SimRobot& sim, const common::RobotModel& robot, const mpc::MpcParams& mpc)
      : sim_(sim), mpc_(mpc) {
    const auto chain = robot.Chain("arm_base", "ee");
    for (int j = 0; j < 6; ++j) {
      lower_[j] = chain.lower()[j];
      upper_[j] = chain.upper()[j];
      vmax_[j] = chain.velocity_limit()[j];
    }
  }
  void Tick(double t) override {
    const sim::GroundTruth g = sim_.Truth();
    const double v = g.v_building_base_mps.head<2>().norm();
    double dq = 0;
    for (int j = 0; j < 6; ++j) {
      dq = std::max(dq, std::abs(g.arm_dq_radps[j]));
      if (std::isfinite(lower_[j]) && (g.arm_q_rad[j] < lower_[j] - 1e-3 || g.arm_q_rad[j] > upper_[j] + 1e-3))
        ++position_violations_;
      if (vmax_[j] > 0 && std::abs(g.arm_dq_radps[j]) > 1.05 * vmax_[j]) ++velocity_violations_;
    }
    if (v > 1.1 * mpc_.limits.base_speed_max_mps + 0.02) ++base_speed_violations_;
    const double dt = last_t_ < 0 ? 0.0 : t - last_t_;
    last_t_ = t;
    if (v > 0.02 && dq > 0.02) simultaneous_s_ += dt;
    if (v > 0.02) base_moving_s_ += dt;
    if (dq > 0.02) arm_moving_s_ += dt;
  }
  json Summary() const {
    return {{"joint_position_violations", position_violations_},
            {"joint_velocity_violations", velocity_violations_},
            {"base_speed_violations", base_speed_violations_},
            {"limit_violations", position_violations_ + velocity_violations_ + base_speed_violations_},
            {"simultaneous_motion_s", simultaneous_s_},
            {"base_moving_s", base_moving_s_},
            {"arm_moving_s", arm_moving_s_}};
  }

 private:
  const sim::SimRobot& sim_;
  mpc::MpcParams mpc_;
  std::array<double, 6> lower_{}, upper_{}, vmax_{};
  int position_violations_ = 0, velocity_violations_ = 0, base_speed_violations_ = 0;
  double simultaneous_s_ = 0, base_moving_s_ = 0, arm_moving_s_ = 0, last_t_ = -1;
};

}  // namespace

std::vector<NavigationGoal> DrawRandomGoals(const sim::AsBuiltWorld& world, const RandomGoals& spec,
                                            const sim::StartPose& start, std::uint64_t seed) {
  common::Rng rng(seed);
  const auto box = world.mesh().Bounds();
  std::vector<NavigationGoal> out;
  Eigen::Vector2d prev(start.x_m, start.y_m);
  for (int i = 0; i < spec.count; ++i) {
    bool found = false;
    for (int attempt = 0; attempt < 5000 && !found; ++attempt) {
      const double x = rng.Uniform(box.min().x(), box.max().x()), y = rng.Uniform(box.min().y(), box.max().y());
      if ((Eigen::Vector2d(x, y) - prev).norm() < spec.min_distance_m) continue;
      if (!world.FloorHeight(x, y) || Clearance(world, x, y) < spec.min_clearance_m) continue;
      out.push_back({x, y, rng.Uniform(-M_PI, M_PI)});
      prev = Eigen::Vector2d(x, y);
      found = true;
    }
    if (!found)
      throw std::runtime_error("random_goals: no free pose " + std::to_string(spec.min_distance_m) +
                               " m from the previous one after 5000 draws (goal " + std::to_string(i) + ")");
  }
  return out;
}

// The plan view's walls: the xy outline of every piece of every component that
// is not a floor or ceiling, as its bounding rectangle (the shipped site is
// boxes; a slanted piece is drawn by its bounds).
json SiteOutline(const common::BuildingModel& model) {
  json walls = json::array();
  const auto& V = model.vertices();
  for (std::size_t c = 0; c < model.components().size(); ++c) {
    const auto kind = model.components()[c].kind;
    if (kind == common::ComponentKind::kFloor || kind == common::ComponentKind::kCeiling) continue;
    for (const auto& piece : model.ConnectedPieces(static_cast<int>(c))) {
      Eigen::AlignedBox2d box;
      for (int t : piece)
        for (int k = 0; k < 3; ++k) box.extend(V[model.triangles()[t][k]].head<2>());
      const Eigen::Vector2d a = box.min(), b = box.max();
      for (const auto& seg : {std::array<double, 4>{a.x(), a.y(), b.x(), a.y()}, {b.x(), a.y(), b.x(), b.y()},
                              {b.x(), b.y(), a.x(), b.y()}, {a.x(), b.y(), a.x(), a.y()}})
        walls.push_back(seg);
    }
  }
  return {{"walls", walls}};
}

// A view of the robot at its task: from behind and above its base, the wall in
// front of it.
// The navigation map as the robot saw it (obstacle cells black, free white),
// a window of `half_m` around `centre`, the estimated base's bare footprint
// (red) and footprint with margin (orange) drawn on it, 4 pixels per cell,
// north up.
render::Image MapSnapshot(const planning::ObstacleGrid& grid, const Eigen::Vector2d& centre,
                          const planning::Pose2& base, const planning::FootprintParams& fp, double half_m) {
  constexpr int kPx = 4;
  const double res = grid.resolution_m();
  const int cells = static_cast<int>(std::ceil(2.0 * half_m / res));
  render::Image img;
  img.width = img.height = cells * kPx;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 255);
  const double x0 = centre.x() - half_m, y0 = centre.y() - half_m;
  const planning::FootprintParams bare = fp.Bare();
  const Eigen::Rotation2Dd R(base.yaw_rad);
  auto inside = [&](const planning::FootprintParams& f, const Eigen::Vector2d& p) {
    return f.ContainsLocal(R.inverse() * (p - Eigen::Vector2d(base.x_m, base.y_m)));
  };
  for (int py = 0; py < img.height; ++py)
    for (int px = 0; px < img.width; ++px) {
      const Eigen::Vector2d p(x0 + (px + 0.5) * res / kPx, y0 + (img.height - py - 0.5) * res / kPx);
      unsigned char* c = &img.rgb[(static_cast<std::size_t>(py) * img.width + px) * 3];
      const int ix = grid.CellX(p.x()), iy = grid.CellY(p.y());
      const bool in_grid = ix >= 0 && iy >= 0 && ix < grid.nx() && iy < grid.ny();
      const bool occ = in_grid && grid.Occupied(ix, iy);
      if (occ) {
        c[0] = c[1] = c[2] = inside(fp, p) ? 90 : 0;   // an obstacle under the robot shows grey
        if (inside(bare, p)) c[0] = 200;
        continue;
      }
      if (!in_grid) c[0] = c[1] = c[2] = 200;
      if (inside(bare, p)) {
        c[1] = c[2] = 120;
      } else if (inside(fp, p)) {
        c[2] = 100;
        c[1] = 200;
      }
    }
  return img;
}

render::CameraView RobotAtTaskView(const sim::GroundTruth& g) {
  render::CameraView v;
  v.lookat = g.T_building_base.translation() + Eigen::Vector3d(0, 0, 0.7);
  v.distance_m = 3.2;
  const Eigen::Vector3d fwd = g.T_building_base.linear().col(0);
  v.azimuth_rad = std::atan2(fwd.y(), fwd.x()) + 0.6;   // behind and to one side
  v.elevation_rad = -0.45;
  return v;
}

// A close view of a location's dots on the wall, from in front of it.
render::CameraView DotPatternView(const Eigen::Vector3d& p_wall_m, const Eigen::Vector3d& outward) {
  render::CameraView v;
  v.lookat = p_wall_m;
  v.distance_m = 0.45;
  // MuJoCo's free camera looks along -(cos az, sin az): place it on the outward side.
  v.azimuth_rad = std::atan2(-outward.y(), -outward.x());
  v.elevation_rad = -0.15;
  return v;
}

std::string RunMission(const Scenario& s, const RunOptions& opt, json& r) {
  const std::string log_dir = opt.out_dir + "/log";
  const common::RobotModel robot = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
  const sim::DriveParams drives = sim::LoadDriveParams(sim::DefaultDrivesPath());
  auto world = std::make_shared<const sim::AsBuiltWorld>(s.site, s.as_built, common::DeriveSeed(s.seed, "surface"));
  sim::SimRobot sim(robot, drives, world, s.sim, s.start, s.seed);
  RecordingRobot rec(sim, s.record, log_dir);
  if (rec.Configure() != hal::Status::kOk || rec.Activate() != hal::Status::kOk)
    throw std::runtime_error("simulated robot failed to activate: " + rec.LastError());
  hal::Multiplexer mux(rec);

  // Localization: the estimator on the hal readings, or ground truth.
  std::unique_ptr<EstimatorComponent> estimator;
  std::unique_ptr<EstimatorMetrics> est_metrics;
  manager::EstimateSource source;
  if (s.stack.localization == "estimator") {
    estimator = std::make_unique<EstimatorComponent>(
        mux.NewClient("estimator"), MakeEstimatorNode(s, robot, sim.Info().wheel_encoder_ticks_per_rev));
    const estimation::EstimatorNode* n = &estimator->node();
    source = [n](double t) { return n->Estimate(t); };
  } else {
    source = test::GroundTruthEstimate(sim);
  }

  manager::Manager mgr(mux.NewClient("manager"), mux.NewClient("station"), robot,
                       &s.site.model, s.stack.mpc,
                       s.stack.control, s.stack.manager, source);
  if (!s.stack.calibration_file.empty())
    mgr.SetHeadCalibration(fine_localization::LoadHeadCalibration(s.stack.calibration_file));

  // The mission: goals, building tasks, the experiment loop.
  std::vector<NavigationGoal> goals = s.mission.goals;
  if (s.mission.random_goals.count > 0) {
    const auto more = DrawRandomGoals(*world, s.mission.random_goals, s.start, common::DeriveSeed(s.seed, "goals"));
    goals.insert(goals.end(), more.begin(), more.end());
  }
  int n_goal = 0;
  for (const auto& g : goals) {
    manager::ManagedTask t;
    t.id = "goal_" + std::to_string(n_goal++);
    t.type = manager::TaskType::kNavigate;
    t.base_goal = {g.x_m, g.y_m, g.yaw_rad};
    t.location = t.id;
    mgr.AddTask(t);
  }
  const task_interface::TaskInterface ti = MakeTaskInterface(s.site.model);
  json rejected = json::array();
  auto add_spec = [&](const task_interface::TaskSpec& spec) {
    const task_interface::Resolution res = ti.Resolve(spec);
    if (!res.task) {
      rejected.push_back({{"id", spec.id}, {"reason", res.reason}});
      return;
    }
    mgr.AddTask(ManagedTaskFromResolved(*res.task));
  };
  for (const auto& spec : s.mission.tasks) add_spec(spec);
  const ExperimentLoop& ex = s.mission.experiment;
  if (ex.runs > 0) {
    common::Rng rng(common::DeriveSeed(s.seed, "experiment"));
    const int pattern_n = ex.pattern.rows * ex.pattern.cols;
    for (int k = 0; k < ex.runs; ++k) {
      const std::string& loc = ex.locations[k % ex.locations.size()];
      const int dot = (k / static_cast<int>(ex.locations.size())) % pattern_n;
      const auto& rp = s.site.reference_points.at(loc);
      // The random start: a free pose leave_distance_m away from the location.
      manager::ManagedTask leave;
      leave.id = "run" + std::to_string(k) + "/leave";
      leave.type = manager::TaskType::kNavigate;
      leave.location = "leave";
      bool found = false;
      for (int attempt = 0; attempt < 5000 && !found; ++attempt) {
        const double d = rng.Uniform(ex.leave_distance_m[0], ex.leave_distance_m[1]);
        const double a = rng.Uniform(-M_PI, M_PI);
        const Eigen::Vector3d p = rp.point_m + Eigen::Vector3d(d * std::cos(a), d * std::sin(a), 0.0);
        if (!world->FloorHeight(p.x(), p.y()) || Clearance(*world, p.x(), p.y()) < ex.leave_clearance_m) continue;
        leave.base_goal = {p.x(), p.y(), rng.Uniform(-M_PI, M_PI)};
        leave.goal_position_tolerance_m = ex.leave_tolerance_m;
        leave.goal_yaw_tolerance_rad = M_PI;
        found = true;
      }
      if (!found) throw std::runtime_error("experiment: no free start pose near location " + loc);
      mgr.AddTask(leave);
      task_interface::TaskSpec spec;
      spec.id = "run" + std::to_string(k) + "/" + loc;
      spec.type = "mark";
      spec.location = loc;
      spec.group = ex.group;
      spec.component = rp.component;
      spec.lateral_reference = rp.lateral_reference;
      // This run's dot of the location's pattern.
      const int row = dot / ex.pattern.cols, col = dot % ex.pattern.cols;
      Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(rp.normal.normalized()).normalized();
      if (!rp.lateral_reference.empty() &&
          along.dot(s.site.model.ComponentCentroid(s.site.model.ComponentIndex(rp.lateral_reference)) - rp.point_m) < 0)
        along = -along;
      spec.position_m = rp.point_m + (col - 0.5 * (ex.pattern.cols - 1)) * ex.pattern.spacing_m * along +
                        (0.5 * (ex.pattern.rows - 1) - row) * ex.pattern.spacing_m * Eigen::Vector3d::UnitZ();
      add_spec(spec);
    }
  }

  GroundTruthRecorder gt(sim, log_dir);
  MotionMetrics motion(sim, robot, s.stack.mpc);
  ManagerComponent mc(mgr, s.mission.operator_commands);
  // The live operator endpoint: after the manager's step in each cycle, so a
  // command acts at the next one.
  std::unique_ptr<OperatorLink> link;
  if (s.operator_link) {
    link = std::make_unique<OperatorLink>(*s.operator_link, mgr, ti, source, s.site.reference_points);
    spdlog::info("{}: operator endpoint (rosbridge v2) on ws://{}:{}", s.name, s.operator_link->server.host, link->port());
  }
  LockstepExecutor exec(sim);
  if (estimator) {
    exec.Add("estimator", estimator.get(), 0.01);
    est_metrics = std::make_unique<EstimatorMetrics>(sim, estimator->node(), s.metrics, log_dir);
    exec.Add("estimator_metrics", est_metrics.get(), 0.02);
  }
  exec.Add("manager", &mc, s.stack.manager.cycle_s);
  if (link) exec.Add("operator_link", link.get(), s.stack.manager.cycle_s);
  exec.Add("motion_metrics", &motion, 0.02);
  exec.Add("ground_truth", &gt, 1.0 / s.record.ground_truth_rate_hz);

  // Per-task ground truth taken when a task ends: the true tool error of a reach.
  std::vector<json> truth_at_end(mgr.tasks().size());
  std::vector<bool> seen(mgr.tasks().size(), false);
  // The true base position when a task's HAL result appeared (the base stands
  // still while HAL runs), to score that result; re-taken if HAL runs again.
  std::vector<std::optional<Eigen::Vector3d>> hal_estimate(mgr.tasks().size()), hal_truth(mgr.tasks().size());
  std::string status = "ok";
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t done_reported = 0;
  // Plan view: the true base path per task, every path_period_s.
  constexpr double kPathPeriodS = 0.25;
  json paths = json::array();
  // The bare base (no margin): what the robot must not touch.
  planning::FootprintParams footprint = s.stack.manager.navigation.planner.footprint;
  footprint.margin_m = 0.0;
  double base_clearance_m = 1e9;
  json base_clearance_at = nullptr;
  json plans = json::array();
  std::uint64_t plan_id = 0;
  std::string path_label;
  double next_path_t = 0.0;
  Renders renders(s, sim, opt.out_dir, opt.render);
  json images = json::array();
  std::set<std::string> rendered_locations;
  constexpr int kMapSnapshots = 4;
  int map_snapshots = 0;
  exec.RunUntil(s.duration_s, [&]() {
    if (sim.Now() >= next_path_t) {
      next_path_t += kPathPeriodS;
      const double clearance_m = BaseClearance(*world, sim.Truth(), sim.Now(), footprint);
      std::string label;
      for (const auto& t : mgr.tasks())
        if (t.status == manager::TaskStatus::kActive) label = t.id;
      if (clearance_m < base_clearance_m) {   // where the closest call was, to find it in the paths
        base_clearance_m = clearance_m;
        const Eigen::Vector3d p = sim.Truth().T_building_base.translation();
        base_clearance_at = {{"t_s", sim.Now()}, {"task", label}, {"base_xy_m", {p.x(), p.y()}}};
      }
      const planning::Navigator& nav = mgr.navigator();
      if (nav.trajectory_id() != plan_id && !nav.trajectory().empty()) {   // each new base plan, by its waypoints
        plan_id = nav.trajectory_id();
        json waypoints = json::array();
        for (const auto& w : nav.trajectory().waypoints()) waypoints.push_back({w.x_m, w.y_m, w.yaw_rad});
        plans.push_back({{"label", label}, {"t_s", sim.Now()}, {"start_s", nav.trajectory().start_time_s()},
                         {"end_s", nav.trajectory().end_time_s()}, {"waypoints_xy_yaw", waypoints}});
      }
      if (!label.empty()) {
        if (label != path_label || paths.empty()) {
          paths.push_back({{"label", label}, {"xy_m", json::array()}});
          path_label = label;
        }
        const Eigen::Vector3d p = sim.Truth().T_building_base.translation();
        paths.back()["xy_m"].push_back({p.x(), p.y()});
      }
    }
    if (seen.size() < mgr.tasks().size()) {   // an operator submitted tasks
      seen.resize(mgr.tasks().size(), false);
      truth_at_end.resize(mgr.tasks().size());
      hal_estimate.resize(mgr.tasks().size());
      hal_truth.resize(mgr.tasks().size());
    }
    for (std::size_t i = 0; i < mgr.tasks().size(); ++i) {
      const auto& t = mgr.tasks()[i];
      if (t.hal_result && (!hal_estimate[i] || *hal_estimate[i] != t.hal_result->T_building_base.p)) {
        hal_estimate[i] = t.hal_result->T_building_base.p;
        hal_truth[i] = sim.Truth().T_building_base.translation();
      }
      const bool ended = t.status == manager::TaskStatus::kDone || t.status == manager::TaskStatus::kFailed ||
                         t.status == manager::TaskStatus::kSkipped;
      if (!ended || seen[i]) continue;
      seen[i] = true;
      const sim::GroundTruth g = sim.Truth();
      json e = {{"t_s", sim.Now()}, {"base_pose", {g.T_building_base.translation().x(), g.T_building_base.translation().y(),
                                                  std::atan2(g.T_building_base.linear()(1, 0), g.T_building_base.linear()(0, 0))}}};
      if (t.T_building_tool_goal) {
        const common::Rigidd goal = *t.T_building_tool_goal;
        e["ee_error_m"] = (g.T_building_ee.translation() - goal.p).norm();
        e["ee_error_deg"] = Eigen::AngleAxisd(goal.R.transpose() * g.T_building_ee.linear()).angle() * 180 / M_PI;
      }
      truth_at_end[i] = e;
      ++done_reported;
      // Why a task failed is often in the map: a snapshot of the first few.
      if (t.status == manager::TaskStatus::kFailed && map_snapshots < kMapSnapshots && opt.render) {
        const auto est = source(sim.Now());
        if (est) {
          const planning::Pose2 at{est->T_building_base.p.x(), est->T_building_base.p.y(),
                                   std::atan2(est->T_building_base.R(1, 0), est->T_building_base.R(0, 0))};
          std::string name = "map_" + t.id;
          std::replace(name.begin(), name.end(), '/', '_');
          // A building task: around the place in front of it (where its base pose is).
          Eigen::Vector2d centre(at.x_m, at.y_m);
          if (t.type != manager::TaskType::kNavigate)
            centre = (t.geometry.point_m + t.geometry.wall_normal.normalized()).head<2>();
          try {
            render::WritePng(MapSnapshot(*mgr.navigator().map().Grid(), centre, at,
                                         s.stack.manager.navigation.planner.footprint, 3.0),
                             opt.out_dir + "/" + name + ".png");
            images.push_back({{"file", name + ".png"},
                              {"caption", "The navigation map around the robot when " + t.id + " failed (" + t.reason +
                                              "): obstacle cells black, the bare base red, its margin orange"}});
            ++map_snapshots;
          } catch (const std::exception& ex) {
            spdlog::warn("{}: map snapshot: {}", s.name, ex.what());
          }
        }
      }
      // The robot at each location, once: at the end of its first mark there.
      if (t.type == manager::TaskType::kMark && t.status == manager::TaskStatus::kDone &&
          rendered_locations.insert(t.location).second) {
        const std::string name = "task_" + (t.location.empty() ? t.id : t.location);
        const std::size_t before = renders.written().size();
        renders.Shot(name, RobotAtTaskView(g), renders.DotDecorations());
        if (renders.written().size() > before)
          images.push_back({{"file", name + ".png"}, {"caption", "Waco after its first dot at " + t.location + " (" + t.id + ")"}});
      }
      if (opt.progress) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        const double left = done_reported < mgr.tasks().size()
                                ? wall / done_reported * (mgr.tasks().size() - done_reported)
                                : 0.0;
        spdlog::info("{}: task {} {} ({} of {} handled, t = {:.0f} s simulated, about {:.0f} s left){}", s.name, t.id,
                     task_interface::ToString(t.status), done_reported, mgr.tasks().size(), sim.Now(), left,
                     t.reason.empty() ? "" : ": " + t.reason);
      }
    }
    if (sim.mujoco_warnings() > 0) {
      status = "sim_error";
      return true;
    }
    return s.mission.stop_when_done && mgr.Done();
  });
  rec.Flush();
  // The dot pattern at each location, at the end (every dot placed there).
  for (const auto& [name, rp] : s.site.reference_points) {
    bool any = false;
    for (const auto& d : sim.dots()) any = any || (d.p_building_m - rp.point_m).norm() < 0.5;
    if (!any) continue;
    const std::string file = "dots_" + name;
    const std::size_t before = renders.written().size();
    renders.Shot(file, DotPatternView(rp.point_m, rp.normal), renders.DotDecorations());
    if (renders.written().size() > before)
      images.push_back({{"file", file + ".png"}, {"caption", "The dots at " + name + " on the as-built wall (ground truth)"}});
  }
  r["paths"] = paths;
  r["plans"] = plans;
  r["site"] = SiteOutline(s.site.model);
  r["images"] = images;
  r["render_wall_time_s"] = renders.seconds();
  if (!renders.errors().empty()) r["render_errors"] = renders.errors();

  // Tasks and dots.
  json task_list = json::array(), dots_json = json::array();
  const auto& dots = sim.dots();
  int goals_total = 0, goals_reached = 0, failed = 0;
  json reach_errors = json::array();
  for (std::size_t i = 0; i < mgr.tasks().size(); ++i) {
    const auto& t = mgr.tasks()[i];
    json tj = {{"id", t.id},
               {"type", manager::ToString(t.type)},
               {"status", task_interface::ToString(t.status)},
               {"reason", t.reason},
               {"location", t.location},
               {"group", t.group},
               {"t_start_s", t.t_start_s},
               {"t_end_s", t.t_end_s}};
    if (!truth_at_end[i].is_null()) tj["truth_at_end"] = truth_at_end[i];
    if (t.reach_error_m >= 0) {
      tj["estimated_reach_error_m"] = t.reach_error_m;
      tj["estimated_reach_error_deg"] = t.reach_error_rad * 180 / M_PI;
    }
    if (t.type == manager::TaskType::kNavigate) {
      ++goals_total;
      goals_reached += t.status == manager::TaskStatus::kDone;
    }
    if (t.type == manager::TaskType::kReach && !truth_at_end[i].is_null() && truth_at_end[i].contains("ee_error_m"))
      reach_errors.push_back(truth_at_end[i]);
    if (t.status == manager::TaskStatus::kFailed) ++failed;
    if (t.hal_result && hal_truth[i])
      tj["hal"] = HalJson(*t.hal_result, t.hal_result->T_building_base.p - t.hal_result->correction_m, *hal_truth[i]);
    const json meta = {{"task", t.id}, {"location", t.location}, {"group", t.group}};
    for (const auto& m : t.marks) dots_json.push_back(MarkResult(m, DotOfMark(dots, m), t.geometry, meta));
    task_list.push_back(tj);
  }
  json stray = json::array();
  for (const auto& d : dots) {
    bool owned = false;
    for (const auto& t : mgr.tasks())
      for (const auto& m : t.marks) owned = owned || InMarkWindow(d, m);
    if (!owned) stray.push_back({{"t_s", d.t_s}, {"xyz_m", Vec(d.p_building_m)}, {"component", d.component}});
  }
  r["stray_dots"] = stray;
  r["task_status"] = task_list;
  r["tasks_rejected"] = rejected;
  r["tasks"] = dots_json;
  const int missing = SummarizeTasks(dots_json, s.site, r);

  // Navigation and motion figures.
  // The simulator's probe (when enabled) measures every body; the ray probe the base.
  double min_clear = base_clearance_m, arm_min_clear = 1e9;
  for (const auto& [body, d] : sim.min_clearance_m()) {
    const bool arm = body.rfind("arm_link_", 0) == 0 || body.rfind("lds_", 0) == 0 || body.rfind("marker", 0) == 0 ||
                     body == "flange" || body == "tool_body" || body == "ee";
    (arm ? arm_min_clear : min_clear) = std::min(arm ? arm_min_clear : min_clear, d);
  }
  const auto& st = mgr.stats();
  r["navigation"] = {{"goals", goals_total},
                     {"goals_reached", goals_reached},
                     {"collisions", sim.contacts().size()},
                     {"min_clearance_m", min_clear},
                     {"min_clearance_source", "base: rays at 0.12/0.35/0.6 m every 0.25 s against the as-built world"},
                     {"base_min_clearance_at", base_clearance_at},
                     {"replans", st.replans},
                     {"planning_time_ms", Stats(st.planning_ms)},
                     {"map_updates", st.map_updates},
                     {"map_update_ms", Stats(st.map_update_ms)},
                     {"distance_travelled_m", gt.distance_travelled_m()}};
  json mpc = {{"solve_time_ms", Stats(mgr.motion().solve_ms())},
              {"solve_cpu_time_ms", Stats(mgr.motion().solve_cpu_ms())},
              {"controller_step_us", Stats(mgr.motion().controller_us())},
              {"motion", motion.Summary()}};
  if (!reach_errors.empty()) {
    mpc["final_ee_error_m"] = reach_errors.back()["ee_error_m"];
    mpc["final_ee_error_deg"] = reach_errors.back()["ee_error_deg"];
  }
  r["mpc"] = mpc;
  if (est_metrics) r["estimator"] = est_metrics->Summary();
  if (link) r["operator_link"] = link->Stats();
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
  if (status == "ok") {
    if (!contacts.empty()) status = "collision";
    else if (!mgr.Done()) status = "incomplete";
    else if (failed > 0 || !rejected.empty()) status = "tasks_failed";
    else if (missing > 0) status = "dots_missing";
  }
  return status;
}

}  // namespace waco::runner
