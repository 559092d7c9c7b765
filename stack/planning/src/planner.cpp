#include "waco/planning/planner.hpp"

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/common/random.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace waco::planning {

void BaseLimits::Validate() const {
  common::RequireInRange(v_max_mps, 0.01, 5.0, "v_max_mps");
  common::RequireInRange(a_max_mps2, 0.01, 20.0, "a_max_mps2");
  common::RequireInRange(omega_max_radps, 0.01, 10.0, "omega_max_radps");
  common::RequireInRange(alpha_max_radps2, 0.01, 50.0, "alpha_max_radps2");
}

bool GoalRegion::Contains(const Pose2& p) const {
  return std::hypot(p.x_m - pose.x_m, p.y_m - pose.y_m) <= position_tolerance_m + 1e-9 &&
         std::abs(common::WrapAngle(p.yaw_rad - pose.yaw_rad)) <= yaw_tolerance_rad + 1e-9;
}

void PlannerParams::Validate() const {
  footprint.Validate();
  limits.Validate();
  common::RequireInRange(time_limit_s, 1e-3, 600.0, "time_limit_s");
  common::RequireNonNegative(optimize_after_first_s, "optimize_after_first_s");
  common::RequireInRange(range_m, 0.05, 1000.0, "range_m");
  common::RequireInRange(goal_bias, 0.0, 1.0, "goal_bias");
  common::RequireInRange(rewire_factor, 1.0, 10.0, "rewire_factor");
  common::RequireInRange(collision_step_m, 1e-3, 0.5, "collision_step_m");
  common::RequireInRange(bounds_margin_m, 0.0, 1000.0, "bounds_margin_m");
  if (simplify_rounds < 0 || simplify_rounds > 100) throw std::invalid_argument("simplify_rounds must be in 0..100");
  common::RequireNonNegative(max_escape_m, "max_escape_m");
  common::RequireNonNegative(max_escape_turn_rad, "max_escape_turn_rad");
  common::RequirePositive(escape_turn_step_rad, "escape_turn_step_rad");
  common::RequireInRange(max_escape_overlap_m, 0.0, 0.1, "max_escape_overlap_m");
  common::RequireInRange(escape_clearance_m, 0.0, 0.5, "escape_clearance_m");
  if (first_solution_iterations < 0) throw std::invalid_argument("first_solution_iterations must be >= 0");
  if (optimize_after_first_iterations < 0)
    throw std::invalid_argument("optimize_after_first_iterations must be >= 0");
}

const char* ToString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved: return "solved";
    case PlanStatus::kNoPath: return "no_path";
    case PlanStatus::kInvalidStart: return "invalid_start";
    case PlanStatus::kInvalidGoal: return "invalid_goal";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;

using common::WrapHeading;

// OMPL's SO(2) yaw lies in [-pi, pi) (SO2StateSpace::distance asserts it: a
// half turn of +pi aborts), ours in (-pi, pi]: a half turn is stored as -pi
// and read back as +pi.
Pose2 PoseOf(const ob::State* s) {
  const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  return {se2->getX(), se2->getY(), WrapHeading(se2->getYaw())};
}
void SetState(ob::State* s, const Pose2& p) {
  auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  se2->setXY(p.x_m, p.y_m);
  const double yaw = WrapHeading(p.yaw_rad);
  se2->setYaw(yaw < M_PI ? yaw : -M_PI);
}
bool IsFinite(const Pose2& p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad); }
std::uint_fast32_t OmplSeed(std::uint64_t s) { return static_cast<std::uint_fast32_t>((s ^ (s >> 32)) & 0xFFFFFFFFu) | 1u; }

double TravelTime(const Pose2& a, const Pose2& b, const BaseLimits& lim, bool allow_reverse) {
  const TurnDriveTurn m = Decompose(a, b, allow_reverse);
  return std::abs(m.distance_m) / lim.v_max_mps + m.TotalTurn() / lim.omega_max_radps;
}

class Validity final : public ob::StateValidityChecker {
 public:
  Validity(const ob::SpaceInformationPtr& si, const FootprintChecker& c) : ob::StateValidityChecker(si), c_(c) {}
  bool isValid(const ob::State* s) const override { return c_.IsValid(PoseOf(s)); }
  double clearance(const ob::State* s) const override { return c_.Clearance(PoseOf(s)); }

 private:
  const FootprintChecker& c_;
};

// Checks the turn-drive-turn motion between two states (not OMPL's sideways
// straight line in SE(2)).
class TurnDriveTurnValidator final : public ob::MotionValidator {
 public:
  TurnDriveTurnValidator(const ob::SpaceInformationPtr& si, const FootprintChecker& c, double step_m, bool reverse)
      : ob::MotionValidator(si), c_(c), step_m_(step_m), reverse_(reverse) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = c_.MotionValid(PoseOf(s1), PoseOf(s2), reverse_, step_m_);
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const Pose2 a = PoseOf(s1);
    const TurnDriveTurn m = Decompose(a, PoseOf(s2), reverse_);
    const double step_rad = step_m_ / c_.footprint().CircumscribedRadius();
    // Count the poses first, so that the last valid one gets its fraction.
    int total = 0;
    ForEachPoseOnMotion(a, m, step_m_, step_rad, [&](const Pose2&) { return ++total, true; });
    int i = 0;
    Pose2 last = a;
    const bool ok = ForEachPoseOnMotion(a, m, step_m_, step_rad, [&](const Pose2& p) {
      if (!c_.IsValid(p)) return false;
      last = p;
      ++i;
      return true;
    });
    if (!ok) {
      if (last_valid.first) SetState(last_valid.first, last);
      last_valid.second = total > 1 ? std::max(0, i - 1) / double(total - 1) : 0.0;
    }
    (ok ? valid_ : invalid_)++;
    return ok;
  }

 private:
  const FootprintChecker& c_;
  double step_m_;
  bool reverse_;
};

class TravelTimeObjective final : public ob::OptimizationObjective {
 public:
  TravelTimeObjective(const ob::SpaceInformationPtr& si, const BaseLimits& lim, bool reverse)
      : ob::OptimizationObjective(si), lim_(lim), reverse_(reverse) {
    description_ = "turn-drive-turn travel time";
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* a, const ob::State* b) const override {
    return ob::Cost(TravelTime(PoseOf(a), PoseOf(b), lim_, reverse_));
  }
  ob::Cost motionCostHeuristic(const ob::State* a, const ob::State* b) const override {
    const Pose2 p = PoseOf(a), q = PoseOf(b);
    return ob::Cost(std::hypot(q.x_m - p.x_m, q.y_m - p.y_m) / lim_.v_max_mps);
  }

 private:
  BaseLimits lim_;
  bool reverse_;
};

// Uniform SE(2) sampling from our own seeded stream.
class SeededSE2Sampler final : public ob::StateSampler {
 public:
  SeededSE2Sampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), stream_(seed) {}
  void sampleUniform(ob::State* s) override {
    const auto& b = space_->as<ob::SE2StateSpace>()->getBounds();
    SetState(s, {stream_.Uniform(b.low[0], b.high[0]), stream_.Uniform(b.low[1], b.high[1]), stream_.Uniform(-M_PI, M_PI)});
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    const auto& b = space_->as<ob::SE2StateSpace>()->getBounds();
    const Pose2 n = PoseOf(near);
    SetState(s, {std::clamp(n.x_m + stream_.Uniform(-d, d), b.low[0], b.high[0]),
                 std::clamp(n.y_m + stream_.Uniform(-d, d), b.low[1], b.high[1]),
                 common::WrapAngle(n.yaw_rad + stream_.Uniform(-d, d))});
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sigma) override {
    const auto& b = space_->as<ob::SE2StateSpace>()->getBounds();
    const Pose2 n = PoseOf(mean);
    SetState(s, {std::clamp(stream_.Normal(n.x_m, sigma), b.low[0], b.high[0]),
                 std::clamp(stream_.Normal(n.y_m, sigma), b.low[1], b.high[1]),
                 common::WrapAngle(stream_.Normal(n.yaw_rad, sigma))});
  }

 private:
  common::Rng stream_;
};

// The goal region, sampled for RRT*'s goal bias: the approach pose itself half
// of the time when it is valid, else a valid pose within the tolerances.
class PoseGoal final : public ob::GoalSampleableRegion {
 public:
  PoseGoal(const ob::SpaceInformationPtr& si, const planning::GoalRegion& g, const FootprintChecker& c, std::uint64_t seed)
      : ob::GoalSampleableRegion(si), g_(g), c_(c), stream_(seed) {
    setThreshold(1e-9);
    centre_valid_ = c_.IsValid(g_.pose);
    if (centre_valid_) valid_.push_back(g_.pose);
    for (int i = 0; i < 400 && valid_.size() < 16; ++i) {
      const Pose2 p = RandomInRegion();
      if (c_.IsValid(p)) valid_.push_back(p);
    }
  }
  bool AnyValid() const { return !valid_.empty(); }
  double distanceGoal(const ob::State* s) const override {
    const Pose2 p = PoseOf(s);
    const double dp = std::hypot(p.x_m - g_.pose.x_m, p.y_m - g_.pose.y_m);
    const double dy = std::abs(common::WrapAngle(p.yaw_rad - g_.pose.yaw_rad));
    return std::max(0.0, dp - g_.position_tolerance_m) + 0.5 * std::max(0.0, dy - g_.yaw_tolerance_rad);
  }
  void sampleGoal(ob::State* s) const override {
    if (centre_valid_ && stream_.Uniform() < 0.5) return SetState(s, g_.pose);
    for (int i = 0; i < 20; ++i) {
      const Pose2 p = RandomInRegion();
      if (c_.IsValid(p)) return SetState(s, p);
    }
    SetState(s, valid_[stream_.Below(valid_.size())]);
  }
  unsigned int maxSampleCount() const override { return valid_.empty() ? 0u : std::numeric_limits<unsigned>::max(); }

 private:
  Pose2 RandomInRegion() const {
    const double r = g_.position_tolerance_m * std::sqrt(stream_.Uniform()), a = stream_.Uniform(-M_PI, M_PI);
    return {g_.pose.x_m + r * std::cos(a), g_.pose.y_m + r * std::sin(a),
            common::WrapAngle(g_.pose.yaw_rad + stream_.Uniform(-g_.yaw_tolerance_rad, g_.yaw_tolerance_rad))};
  }
  planning::GoalRegion g_;
  const FootprintChecker& c_;
  mutable common::Rng stream_;
  bool centre_valid_ = false;
  std::vector<Pose2> valid_;
};

// OMPL keeps its random streams protected; these set them from our seeds.
class SeededRRTstar final : public og::RRTstar {
 public:
  SeededRRTstar(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::RRTstar(si) { rng_.setLocalSeed(OmplSeed(seed)); }
};
class SeededSimplifier final : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, const ob::GoalPtr& goal, const ob::OptimizationObjectivePtr& obj,
                   std::uint64_t seed)
      : og::PathSimplifier(si, goal, obj) {
    rng_.setLocalSeed(OmplSeed(seed));
  }
};

}  // namespace

bool GoalPossiblyReachable(const FootprintChecker& checker, const Pose2& start, const GoalRegion& goal,
                           const Eigen::AlignedBox2d& bounds_base) {
  const FootprintParams& fp = checker.footprint();
  const Eigen::Vector2d c = fp.Centre();
  const double res = checker.grid().resolution_m();
  const double half_diag = 0.5 * std::sqrt(2.0) * res;
  const double pass_distance = fp.InscribedRadius() - half_diag;
  // The footprint centre moves within the base bounds grown by |c|.
  Eigen::AlignedBox2d domain = bounds_base;
  domain.min().array() -= c.norm() + res;
  domain.max().array() += c.norm() + res;
  std::shared_ptr<const ObstacleGrid> g = checker.grid_ptr();
  if (g->nx() == 0 || g->ny() == 0) return true;   // nothing known: nothing in the way
  // Distances come from the grid; where the domain reaches beyond it (unknown,
  // free), a raster of the domain alone, aligned to the grid's cells, stands in.
  // Obstacles just outside the domain are then ignored, which only makes more
  // cells passable: the test stays a necessary condition.
  if (!g->Bounds().contains(domain)) {
    const int ox = static_cast<int>(std::floor((domain.min().x() - g->origin_m().x()) / res));
    const int oy = static_cast<int>(std::floor((domain.min().y() - g->origin_m().y()) / res));
    const int nx = static_cast<int>(std::ceil((domain.max().x() - g->origin_m().x()) / res)) - ox;
    const int ny = static_cast<int>(std::ceil((domain.max().y() - g->origin_m().y()) / res)) - oy;
    if (static_cast<double>(nx) * ny > 4e7) return true;   // a 16 km^2 domain: too big to judge here
    std::vector<std::uint8_t> cells(static_cast<std::size_t>(nx) * ny, 0);
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) cells[static_cast<std::size_t>(iy) * nx + ix] = g->Occupied(ix + ox, iy + oy);
    g = std::make_shared<const ObstacleGrid>(res, g->origin_m() + Eigen::Vector2d(ox * res, oy * res), nx, ny,
                                             std::move(cells));
  }
  const int ix0 = std::max(0, g->CellX(domain.min().x())), ix1 = std::min(g->nx() - 1, g->CellX(domain.max().x()));
  const int iy0 = std::max(0, g->CellY(domain.min().y())), iy1 = std::min(g->ny() - 1, g->CellY(domain.max().y()));
  auto centre_of = [&](int ix, int iy) {
    return Eigen::Vector2d(g->origin_m().x() + (ix + 0.5) * res, g->origin_m().y() + (iy + 0.5) * res);
  };
  auto passable = [&](int ix, int iy) {
    const Eigen::Vector2d p = centre_of(ix, iy);
    return g->DistanceToObstacle(p.x(), p.y()) > pass_distance - 1e-9;
  };
  const Eigen::Vector2d s = Eigen::Vector2d(start.x_m, start.y_m) + Eigen::Rotation2Dd(start.yaw_rad) * c;
  const int sx = g->CellX(s.x()), sy = g->CellY(s.y());
  if (sx < ix0 || sx > ix1 || sy < iy0 || sy > iy1 || !passable(sx, sy)) return true;   // cannot judge
  const Eigen::Vector2d goal_xy(goal.pose.x_m, goal.pose.y_m);
  const double goal_radius = goal.position_tolerance_m + c.norm() + half_diag;
  const int w = ix1 - ix0 + 1, h = iy1 - iy0 + 1;
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(w) * h, 0);
  std::deque<std::pair<int, int>> queue;
  queue.emplace_back(sx, sy);
  seen[static_cast<std::size_t>(sy - iy0) * w + (sx - ix0)] = 1;
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    if ((centre_of(x, y) - goal_xy).norm() <= goal_radius) return true;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < ix0 || nx > ix1 || ny < iy0 || ny > iy1) continue;
        std::uint8_t& v = seen[static_cast<std::size_t>(ny - iy0) * w + (nx - ix0)];
        if (v) continue;
        v = 1;
        if (passable(nx, ny)) queue.emplace_back(nx, ny);
      }
  }
  return false;
}

Planner::Planner(const PlannerParams& params) : params_(params) {
  params_.Validate();
  // Statuses carry what matters; OMPL's console output would go to stderr.
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
}

Planner::~Planner() = default;

double Planner::MotionCost(const Pose2& a, const Pose2& b) const {
  return TravelTime(a, b, params_.limits, params_.allow_reverse);
}

PlanResult Planner::Plan(std::shared_ptr<const ObstacleGrid> grid, const Pose2& start_in, const GoalRegion& goal_in) {
  // Headings are wrapped to (-pi, pi] from any number of turns; a non-finite pose is refused.
  if (!IsFinite(start_in) || !IsFinite(goal_in.pose)) {
    PlanResult r;
    r.status = IsFinite(start_in) ? PlanStatus::kInvalidGoal : PlanStatus::kInvalidStart;
    return r;
  }
  Pose2 start = start_in;
  start.yaw_rad = WrapHeading(start.yaw_rad);
  GoalRegion goal = goal_in;
  goal.pose.yaw_rad = WrapHeading(goal.pose.yaw_rad);
  const FootprintChecker checker(grid, params_.footprint);
  if (checker.IsValid(start)) return PlanFrom(std::move(grid), start, goal);
  // An obstacle came within the margin (a person stepping up to the robot, a
  // wall beside it after a tight manoeuvre): if the bare base is free, turn a
  // little and drive out, forward or back, to the nearest pose that is valid
  // with the margin, and plan from there. The escape is checked with the bare
  // footprint; anything closer is a stop.
  // The map's cells are coarse: a wall 1 cm beside the base fills a cell the
  // bare base overlaps. Such a start may still escape, with a motion that goes
  // no deeper into the cells than the start already is (the bare base shrunk
  // by that overlap); deeper than max_escape_overlap_m is a stop.
  double overlap = 0.0;
  while (!FootprintChecker(grid, params_.footprint.Bare(overlap)).IsValid(start)) {
    overlap += params_.collision_step_m;
    if (overlap > params_.max_escape_overlap_m + 1e-9) return PlanFrom(std::move(grid), start, goal);   // invalid_start
  }
  const FootprintChecker bare(grid, params_.footprint.Bare(overlap));
  FootprintParams roomy_fp = params_.footprint;
  roomy_fp.margin_m += params_.escape_clearance_m;
  const FootprintChecker roomy(grid, roomy_fp);
  // The cheapest escape, preferring those that end clear of the margin by
  // escape_clearance_m (see the parameter).
  std::optional<Pose2> best;
  bool best_roomy = false;
  double best_cost = std::numeric_limits<double>::infinity();
  const int turns = static_cast<int>(std::floor(params_.max_escape_turn_rad / params_.escape_turn_step_rad + 1e-9));
  for (double d = params_.collision_step_m; d <= params_.max_escape_m + 1e-9; d += params_.collision_step_m)
    for (int k = -turns; k <= turns; ++k)
      for (double sign : {-1.0, 1.0}) {
        if (sign < 0 && !params_.allow_reverse) continue;
        const double yaw = WrapHeading(start.yaw_rad + k * params_.escape_turn_step_rad);
        const double x = start.x_m + sign * d * std::cos(yaw), y = start.y_m + sign * d * std::sin(yaw);
        for (const double end_yaw : {yaw, start.yaw_rad}) {
          const Pose2 c{x, y, end_yaw};
          const double cost = MotionCost(start, c);
          if (best_roomy && cost >= best_cost) continue;   // a cheaper roomy escape is known
          if (!checker.IsValid(c)) continue;
          const bool is_roomy = params_.escape_clearance_m <= 0.0 || roomy.IsValid(c);
          const bool better = (is_roomy && !best_roomy) || (is_roomy == best_roomy && cost < best_cost);
          if (!better) continue;
          if (!bare.MotionValid(start, c, params_.allow_reverse, params_.collision_step_m)) continue;
          best = c;
          best_cost = cost;
          best_roomy = is_roomy;
        }
      }
  if (!best) return PlanFrom(std::move(grid), start, goal);
  PlanResult r = PlanFrom(grid, *best, goal);
  if (r.status == PlanStatus::kSolved) r.path.insert(r.path.begin(), start);
  return r;
}

// Longer than the project's 80 lines: OMPL's setup, the RRT* run with its
// iteration budget, and the path's simplification share the SimpleSetup and the
// callbacks' captures; read top to bottom, in that order. A split into
// setup / solve / simplify is open (issue #20's closing note).
PlanResult Planner::PlanFrom(std::shared_ptr<const ObstacleGrid> grid, const Pose2& start, const GoalRegion& goal) {
  const auto t_call = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t_call).count(); };
  const std::uint64_t seed = common::DeriveSeed(params_.seed + 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(plans_),
                                                "planning.plan");
  ++plans_;
  PlanResult out;
  const FootprintChecker checker(std::move(grid), params_.footprint);
  auto finish = [&](PlanStatus s) {
    out.status = s;
    out.planning_s = elapsed();
    return out;
  };
  if (!checker.IsValid(start)) return finish(PlanStatus::kInvalidStart);
  if (goal.Contains(start)) {   // already there: a path of one pose
    out.path = {start};
    out.first_solution_s = elapsed();
    out.first_solution_iterations = 0;
    return finish(PlanStatus::kSolved);
  }

  // Planning area: the grid (the known map: the model's extent, or what was
  // seen without one), and start and goal with the margin around them.
  Eigen::AlignedBox2d bounds;   // empty
  if (checker.grid().nx() > 0 && checker.grid().ny() > 0) bounds = checker.grid().Bounds();
  const double m = params_.bounds_margin_m + goal.position_tolerance_m;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(start.x_m, start.y_m), Eigen::Vector2d(goal.pose.x_m, goal.pose.y_m)}) {
    bounds.extend(p - Eigen::Vector2d::Constant(m));
    bounds.extend(p + Eigen::Vector2d::Constant(m));
  }

  auto space = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds rb(2);
  rb.setLow(0, bounds.min().x());
  rb.setHigh(0, bounds.max().x());
  rb.setLow(1, bounds.min().y());
  rb.setHigh(1, bounds.max().y());
  space->setBounds(rb);
  int samplers = 0;
  space->setStateSamplerAllocator([seed, &samplers](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSE2Sampler>(s, common::DeriveSeed(seed + samplers++, "planning.sampler"));
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<Validity>(si, checker));
  si->setMotionValidator(
      std::make_shared<TurnDriveTurnValidator>(si, checker, params_.collision_step_m, params_.allow_reverse));
  si->setup();

  auto goal_region = std::make_shared<PoseGoal>(si, goal, checker, common::DeriveSeed(seed, "planning.goal"));
  if (!goal_region->AnyValid()) return finish(PlanStatus::kInvalidGoal);
  if (params_.reachability_check) {
    const Eigen::AlignedBox2d inner(bounds.min(), bounds.max());
    if (!GoalPossiblyReachable(checker, start, goal, inner)) {
      out.proven_unreachable = true;
      return finish(PlanStatus::kNoPath);
    }
  }

  auto objective = std::make_shared<TravelTimeObjective>(si, params_.limits, params_.allow_reverse);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<ob::SE2StateSpace> s(space);
    SetState(s.get(), start);
    pdef->addStartState(s);
  }
  pdef->setGoal(goal_region);
  pdef->setOptimizationObjective(objective);
  double t_first = -1.0;
  pdef->setIntermediateSolutionCallback([&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost) {
    if (t_first < 0) t_first = elapsed();
    ++out.solutions;
  });

  auto rrt = std::make_shared<SeededRRTstar>(si, common::DeriveSeed(seed, "planning.rrtstar"));
  rrt->setRange(params_.range_m);
  rrt->setGoalBias(params_.goal_bias);
  rrt->setRewireFactor(params_.rewire_factor);
  rrt->setProblemDefinition(pdef);
  rrt->setup();

  const double remaining = std::max(1e-3, params_.time_limit_s - elapsed());
  const double after = params_.optimize_after_first_s;
  const int after_iterations = params_.optimize_after_first_iterations;
  const int first_iterations = params_.first_solution_iterations;
  int iterations_before = 0, iterations_after = 0;   // RRT* evaluates the condition once per iteration
  const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      ob::timedPlannerTerminationCondition(remaining), ob::PlannerTerminationCondition([&] {
        if (t_first < 0) return first_iterations > 0 && ++iterations_before > first_iterations;
        if (out.first_solution_iterations < 0) out.first_solution_iterations = iterations_before;
        if (after_iterations > 0) return ++iterations_after > after_iterations;
        return elapsed() - t_first >= after;
      }));
  const ob::PlannerStatus status = rrt->solve(ptc);
  out.first_solution_s = t_first;
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) return finish(PlanStatus::kNoPath);

  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<Pose2> raw;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) raw.push_back(PoseOf(path.getState(i)));

  SeededSimplifier simplifier(si, goal_region, objective, common::DeriveSeed(seed, "planning.simplifier"));
  for (int r = 0; r < params_.simplify_rounds; ++r) {
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);
    simplifier.collapseCloseVertices(path);
  }
  std::vector<Pose2> poses;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) poses.push_back(PoseOf(path.getState(i)));

  // End on the approach pose itself where it can be reached from the waypoint
  // before (RRT* may have ended anywhere in the region): the task wants the pose.
  if (poses.size() >= 2 && !goal.Contains(poses[poses.size() - 2]) &&
      checker.MotionValid(poses[poses.size() - 2], goal.pose, params_.allow_reverse, params_.collision_step_m)) {
    poses.back() = goal.pose;
  } else if (checker.MotionValid(poses.back(), goal.pose, params_.allow_reverse, params_.collision_step_m)) {
    poses.push_back(goal.pose);
  }
  // One turn per waypoint: arrive facing the way the base drove in, where the
  // turn to the next heading stays valid and the time does not grow.
  for (std::size_t i = 1; i + 1 < poses.size(); ++i) {
    const TurnDriveTurn in = Decompose(poses[i - 1], poses[i], params_.allow_reverse);
    if (std::abs(in.distance_m) < kMinDriveDistanceM) continue;
    Pose2 cand = poses[i];
    cand.yaw_rad = in.heading_rad;
    const double before = MotionCost(poses[i - 1], poses[i]) + MotionCost(poses[i], poses[i + 1]);
    const double now = MotionCost(poses[i - 1], cand) + MotionCost(cand, poses[i + 1]);
    if (now <= before + 1e-9 &&
        checker.MotionValid(poses[i - 1], cand, params_.allow_reverse, params_.collision_step_m) &&
        checker.MotionValid(cand, poses[i + 1], params_.allow_reverse, params_.collision_step_m))
      poses[i] = cand;
  }
  // The validator is the same throughout, so this holds; checked anyway, since
  // a path through an obstacle must never leave the planner.
  auto all_valid = [&](const std::vector<Pose2>& p) {
    for (std::size_t i = 0; i + 1 < p.size(); ++i)
      if (!checker.MotionValid(p[i], p[i + 1], params_.allow_reverse, params_.collision_step_m)) return false;
    return !p.empty() && goal.Contains(p.back());
  };
  if (!all_valid(poses)) poses = raw;
  if (!all_valid(poses)) return finish(PlanStatus::kNoPath);
  out.path = poses;
  out.cost_s = 0.0;
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) out.cost_s += MotionCost(poses[i], poses[i + 1]);
  return finish(PlanStatus::kSolved);
}

}  // namespace waco::planning
