#include "waco/task_interface/tasks.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "support/fixtures.hpp"

namespace waco::task_interface {
namespace {

std::array<Eigen::Matrix3d, 3> HeadBeams() {
  std::array<Eigen::Matrix3d, 3> R;
  for (int k = 0; k < 3; ++k) R[k] = test::Robot().FixedTransform("flange", "lds_" + std::to_string(k)).R;
  return R;
}

const common::BuildingModel& Hall() { return test::HallSite().model; }

TaskSpec GridAtA() {
  TaskSpec t;
  t.id = "A_grid";
  t.component = "wall_A";
  t.position_m = {1.7, 0.02, 1.0};   // 2 cm in front of the face: projected onto it
  t.lateral_reference = "wall_west";
  t.pattern = {3, 3, 0.05};
  return t;
}

TEST(TaskInterface, APatternOnWallABecomesToolPosesNormalToTheFace) {
  const TaskInterface ti(Hall(), HeadBeams());
  const Resolution r = ti.Resolve(GridAtA());
  ASSERT_TRUE(r.task) << r.reason;
  const ResolvedTask& task = *r.task;
  // Wall A's face is the plane y = 0 facing +y; wall_west lies toward -x.
  EXPECT_NEAR(task.geometry.point_m.y(), 0.0, 1e-9);
  EXPECT_NEAR((task.geometry.wall_normal - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((task.geometry.lateral_direction + Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-9);
  ASSERT_EQ(task.dots.size(), 9u);
  EXPECT_EQ(task.dots.front().id, "A_grid/00");
  EXPECT_EQ(task.dots.back().id, "A_grid/22");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Dot& d : task.dots) {
    EXPECT_NEAR(d.p_building_m.y(), 0.0, 1e-9) << d.id << " on the face";
    EXPECT_TRUE(d.T_building_tool.p.isApprox(d.p_building_m));
    // Tool axis into the surface, a proper rotation.
    EXPECT_NEAR((d.T_building_tool.R.col(2) + Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-9) << d.id;
    EXPECT_NEAR(d.T_building_tool.R.determinant(), 1.0, 1e-12);
    centroid += d.p_building_m / 9.0;
  }
  EXPECT_NEAR((centroid - Eigen::Vector3d(1.7, 0.0, 1.0)).norm(), 0.0, 1e-9);
  // Rows run down, columns toward the lateral reference, 50 mm apart.
  const Eigen::Vector3d d01 = task.dots[1].p_building_m - task.dots[0].p_building_m;
  const Eigen::Vector3d d10 = task.dots[3].p_building_m - task.dots[0].p_building_m;
  EXPECT_NEAR((d01 - Eigen::Vector3d(-0.05, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((d10 - Eigen::Vector3d(0, 0, -0.05)).norm(), 0.0, 1e-12);
  // Every dot of a pattern shares the head's roll (HAL's beams stay on their walls).
  for (const Dot& d : task.dots) EXPECT_TRUE(d.T_building_tool.R.isApprox(task.dots[0].T_building_tool.R, 1e-12));
}

TEST(TaskInterface, TheLateralReferenceChoosesTheColumnDirection) {
  const TaskInterface ti(Hall(), HeadBeams());
  TaskSpec t;
  t.id = "B";
  t.component = "wall_B";
  t.position_m = {12.5, 16.0, 1.0};
  t.lateral_reference = "wall_east";
  const Resolution r = ti.Resolve(t);
  ASSERT_TRUE(r.task) << r.reason;
  EXPECT_NEAR((r.task->geometry.wall_normal + Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-9);
  EXPECT_GT(r.task->geometry.lateral_direction.x(), 0.99) << "wall_east is toward +x";
  ASSERT_EQ(r.task->dots.size(), 1u);
  EXPECT_NEAR((r.task->dots[0].T_building_tool.R.col(2) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-9);
}

void ExpectRejected(const Resolution& r, const std::string& needle) {
  SCOPED_TRACE("expected a rejection naming: " + needle);
  EXPECT_FALSE(r.task);
  EXPECT_NE(r.reason.find(needle), std::string::npos) << "reason: " << r.reason;
}

TEST(TaskInterface, InvalidTasksAreRejectedWithAReason) {
  const TaskInterface ti(Hall(), HeadBeams());
  TaskSpec t = GridAtA();
  t.component = "wall_Z";
  ExpectRejected(ti.Resolve(t), "no component 'wall_Z'");

  t = GridAtA();
  t.position_m.y() = 0.4;   // 40 cm in front of the wall
  ExpectRejected(ti.Resolve(t), "off the wall");

  t = GridAtA();
  t.component = "floor_main";
  t.position_m = {3.0, 3.0, 0.0};
  ExpectRejected(ti.Resolve(t), "is not a wall");

  t = GridAtA();
  t.position_m = {5.98, 0.0, 1.0};   // wall A ends at x = 6: the far column (x = 6.03) hangs over
  t.lateral_reference = "wall_east";
  ExpectRejected(ti.Resolve(t), "off the face of 'wall_A'");

  t = GridAtA();
  t.lateral_reference = "wall_nowhere";
  ExpectRejected(ti.Resolve(t), "no lateral reference component 'wall_nowhere'");

  t = GridAtA();
  t.pattern.spacing_m = -0.05;
  ExpectRejected(ti.Resolve(t), "spacing_m");

  t = GridAtA();
  t.position_m.x() = std::nan("");
  ExpectRejected(ti.Resolve(t), "finite");

  // Every rejection names the task.
  EXPECT_EQ(ti.Resolve(t).reason.rfind("task 'A_grid': ", 0), 0u);
}

TEST(TaskInterface, ADotBehindAnObstacleIsRejected) {
  // A wall with a box 10 cm in front of part of its face.
  common::BuildingModel m;
  auto box = [&](const std::string& name, common::ComponentKind kind, Eigen::Vector3d lo, Eigen::Vector3d hi) {
    test::AddBox(m, name, kind, lo, hi);
  };
  box("wall", common::ComponentKind::kWall, {0, -0.2, 0}, {4, 0, 3});
  box("pipe_duct", common::ComponentKind::kOther, {1.0, 0.08, 0.8}, {1.5, 0.15, 1.2});
  const TaskInterface ti(m, HeadBeams());
  TaskSpec t;
  t.id = "t";
  t.component = "wall";
  t.position_m = {1.2, 0.0, 1.0};
  ExpectRejected(ti.Resolve(t), "hidden behind 'pipe_duct'");
  t.position_m = {2.5, 0.0, 1.0};
  EXPECT_TRUE(ti.Resolve(t).task);
}

TEST(TaskInterface, TheCallersReachCheckRejectsUnreachableDots) {
  const TaskInterface ti(Hall(), HeadBeams());
  int calls = 0;
  const auto too_high = [&](const common::Rigidd& T) {
    ++calls;
    return T.p.z() > 1.02 ? std::string("out of reach of any base pose (tool at z = 1.05 m)") : std::string();
  };
  ExpectRejected(ti.Resolve(GridAtA(), too_high), "dot A_grid/00: out of reach of any base pose");
  EXPECT_EQ(calls, 1) << "the first dot fails: the check stops there";
  TaskSpec low = GridAtA();
  low.position_m.z() = 0.9;
  calls = 0;
  EXPECT_TRUE(ti.Resolve(low, too_high).task);
  EXPECT_EQ(calls, 9);
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(TaskFile, LoadsTasksAndNamesFileLineAndFieldOfBadEntries) {
  const std::string good = WriteTemp("tasks_good.yaml", R"(tasks:
  - id: B_grid
    type: mark
    component: wall_B
    position_m: [12.5, 16.0, 1.0]
    lateral_reference: wall_east
    pattern: {rows: 3, cols: 3, spacing_m: 0.05}
  - {id: A_one, component: wall_A, position_m: [1.7, 0.0, 1.0], hal: false}
)");
  const auto tasks = LoadTaskFile(good);
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].pattern.rows, 3);
  EXPECT_DOUBLE_EQ(tasks[0].pattern.spacing_m, 0.05);
  EXPECT_TRUE(tasks[0].hal);
  EXPECT_FALSE(tasks[1].hal);
  EXPECT_EQ(tasks[1].pattern.rows, 1);

  auto expect_error = [](const std::string& path, const std::string& needle) {
    try {
      LoadTaskFile(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const common::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(needle), std::string::npos) << what;
      EXPECT_NE(what.find(path), std::string::npos) << what;
    }
  };
  expect_error(WriteTemp("tasks_dup.yaml", "tasks:\n  - {id: a, component: wall_A}\n  - {id: a, component: wall_B}\n"),
               "duplicate task id 'a'");
  expect_error(WriteTemp("tasks_key.yaml", "tasks:\n  - {id: a, component: wall_A, colour: red}\n"), "colour");
  expect_error(WriteTemp("tasks_type.yaml", "tasks:\n  - {id: a, pattern: {rows: three}}\n"), "rows");
  expect_error(WriteTemp("tasks_top.yaml", "jobs: []\n"), "jobs");
  expect_error(WriteTemp("tasks_none.yaml", "tasks: 3\n"), "expected a list of tasks");
}

TEST(TaskFile, DrillIsRefusedNamingTheFieldTheValueAndTheAllowedOnes) {
  auto error_of = [](const std::string& path) -> std::string {
    try {
      LoadTaskFile(path);
    } catch (const common::ConfigError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string type_file =
      WriteTemp("tasks_drill.yaml", "tasks:\n  - {id: a, component: wall_A}\n  - {id: b, type: drill, component: wall_A}\n");
  const std::string type_error = error_of(type_file);
  EXPECT_EQ(type_error, type_file + ":3: tasks[1].type: 'drill' is not one of: mark, reach");
  const std::string tool_file = WriteTemp("tasks_drill_tool.yaml", "tasks:\n  - {id: a, component: wall_A, tool: drill}\n");
  EXPECT_EQ(error_of(tool_file), tool_file + ":2: tasks[0].tool: 'drill' is not one of: marker");
  const std::string list_file = WriteTemp("tasks_tool_list.yaml", "tasks:\n  - {id: a, tool: [marker]}\n");
  EXPECT_NE(error_of(list_file).find("tasks[0].tool: expected a string"), std::string::npos) << error_of(list_file);
}

TEST(TaskFile, TypeAndToolAreParsedOnce) {
  const std::string path = WriteTemp("tasks_kinds.yaml", R"(tasks:
  - {id: a, type: reach, tool: marker}
  - {id: b}
)");
  const auto tasks = LoadTaskFile(path);
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].type, TaskType::kReach);
  EXPECT_EQ(tasks[0].tool, Tool::kMarker);
  EXPECT_EQ(tasks[1].type, TaskType::kMark);
  EXPECT_STREQ(ToString(TaskType::kReach), "reach");
  EXPECT_STREQ(ToString(Tool::kMarker), "marker");
  EXPECT_EQ(ParseTaskType("mark"), TaskType::kMark);
  EXPECT_THROW(ParseTaskType("drill"), std::invalid_argument);
  EXPECT_THROW(ParseTool("drill"), std::invalid_argument);
}

TEST(TaskState, OnlyTheLifecycleTransitionsAreAllowed) {
  using S = TaskState;
  EXPECT_TRUE(CanTransition(S::kPending, S::kActive));
  EXPECT_TRUE(CanTransition(S::kPending, S::kSkipped));
  EXPECT_TRUE(CanTransition(S::kActive, S::kDone));
  EXPECT_TRUE(CanTransition(S::kActive, S::kFailed));
  EXPECT_TRUE(CanTransition(S::kActive, S::kSkipped));
  EXPECT_FALSE(CanTransition(S::kPending, S::kDone));
  EXPECT_FALSE(CanTransition(S::kDone, S::kActive));
  EXPECT_FALSE(CanTransition(S::kFailed, S::kPending));
  EXPECT_FALSE(CanTransition(S::kSkipped, S::kActive));
  EXPECT_STREQ(ToString(S::kFailed), "failed");
}

}  // namespace
}  // namespace waco::task_interface
