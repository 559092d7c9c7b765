#pragma once
// Planner: RRT* (Karaman & Frazzoli 2011, OMPL 1.5) for the base in SE(2),
// paper Sec. III-D.1.
//
// The world is seen only through a FootprintChecker on one ObstacleGrid
// snapshot. OMPL's straight-line interpolation in SE(2) would move the base
// sideways, which a skid-steer base cannot do, so the motion validator checks
// the turn-drive-turn motion of motion.hpp between states instead, and the
// optimization objective is its travel time at the speed limits. The goal is a
// region around the approach pose of the next task (position and yaw
// tolerance), sampled for RRT*'s goal bias.
//
// After the first exact solution RRT* keeps improving it for
// `optimize_after_first_s` (or until `time_limit_s`); the path is then
// shortcut (OMPL's PathSimplifier, with the same validator), made to end on the
// approach pose itself where that motion is valid (RRT* ends anywhere in the
// region), and each interior waypoint's yaw is set to its arrival heading where
// that stays valid, so the base turns once per waypoint instead of twice.
//
// Statuses: kSolved with a path inside the goal region, else kNoPath (time
// limit without an exact solution, or provably unreachable), kInvalidStart,
// kInvalidGoal. An approximate solution (one that ends elsewhere) is never
// returned. Before calling OMPL, a necessary condition is checked on the grid:
// the footprint's inscribed disk must be able to pass from start to goal (8-
// connected flood fill of the cells whose distance to the nearest obstacle
// exceeds the disk's radius less half a cell diagonal). When it fails, the goal
// is walled in and kNoPath returns at once instead of after the time limit.
//
// Reproducible: every random stream (OMPL's RRT*, state and goal samplers,
// path simplifier) is seeded from `seed` and the plan's index, so a plan is a
// function of the seed and of how many iterations RRT* ran: with
// optimize_after_first_iterations (or optimize_after_first_s = 0) it does not
// depend on this machine's speed; with the time-based default it may. OMPL's
// log output is silenced. Not thread-safe: one planner per thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "waco/planning/footprint.hpp"
#include "waco/planning/motion.hpp"
#include "waco/planning/obstacle_grid.hpp"

namespace waco::planning {

// Speed and acceleration limits of the base for the planner's cost and the time
// parameterization. Defaults: a cautious indoor speed for the Super Mega Bot
// class base (drives.yaml allows 6 rad/s per wheel, 1 m/s).
struct BaseLimits {
  double v_max_mps = 0.5;          // |forward speed| (m/s)
  double a_max_mps2 = 0.5;         // |forward acceleration| (m/s^2)
  double omega_max_radps = 0.6;    // |yaw rate| (rad/s)
  double alpha_max_radps2 = 1.0;   // |yaw acceleration| (rad/s^2)
  template <class V>
  void VisitFields(V& v) {
    v("v_max_mps", v_max_mps);
    v("a_max_mps2", a_max_mps2);
    v("omega_max_radps", omega_max_radps);
    v("alpha_max_radps2", alpha_max_radps2);
  }
  void Validate() const;
};

struct GoalRegion {
  Pose2 pose;                          // approach pose of the task
  double position_tolerance_m = 0.10;  // radius around pose.x_m, y_m (m)
  double yaw_tolerance_rad = 0.10;     // |yaw - pose.yaw_rad| at most this (rad)
  bool Contains(const Pose2& p) const;
};

struct PlannerParams {
  FootprintParams footprint;
  BaseLimits limits;
  // RRT* iterations allowed for the first exact solution, then kNoPath (0: the
  // time limit alone). Counting iterations, not time, keeps a lockstep run's
  // plans independent of the machine's load (docs/navigation.md).
  int first_solution_iterations = 1000000;
  double time_limit_s = 10.0;           // whole call (s), improvement included: a safety net
  double optimize_after_first_s = 0.1;  // improvement time (s) after the first exact solution, when iterations = 0
  // > 0: improve for this many RRT* iterations instead of optimize_after_first_s
  // (plans then do not depend on the machine's speed; time_limit_s still applies).
  int optimize_after_first_iterations = 1000;
  double range_m = 3.0;                 // RRT* steering distance (m)
  double goal_bias = 0.05;              // fraction of samples drawn in the goal region
  double rewire_factor = 1.1;           // OMPL's RRT* rewiring radius factor (its default)
  double collision_step_m = 0.025;      // pose spacing of motion checks (half a voxel)
  bool allow_reverse = true;            // leave a pose in front of a wall backwards
  // Planning area: the map's grid (the model's extent plus its margin, or what
  // was seen without a model), and this much around start and goal.
  double bounds_margin_m = 1.0;
  bool reachability_check = true;       // the inscribed-disk flood fill described above
  int simplify_rounds = 3;              // rounds of shortcutting + vertex reduction (0..100)
  // A start inside the margin (not the bare base) escapes to the nearest valid
  // pose (travel time) reachable by a turn in place of at most
  // max_escape_turn_rad (in steps of escape_turn_step_rad), a straight drive,
  // forward or back, of at most max_escape_m, and optionally a turn back to the
  // start's heading, the motion free for the bare base; then plans from there
  // (why a shallow diagonal: docs/navigation.md).
  double max_escape_m = 1.5;                          // longest straight drive of an escape (m)
  double max_escape_turn_rad = 0.7853981633974483;    // largest turn in place of an escape (45 deg)
  double escape_turn_step_rad = 0.017453292519943295; // spacing of the turn candidates (1 deg)
  // A start whose bare base overlaps obstacle cells by up to this much (m; a
  // map cell: a wall closer than one cell fills it) escapes too, no deeper.
  double max_escape_overlap_m = 0.05;
  // An escape ends this far (m) clear of the margin when any escape can (else
  // at the margin): a pose just valid leaves no room to turn, and RRT* then
  // finds no motion out of it (docs/navigation.md).
  double escape_clearance_m = 0.05;
  std::uint64_t seed = 1;               // every random stream is seeded from it and the plan's index
  template <class V>
  void VisitFields(V& v) {
    v("footprint", footprint);
    v("limits", limits);
    v("first_solution_iterations", first_solution_iterations);
    v("time_limit_s", time_limit_s);
    v("optimize_after_first_s", optimize_after_first_s);
    v("optimize_after_first_iterations", optimize_after_first_iterations);
    v("range_m", range_m);
    v("goal_bias", goal_bias);
    v("rewire_factor", rewire_factor);
    v("collision_step_m", collision_step_m);
    v("allow_reverse", allow_reverse);
    v("bounds_margin_m", bounds_margin_m);
    v("reachability_check", reachability_check);
    v("simplify_rounds", simplify_rounds);
    v("max_escape_m", max_escape_m);
    v("max_escape_turn_rad", max_escape_turn_rad);
    v("escape_turn_step_rad", escape_turn_step_rad);
    v("max_escape_overlap_m", max_escape_overlap_m);
    v("escape_clearance_m", escape_clearance_m);
    v("seed", seed);
  }
  void Validate() const;
};

enum class PlanStatus { kSolved, kNoPath, kInvalidStart, kInvalidGoal };
const char* ToString(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  std::vector<Pose2> path;           // start ... goal (in the region); empty unless kSolved
  double first_solution_s = -1.0;    // from the call to the first exact solution; -1: none
  int first_solution_iterations = -1; // RRT* iterations to it; -1: none
  double planning_s = 0.0;           // whole call, simplification included
  double cost_s = 0.0;               // travel time at the limits (objective), after simplification
  bool proven_unreachable = false;   // kNoPath from the reachability check, OMPL not run
  int solutions = 0;                 // exact solutions RRT* reported (first and improvements)
};

class Planner {
 public:
  explicit Planner(const PlannerParams& params);
  ~Planner();

  // Plans from `start` to `goal` on the grid's snapshot. A start whose bare
  // base is free but whose margin is not (someone stepped up to the robot, a
  // wall beside it) begins with a short escape (turn, then drive at most
  // max_escape_m: the path's first segment); otherwise kInvalidStart.
  // Headings may be any finite angle: they are wrapped to (-pi, pi], as are the
  // path's; a start or goal with a NaN or infinite coordinate is kInvalidStart /
  // kInvalidGoal.
  PlanResult Plan(std::shared_ptr<const ObstacleGrid> grid, const Pose2& start, const GoalRegion& goal);

  // The objective of a motion: travel time at the limits (s).
  double MotionCost(const Pose2& a, const Pose2& b) const;
  const PlannerParams& params() const { return params_; }
  int plans() const { return plans_; }

 private:
  PlanResult PlanFrom(std::shared_ptr<const ObstacleGrid> grid, const Pose2& start, const GoalRegion& goal);

  PlannerParams params_;
  int plans_ = 0;
};

// The inscribed-disk flood fill alone: false when the goal region is certainly
// unreachable from start (see above). Exposed for tests and for the manager.
bool GoalPossiblyReachable(const FootprintChecker& checker, const Pose2& start, const GoalRegion& goal,
                           const Eigen::AlignedBox2d& bounds_base);

}  // namespace waco::planning
