#include "waco/planning/navigator.hpp"

#include "waco/concurrency/background_worker.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/common/profile.hpp"

namespace waco::planning {

void NavigatorParams::Validate() const {
  map.Validate();
  planner.Validate();
  if (map_update_every_n_scans < 1 || map_update_every_n_scans > 1000)
    throw std::invalid_argument("map_update_every_n_scans must be in 1..1000");
  common::RequireInRange(sample_period_s, 1e-3, 1.0, "sample_period_s");
  common::RequireNonNegative(blocked_retry_period_s, "blocked_retry_period_s");
  common::RequireInRange(max_goal_beyond_map_m, 0.0, 1e4, "max_goal_beyond_map_m");
}

const char* ToString(NavStatus s) {
  switch (s) {
    case NavStatus::kIdle: return "idle";
    case NavStatus::kFollowing: return "following";
    case NavStatus::kArrived: return "arrived";
    case NavStatus::kNoPath: return "no_path";
    case NavStatus::kInvalidStart: return "invalid_start";
    case NavStatus::kInvalidGoal: return "invalid_goal";
  }
  return "?";
}

namespace {
const NavigatorParams& Validated(const NavigatorParams& p) {
  p.Validate();
  return p;
}
NavStatus FromPlan(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved: return NavStatus::kFollowing;
    case PlanStatus::kNoPath: return NavStatus::kNoPath;
    case PlanStatus::kInvalidStart: return NavStatus::kInvalidStart;
    case PlanStatus::kInvalidGoal: return NavStatus::kInvalidGoal;
  }
  return NavStatus::kNoPath;
}
}  // namespace

Navigator::Navigator(const NavigatorParams& params, const common::BuildingModel* model)
    : params_(Validated(params)),
      map_(params.map, model),
      planner_(params.planner),
      doors_(model ? DoorsOf(*model) : std::vector<Door>{}) {}

std::string Navigator::GoalBeyondMap(const Pose2& start) const {
  const std::shared_ptr<const ObstacleGrid> grid = map_.Grid();
  Eigen::AlignedBox2d known(Eigen::Vector2d(start.x_m, start.y_m));   // where the robot is, and the map
  if (grid->nx() > 0 && grid->ny() > 0) known.extend(grid->Bounds());
  const Eigen::Vector2d goal(goal_->pose.x_m, goal_->pose.y_m);
  if (!goal.allFinite()) return {};   // the planner refuses it as invalid
  const double beyond_m = known.exteriorDistance(goal);
  if (beyond_m <= params_.max_goal_beyond_map_m) return {};
  std::ostringstream m;
  m << "goal (" << goal.x() << ", " << goal.y() << ") lies " << beyond_m << " m outside the known map (limit "
    << params_.max_goal_beyond_map_m << " m, max_goal_beyond_map_m)";
  return m.str();
}

namespace {
namespace profile = common::profile;
const profile::Section kPlan("planner.plan");
const profile::Section kInsert("map.insert_scan");
const profile::Section kClearFootprint("map.clear_footprint");
const profile::Section kWaitMap("wait.map_update");
const profile::Section kOnMap("navigator.on_map_update");
}  // namespace

PlanResult Navigator::PlanFrom(const Pose2& start, double t_s) {
  last_attempt_s_ = t_s;
  std::string far = GoalBeyondMap(start);
  PlanResult r;
  if (far.empty()) {
    profile::Scope plan(kPlan);
    r = planner_.Plan(map_.Grid(), start, *goal_);
  }
  else r.status = PlanStatus::kInvalidGoal;   // nothing planned: it costs no planning time
  escape_end_ = 0;
  if (r.status == PlanStatus::kSolved) {
    trajectory_ = TimeParameterize(r.path, params_.planner.limits, params_.planner.allow_reverse, t_s,
                                   params_.sample_period_s);
    // An escape (the start inside the margin) is invalid with the margin by
    // design: its samples are checked with the bare base later, or every
    // sweep would re-plan it.
    const FootprintChecker checker(map_.Grid(), params_.planner.footprint);
    const auto& smp = trajectory_.samples();
    while (escape_end_ < smp.size() && !checker.IsValid(smp[escape_end_].pose())) ++escape_end_;
  } else {
    trajectory_ = BaseTrajectory();
  }
  no_path_reason_ = std::move(far);
  if (r.status == PlanStatus::kNoPath)
    no_path_reason_ = ExplainNoPath(*map_.Grid(), params_.planner.footprint, start,
                                    Eigen::Vector2d(goal_->pose.x_m, goal_->pose.y_m), goal_->position_tolerance_m, doors_);
  ++trajectory_id_;
  progress_ = 0;
  status_ = FromPlan(r.status);
  last_plan_ = r;
  return r;
}

NavStatus Navigator::SetGoal(const GoalRegion& goal, const Pose2& T_building_base, double t_s) {
  Join();
  goal_ = goal;
  PlanFrom(T_building_base, t_s);
  return status_;
}

void Navigator::ClearGoal() {
  Join();
  goal_.reset();
  escape_end_ = 0;
  trajectory_ = BaseTrajectory();
  ++trajectory_id_;
  progress_ = 0;
  status_ = NavStatus::kIdle;
}

void Navigator::UpdateProgress(const Pose2& pose) {
  // The nearest sample ahead (position, and yaw for turns in place), searched
  // forward over the next 20 s of trajectory: progress never goes back.
  const auto& s = trajectory_.samples();
  if (s.empty()) return;
  const std::size_t end = std::min(s.size(), progress_ + static_cast<std::size_t>(20.0 / params_.sample_period_s) + 1);
  double best = 1e300;
  std::size_t best_i = progress_;
  for (std::size_t i = progress_; i < end; ++i) {
    const double d = std::hypot(s[i].x_m - pose.x_m, s[i].y_m - pose.y_m) +
                     0.3 * std::abs(common::WrapAngle(s[i].yaw_rad - pose.yaw_rad));
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  progress_ = best_i;
}

Navigator::~Navigator() { Join(); }

void Navigator::Join() const {
  if (!pending_.valid()) return;
  profile::Scope wait(kWaitMap);
  joined_ = pending_.get();
}

Navigator::Inserted Navigator::Insert(const common::Rigidd& T_building_lidar,
                                      const std::vector<Eigen::Vector3f>& points_lidar, const Pose2& T_building_base) {
  Inserted r;
  {
    profile::Scope insert(kInsert);
    r.scan = map_.InsertScan(T_building_lidar, points_lidar);
  }
  if (params_.clear_own_footprint) {
    profile::Scope clear(kClearFootprint);
    r.footprint_cleared = map_.ClearFootprint(T_building_base, params_.planner.footprint.Bare());
  }
  return r;
}

NavUpdate Navigator::OnScan(const common::Rigidd& T_building_lidar, const std::vector<Eigen::Vector3f>& points_lidar,
                            const Pose2& T_building_base, double t_s) {
  // Called once: the copy is handed on, not copied again.
  return OnScan(T_building_lidar, PointSource([pts = points_lidar]() mutable { return std::move(pts); }),
                T_building_base, t_s);
}

NavUpdate Navigator::OnScan(const common::Rigidd& T_building_lidar, PointSource points_lidar,
                            const Pose2& T_building_base, double t_s) {
  const bool insert = scans_seen_++ % params_.map_update_every_n_scans == 0;
  if (!params_.pipeline_map_updates) {
    if (!insert) {
      NavUpdate u;
      u.status = status_;
      return u;
    }
    const Inserted ins = Insert(T_building_lidar, points_lidar(), T_building_base);
    NavUpdate u = OnMapUpdated(T_building_base, t_s);
    u.map_updated = ins.scan.status == ScanInsertStatus::kInserted;
    u.scan = ins.scan;
    u.footprint_cleared = ins.footprint_cleared;
    return u;
  }
  // Pipelined: report the previous sweep's insertion, then start this one.
  Join();
  NavUpdate u;
  u.status = status_;
  if (joined_) {
    const Inserted prev = *joined_;
    joined_.reset();
    u = OnMapUpdated(T_building_base, t_s);
    u.map_updated = prev.scan.status == ScanInsertStatus::kInserted;
    u.scan = prev.scan;
    u.footprint_cleared = prev.footprint_cleared;
  }
  if (insert)
    pending_ = concurrency::BackgroundWorker::Shared().Submit(
        [this, T_building_lidar, points_lidar = std::move(points_lidar), T_building_base] {
          return Insert(T_building_lidar, points_lidar(), T_building_base);
        });
  return u;
}

NavUpdate Navigator::OnMapUpdated(const Pose2& pose, double t_s) {
  Join();
  profile::Scope scope(kOnMap);
  NavUpdate u;
  if (goal_) {
    if (status_ == NavStatus::kFollowing) {
      UpdateProgress(pose);
      const FootprintChecker checker(map_.Grid(), params_.planner.footprint);
      u.collision_index = FirstCollision(checker, trajectory_, std::max(progress_, escape_end_));
      if (progress_ < escape_end_) {
        // The escape: the bare base, allowed the planner's overlap (what it was planned with).
        const FootprintChecker lenient(map_.Grid(), params_.planner.footprint.Bare(params_.planner.max_escape_overlap_m));
        for (std::size_t i = progress_; i < escape_end_; ++i)
          if (!lenient.IsValid(trajectory_.samples()[i].pose())) {
            u.collision_index = static_cast<long>(i);
            break;
          }
      }
      if (u.collision_index >= 0) {
        u.plan = PlanFrom(pose, t_s);
        u.replanned = true;
        ++replans_;
      } else if (goal_->Contains(pose)) {
        // Arrived when the rest of the trajectory lies in the goal region too (the
        // last samples of a stop are millimetres apart: "the last one" is arbitrary).
        bool rest_inside = true;
        for (std::size_t i = progress_; i < trajectory_.samples().size() && rest_inside; ++i)
          rest_inside = goal_->Contains(trajectory_.samples()[i].pose());
        if (rest_inside) status_ = NavStatus::kArrived;
      }
    } else if ((status_ == NavStatus::kNoPath || status_ == NavStatus::kInvalidStart) &&
               t_s - last_attempt_s_ >= params_.blocked_retry_period_s) {
      u.plan = PlanFrom(pose, t_s);
      u.replanned = true;
      ++replans_;
    }
  }
  u.status = status_;
  return u;
}

}  // namespace waco::planning
