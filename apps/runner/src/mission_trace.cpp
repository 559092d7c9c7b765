#include "mission_trace.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "waco/common/geometry.hpp"
#include "waco/render/offscreen.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

// The true base path and plans are sampled this often (simulated s).
constexpr double kPathPeriodS = 0.25;
// Map snapshots of failed tasks: at most this many per run, this far around the robot (m).
constexpr int kMapSnapshots = 4;
constexpr double kMapSnapshotHalfM = 3.0;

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

// A view of the robot at its task: from behind and above its base, the wall in
// front of it.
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

// The plan view's walls: the xy outline of every piece of every component that
// is not a floor or ceiling, as its bounding rectangle (the shipped site is
// boxes; a slanted piece is drawn by its bounds).
json SiteOutline(const common::BuildingModel& model) {
  json walls = json::array();
  const auto& V = model.vertices();
  for (std::size_t c = 0; c < model.components().size(); ++c) {
    const auto kind = model.components()[c].kind;
    using K = common::ComponentKind;
    if (kind == K::kFloor || kind == K::kCeiling || kind == K::kRoof || kind == K::kCovering || kind == K::kSpace)
      continue;   // the plan shows what stands on the floor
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

}  // namespace

MissionTrace::MissionTrace(const Scenario& s, const RunOptions& opt, const TruthView& sim,
                           const manager::Manager& mgr, manager::EstimateSource estimate)
    : s_(s),
      opt_(opt),
      sim_(sim),
      mgr_(mgr),
      estimate_(std::move(estimate)),
      bare_footprint_(s.stack.manager.navigation.planner.footprint),
      wall0_(std::chrono::steady_clock::now()),
      tasks_(mgr.tasks().size()),
      renders_(s, sim, opt.out_dir, opt.render) {
  bare_footprint_.margin_m = 0.0;
}

void MissionTrace::Tick() {
  if (sim_.Now() >= next_path_t_) SamplePath();
  if (tasks_.size() < mgr_.tasks().size()) tasks_.resize(mgr_.tasks().size());   // an operator submitted tasks
  for (std::size_t i = 0; i < mgr_.tasks().size(); ++i) {
    const auto& t = mgr_.tasks()[i];
    TaskTruth& truth = tasks_[i];
    // The base stands still while HAL runs: the truth when its result appears
    // scores it (re-taken if HAL runs again).
    if (t.hal_result && (!truth.hal_estimate || *truth.hal_estimate != t.hal_result->T_building_base.p)) {
      truth.hal_estimate = t.hal_result->T_building_base.p;
      truth.hal_truth = sim_.Truth().T_building_base.translation();
    }
    if (!task_interface::IsFinal(t.status) || truth.ended) continue;
    truth.ended = true;
    TaskEnded(t, truth);
  }
}

void MissionTrace::SamplePath() {
  next_path_t_ += kPathPeriodS;
  const double clearance_m = BaseClearance(sim_.world(), sim_.Truth(), sim_.Now(), bare_footprint_);
  std::string label;
  for (const auto& t : mgr_.tasks())
    if (t.status == manager::TaskStatus::kActive) label = t.id;
  if (clearance_m < base_clearance_m_) {   // where the closest call was, to find it in the paths
    base_clearance_m_ = clearance_m;
    const Eigen::Vector3d p = sim_.Truth().T_building_base.translation();
    base_clearance_at_ = {{"t_s", sim_.Now()}, {"task", label}, {"base_xy_m", {p.x(), p.y()}}};
  }
  RecordPlan(label);
  if (label.empty()) return;
  if (label != path_label_ || paths_.empty()) {
    paths_.push_back({{"label", label}, {"xy_m", json::array()}});
    path_label_ = label;
  }
  const Eigen::Vector3d p = sim_.Truth().T_building_base.translation();
  paths_.back()["xy_m"].push_back({p.x(), p.y()});
}

// Each new base plan, by its waypoints.
void MissionTrace::RecordPlan(const std::string& label) {
  const planning::Navigator& nav = mgr_.navigator();
  if (nav.trajectory_id() == plan_id_ || nav.trajectory().empty()) return;
  plan_id_ = nav.trajectory_id();
  json waypoints = json::array();
  for (const auto& w : nav.trajectory().waypoints()) waypoints.push_back({w.x_m, w.y_m, w.yaw_rad});
  plans_.push_back({{"label", label}, {"t_s", sim_.Now()}, {"start_s", nav.trajectory().start_time_s()},
                    {"end_s", nav.trajectory().end_time_s()}, {"waypoints_xy_yaw", waypoints}});
}

void MissionTrace::TaskEnded(const manager::ManagedTask& t, TaskTruth& truth) {
  const sim::GroundTruth g = sim_.Truth();
  const Eigen::Vector3d p = g.T_building_base.translation();
  json e = {{"t_s", sim_.Now()}, {"base_pose", {p.x(), p.y(), common::YawOf(g.T_building_base.linear())}}};
  if (t.T_building_tool_goal) {
    const common::Rigidd goal = *t.T_building_tool_goal;
    e["ee_error_m"] = (g.T_building_ee.translation() - goal.p).norm();
    e["ee_error_deg"] = Eigen::AngleAxisd(goal.R.transpose() * g.T_building_ee.linear()).angle() * 180 / M_PI;
  }
  truth.truth_at_end = e;
  ++ended_;
  // Why a task failed is often in the map: a snapshot of the first few.
  if (t.status == manager::TaskStatus::kFailed && map_snapshots_ < kMapSnapshots && opt_.render) SnapshotMap(t);
  // The robot at each location, once: at the end of its first mark there.
  if (t.type == manager::TaskType::kMark && t.status == manager::TaskStatus::kDone &&
      rendered_locations_.insert(t.location).second)
    RenderTask(t, g);
  if (opt_.progress) LogProgress(t);
}

void MissionTrace::SnapshotMap(const manager::ManagedTask& t) {
  const auto est = estimate_(sim_.Now());
  if (!est) return;
  const planning::Pose2 at{est->T_building_base.p.x(), est->T_building_base.p.y(), common::YawOf(est->T_building_base.R)};
  std::string name = "map_" + t.id;
  std::replace(name.begin(), name.end(), '/', '_');
  // A building task: around the place in front of it (where its base pose is).
  Eigen::Vector2d centre(at.x_m, at.y_m);
  if (t.type != manager::TaskType::kNavigate) centre = (t.geometry.point_m + t.geometry.wall_normal.normalized()).head<2>();
  try {
    render::WritePng(MapSnapshot(*mgr_.navigator().map().Grid(), centre, at, s_.stack.manager.navigation.planner.footprint,
                                 kMapSnapshotHalfM),
                     opt_.out_dir + "/" + name + ".png");
    images_.push_back({{"file", name + ".png"},
                       {"caption", "The navigation map around the robot when " + t.id + " failed (" + t.reason +
                                       "): obstacle cells black, the bare base red, its margin orange"}});
    ++map_snapshots_;
  } catch (const std::exception& ex) {
    spdlog::warn("{}: map snapshot: {}", s_.name, ex.what());
  }
}

void MissionTrace::RenderTask(const manager::ManagedTask& t, const sim::GroundTruth& g) {
  const std::string name = "task_" + (t.location.empty() ? t.id : t.location);
  const std::size_t before = renders_.written().size();
  renders_.Shot(name, renders_.KeepInView(RobotAtTaskView(g)), renders_.DotDecorations());
  if (renders_.written().size() > before)
    images_.push_back({{"file", name + ".png"}, {"caption", "Waco after its first dot at " + t.location + " (" + t.id + ")"}});
}

void MissionTrace::LogProgress(const manager::ManagedTask& t) const {
  const std::size_t n = mgr_.tasks().size();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  const double left = ended_ < n ? wall / ended_ * (n - ended_) : 0.0;
  spdlog::info("{}: task {} {} ({} of {} handled, t = {:.0f} s simulated, about {:.0f} s left){}", s_.name, t.id,
               task_interface::ToString(t.status), ended_, n, sim_.Now(), left, t.reason.empty() ? "" : ": " + t.reason);
}

void MissionTrace::RenderDotPatterns() {
  for (const auto& [name, rp] : s_.site.reference_points) {
    bool any = false;
    for (const auto& d : sim_.dots()) any = any || (d.p_building_m - rp.point_m).norm() < 0.5;
    if (!any) continue;
    const std::string file = "dots_" + name;
    const std::size_t before = renders_.written().size();
    renders_.Shot(file, DotPatternView(rp.point_m, rp.normal), renders_.DotDecorations());
    if (renders_.written().size() > before)
      images_.push_back({{"file", file + ".png"}, {"caption", "The dots at " + name + " on the as-built wall (ground truth)"}});
  }
}

void MissionTrace::RenderEnd() {
  const std::size_t before = renders_.written().size();
  renders_.EndPictures(sim_.Truth());
  for (std::size_t i = before; i < renders_.written().size(); ++i) {
    const std::string& file = renders_.written()[i];
    images_.push_back({{"file", file},
                       {"caption", file == "overview.png"
                                       ? "The site at the end of the mission (storeys above the robot's cut away)"
                                       : "Waco at the end of the mission"}});
  }
}

void MissionTrace::WriteTo(json& r) const {
  r["paths"] = paths_;
  r["plans"] = plans_;
  r["site"] = SiteOutline(s_.stack_model);
  r["images"] = images_;
  r["render_wall_time_s"] = renders_.seconds();
  if (!renders_.errors().empty()) r["render_errors"] = renders_.errors();
}

}  // namespace waco::runner
