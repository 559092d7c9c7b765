#include "mission_tasks.hpp"

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "waco/common/random.hpp"
#include "waco/runner/mission.hpp"
#include "waco/runner/operator_link.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

// Draws before a random pose is given up (goals and random starts alike).
constexpr int kMaxPoseDraws = 5000;

// Where the mission's tasks go: the manager, unless a resumed run's journal
// says the task ended before.
using AddTask = std::function<void(manager::ManagedTask)>;

void AddGoals(const Scenario& s, const sim::AsBuiltWorld& world, const sim::StartPose& mission_start,
              const AddTask& add) {
  std::vector<NavigationGoal> goals = s.mission.goals;
  if (s.mission.random_goals.count > 0) {
    const auto more = DrawRandomGoals(world, s.mission.random_goals, mission_start, common::DeriveSeed(s.seed, "goals"));
    goals.insert(goals.end(), more.begin(), more.end());
  }
  int n_goal = 0;
  for (const auto& g : goals) {
    manager::ManagedTask t;
    t.id = "goal_" + std::to_string(n_goal++);
    t.type = manager::TaskType::kNavigate;
    t.base_goal = {g.x_m, g.y_m, g.yaw_rad};
    t.location = t.id;
    add(t);
  }
}

// Resolves a building task and adds it, or lists it in `rejected`.
void AddBuildingTask(const task_interface::TaskInterface& ti, const task_interface::TaskSpec& spec, const AddTask& add,
                     json& rejected) {
  const task_interface::Resolution res = ti.Resolve(spec);
  if (!res.task) {
    rejected.push_back({{"id", spec.id}, {"reason", res.reason}});
    return;
  }
  add(ManagedTaskFromResolved(*res.task));
}

// Experiment run k's random start: a free pose leave_distance_m from the
// location's point, a region of leave_tolerance_m of any heading.
manager::ManagedTask LeaveTask(int k, const sim::ReferencePoint& rp, const std::string& loc, const ExperimentLoop& ex,
                               const sim::AsBuiltWorld& world, common::Rng& rng) {
  manager::ManagedTask leave;
  leave.id = "run" + std::to_string(k) + "/leave";
  leave.type = manager::TaskType::kNavigate;
  leave.location = "leave";
  for (int attempt = 0; attempt < kMaxPoseDraws; ++attempt) {
    const double d = rng.Uniform(ex.leave_distance_m[0], ex.leave_distance_m[1]);
    const double a = rng.Uniform(-M_PI, M_PI);
    const Eigen::Vector3d p = rp.point_m + Eigen::Vector3d(d * std::cos(a), d * std::sin(a), 0.0);
    if (!world.FloorHeight(p.x(), p.y()) || FloorClearance(world, p.x(), p.y()) < ex.leave_clearance_m) continue;
    leave.base_goal = {p.x(), p.y(), rng.Uniform(-M_PI, M_PI)};
    leave.goal_position_tolerance_m = ex.leave_tolerance_m;
    leave.goal_yaw_tolerance_rad = M_PI;
    return leave;
  }
  throw std::runtime_error("experiment: no free start pose near location " + loc);
}

// Experiment run k's mark task: dot number `dot` of the location's pattern
// (row-major, rows top down, columns toward the lateral reference).
task_interface::TaskSpec ExperimentMark(int k, int dot, const std::string& loc, const sim::ReferencePoint& rp,
                                        const ExperimentLoop& ex, const common::BuildingModel& model) {
  task_interface::TaskSpec spec;
  spec.id = "run" + std::to_string(k) + "/" + loc;
  spec.type = task_interface::TaskType::kMark;
  spec.location = loc;
  spec.group = ex.group;
  spec.component = rp.component;
  spec.lateral_reference = rp.lateral_reference;
  const int row = dot / ex.pattern.cols, col = dot % ex.pattern.cols;
  Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(rp.normal.normalized()).normalized();
  if (!rp.lateral_reference.empty() &&
      along.dot(model.ComponentCentroid(model.ComponentIndex(rp.lateral_reference)) - rp.point_m) < 0)
    along = -along;
  spec.position_m = rp.point_m + (col - 0.5 * (ex.pattern.cols - 1)) * ex.pattern.spacing_m * along +
                    (0.5 * (ex.pattern.rows - 1) - row) * ex.pattern.spacing_m * Eigen::Vector3d::UnitZ();
  return spec;
}

// The paper's experiment loop: per run, a random start, then the location's next dot.
void AddExperiment(const Scenario& s, const sim::AsBuiltWorld& world, const task_interface::TaskInterface& ti,
                   const AddTask& add, json& rejected) {
  const ExperimentLoop& ex = s.mission.experiment;
  if (ex.runs <= 0) return;
  common::Rng rng(common::DeriveSeed(s.seed, "experiment"));
  const int pattern_n = ex.pattern.rows * ex.pattern.cols;
  for (int k = 0; k < ex.runs; ++k) {
    const std::string& loc = ex.locations[k % ex.locations.size()];
    const int dot = (k / static_cast<int>(ex.locations.size())) % pattern_n;
    const auto& rp = s.site.reference_points.at(loc);
    add(LeaveTask(k, rp, loc, ex, world, rng));
    AddBuildingTask(ti, ExperimentMark(k, dot, loc, rp, ex, s.stack_model), add, rejected);
  }
}

}  // namespace

double FloorClearance(const sim::AsBuiltWorld& world, double x, double y) {
  constexpr int kDirections = 24;
  constexpr double kMaxRangeM = 40.0;
  double best = 1e9;
  for (double z : {0.15, 0.6, 1.3})
    for (int k = 0; k < kDirections; ++k) {
      const double a = 2 * M_PI * k / kDirections;
      const auto hit = world.static_caster().Cast(Eigen::Vector3d(x, y, z), Eigen::Vector3d(std::cos(a), std::sin(a), 0),
                                                  0.0, kMaxRangeM);
      best = std::min(best, hit ? hit->range_m : 0.0);   // no hit: outside the building
    }
  return best;
}

std::vector<NavigationGoal> DrawRandomGoals(const sim::AsBuiltWorld& world, const RandomGoals& spec,
                                            const sim::StartPose& start, std::uint64_t seed) {
  common::Rng rng(seed);
  const auto box = world.mesh().Bounds();
  std::vector<NavigationGoal> out;
  Eigen::Vector2d prev(start.x_m, start.y_m);
  for (int i = 0; i < spec.count; ++i) {
    bool found = false;
    for (int attempt = 0; attempt < kMaxPoseDraws && !found; ++attempt) {
      const double x = rng.Uniform(box.min().x(), box.max().x()), y = rng.Uniform(box.min().y(), box.max().y());
      if ((Eigen::Vector2d(x, y) - prev).norm() < spec.min_distance_m) continue;
      if (!world.FloorHeight(x, y) || FloorClearance(world, x, y) < spec.min_clearance_m) continue;
      out.push_back({x, y, rng.Uniform(-M_PI, M_PI)});
      prev = Eigen::Vector2d(x, y);
      found = true;
    }
    if (!found)
      throw std::runtime_error("random_goals: no free pose " + std::to_string(spec.min_distance_m) +
                               " m from the previous one after " + std::to_string(kMaxPoseDraws) + " draws (goal " +
                               std::to_string(i) + ")");
  }
  return out;
}

json AssembleMission(const Scenario& s, const sim::AsBuiltWorld& world, const task_interface::TaskInterface& ti,
                     manager::Manager& mgr, const Resume* resume) {
  const AddTask add = [&](manager::ManagedTask t) {
    if (resume && resume->Ended(t.id)) return;   // done (or failed, skipped) before the restart
    mgr.AddTask(std::move(t));
  };
  AddGoals(s, world, resume ? resume->mission_start : s.start, add);
  json rejected = json::array();
  for (const auto& spec : s.mission.tasks) AddBuildingTask(ti, spec, add, rejected);
  AddExperiment(s, world, ti, add, rejected);
  return rejected;
}

}  // namespace waco::runner
