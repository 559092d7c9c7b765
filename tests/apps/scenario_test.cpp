// Scenario loading: a malformed scenario stops with a message that names the
// file, the field and the value.

#include "waco/runner/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/fixtures.hpp"
#include "waco/common/config.hpp"

namespace waco::runner {
namespace {

// Into a folder of the running test's own: ctest runs the cases of this file
// as parallel processes, which must not write each other's files.
std::string Write(const std::string& name, const std::string& body) {
  const std::string dir = testing::TempDir() + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << body;
  return path;
}

const std::string kSite = "site: " + std::string(WACO_SOURCE_DIR) + "/scenes/hall/site.yaml\n";

std::string ErrorOf(const std::string& body) {
  const std::string path = Write("scenario_under_test.yaml", body);
  try {
    LoadScenario(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Whether `error` was raised and names every part (use with EXPECT_TRUE).
::testing::AssertionResult Mentions(const std::string& error, std::initializer_list<const char*> parts) {
  if (error.empty()) return ::testing::AssertionFailure() << "no error raised";
  for (const char* p : parts)
    if (error.find(p) == std::string::npos) return ::testing::AssertionFailure() << "'" << p << "' missing from: " << error;
  return ::testing::AssertionSuccess();
}

TEST(Scenario, ShippedScenariosLoad) {
  const Scenario s = LoadScenario(test::SourcePath("scenarios/smoke.yaml"));
  EXPECT_EQ(s.name, "smoke");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.site.name, "hall");
  EXPECT_FALSE(s.driver.empty());
  EXPECT_NEAR(s.start.yaw_rad, -M_PI / 2, 1e-12);
  EXPECT_EQ(s.as_built.objects.size(), 2u);
}

TEST(Scenario, MalformedScenariosNameFileFieldAndValue) {
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "durtion_s: 3\n"),
                 {"scenario_under_test.yaml:3", "unknown key 'durtion_s'"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "duration_s: -3\n"), {"scenario_under_test.yaml", "duration_s", "-3"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "driver:\n  - {action: drive, v_mps: 1, duration_s: 1}\n  - {action: jump}\n"),
                 {"scenario_under_test.yaml:5", "driver[1]", "'jump'", "one of"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "driver: [{action: arm, q_deg: [1, 2, 3], duration_s: 2}]\n"),
                 {"driver[0]", "6 joint angles", "got 3"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "seed: lots\n"), {"seed", "'lots'"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\nsite: nowhere/site.yaml\n"), {"scenario_under_test.yaml:2", "site", "nowhere/site.yaml"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "as_built:\n  components:\n    - {component: wall_Z, offset_m: [0, 0, 0.01]}\n"),
                 {"as_built.components[0].component", "wall_Z", "wall_A"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "start: {x_m: 40, y_m: 3}\n"), {"start", "outside"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "sim: {sensors: {imu: {rate_hz: 300}}}\n"),
                 {"sim", "sensors.imu.rate_hz", "300", "divide"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "sim: {sensors: {lidar: {rate_hz: 50}}}\n"),
                 {"sim.sensors.lidar", "rate_hz", "50"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "as_built: {objects: [{name: box, shape: sphere}]}\n"),
                 {"as_built.objects[0]", "'sphere'"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "as_built: {components: [{component: wall_A, material: cheese}]}\n"),
                 {"material", "cheese", "brick"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: [x\n"), {"scenario_under_test.yaml", "YAML syntax error"}));
}

TEST(Scenario, EnumsAreParsedOnceWithTheAllowedNames) {
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "driver:\n  - {duration_s: 1}\n"),
                       {"scenario_under_test.yaml:4", "driver[0]", "needs an action", "drive, turn, arc"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "stack: {localization: gps}\n"),
                       {"scenario_under_test.yaml:3", "stack.localization", "'gps'", "estimator, truth"}));
  const Scenario s = LoadScenario(Write("scenario_under_test.yaml", "name: x\n" + kSite +
                                                                        "stack: {localization: truth}\n"
                                                                        "driver: [{action: lds, count: 3}]\n"));
  EXPECT_EQ(s.stack.localization, LocalizationSource::kTruth);
  ASSERT_EQ(s.driver.size(), 1u);
  EXPECT_EQ(s.driver[0].action, DriverAction::kLds);
  for (DriverAction a : {DriverAction::kDrive, DriverAction::kTurn, DriverAction::kArc, DriverAction::kStop,
                         DriverAction::kArm, DriverAction::kTouch, DriverAction::kLds})
    EXPECT_EQ(ParseDriverAction(ToString(a)), a);
  EXPECT_THROW(ParseDriverAction("fly"), std::invalid_argument);
}

// Headings in any turn load wrapped to (-pi, pi]; NaN and infinite ones stop the
// load naming the field (they never reach the planner).
TEST(Scenario, HeadingsLoadWrappedAndNonFiniteOnesAreRefused) {
  const Scenario s = LoadScenario(Write("scenario_under_test.yaml", "name: x\n" + kSite +
                                                                        "start: {x_m: 4, y_m: 3, yaw_deg: 540}\n"
                                                                        "goals:\n"
                                                                        "  - {x_m: 6, y_m: 4, yaw_deg: 180}\n"
                                                                        "  - {x_m: 6, y_m: 4, yaw_deg: -180}\n"
                                                                        "  - {x_m: 6, y_m: 4, yaw_deg: 200}\n"
                                                                        "  - {x_m: 6, y_m: 4, yaw_rad: -7}\n"
                                                                        "  - {x_m: 6, y_m: 4, yaw_rad: 1.0e6}\n"));
  EXPECT_EQ(s.start.yaw_rad, M_PI);
  ASSERT_EQ(s.mission.goals.size(), 5u);
  EXPECT_EQ(s.mission.goals[0].yaw_rad, M_PI);
  EXPECT_EQ(s.mission.goals[1].yaw_rad, M_PI);
  EXPECT_NEAR(s.mission.goals[2].yaw_rad, -160.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s.mission.goals[3].yaw_rad, 2 * M_PI - 7.0, 1e-12);
  EXPECT_NEAR(std::remainder(s.mission.goals[4].yaw_rad - 1.0e6, 2 * M_PI), 0.0, 1e-9);
  for (const auto& g : s.mission.goals) {
    EXPECT_GT(g.yaw_rad, -M_PI);
    EXPECT_LE(g.yaw_rad, M_PI);
  }
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "goals: [{x_m: 6, y_m: 4, yaw_deg: .nan}]\n"),
                       {"scenario_under_test.yaml:3", "goals[0].yaw_deg", "must be finite", ".nan"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "goals: [{x_m: 6, y_m: 4, yaw_rad: -.inf}]\n"),
                       {"goals[0].yaw_rad", "must be finite", "-.inf"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "start: {x_m: 4, y_m: 3, yaw_rad: .inf}\n"),
                       {"start.yaw_rad", "must be finite"}));
}

TEST(Scenario, BrokenMeshInTheSiteIsNamed) {
  const std::string mesh = Write("broken.obj", "o wall_a\nv 0 0 0\nv nan 1 0\nv 0 1 1\nf 1 2 3\n");
  const std::string site = Write("broken_site.yaml", "name: broken\nmesh: broken.obj\n");
  const std::string e = ErrorOf("name: x\nsite: " + site + "\n");
  EXPECT_TRUE(Mentions(e, {"scenario_under_test.yaml:2", "site", "broken.obj", "triangles"}));
  (void)mesh;
}

TEST(Scenario, TaskLocationsFillOnlyWhatATaskLeavesOut) {
  // Inline and in a task file alike: a task's own position_m wins over its
  // location's point; a task with only a location gets the point, component and
  // lateral reference; an unknown location names the known ones.
  const std::string tasks = "tasks:\n  - {id: own, type: mark, location: A, position_m: [1.9, 0.0, 1.1]}\n"
                            "  - {id: bare, type: mark, location: A}\n";
  const std::string file = Write("tasks_under_test.yaml", tasks);
  for (const std::string& body : {"name: x\n" + kSite + tasks, "name: x\n" + kSite + "task_file: " + file + "\n"}) {
    const Scenario s = LoadScenario(Write("scenario_under_test.yaml", body));
    ASSERT_EQ(s.mission.tasks.size(), 2u) << body;
    EXPECT_EQ(s.mission.tasks[0].position_m, Eigen::Vector3d(1.9, 0.0, 1.1)) << body;
    EXPECT_EQ(s.mission.tasks[1].position_m, Eigen::Vector3d(1.7, 0.0, 1.0)) << body;
    EXPECT_EQ(s.mission.tasks[1].component, "wall_A");
    EXPECT_EQ(s.mission.tasks[1].lateral_reference, "wall_west");
  }
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + kSite + "tasks: [{id: t, type: mark, location: Q}]\n"),
                 {"tasks[0].location", "'Q'", "known: A B C"}));
}

// The IFC house: the working storey by default under the start, or named;
// the stack sees what reaches into its band; door overrides name doors.
TEST(Scenario, WorkingStoreyCutsTheStacksModelAndDoorsOverride) {
  const std::string house = "site: " + std::string(WACO_SOURCE_DIR) + "/scenes/house/site.yaml\n";
  const std::string start = "start: {x_m: 2.5, y_m: 4.0, yaw_deg: 0}\n";
  const Scenario ground = LoadScenario(Write("scenario_under_test.yaml", "name: x\n" + house + start));
  ASSERT_EQ(ground.working_storey, 0);
  for (const char* gone : {"Geschossdecke", "Dachplatte", "Geländer", "Gipskartondecke", "Fenster Kind"})
    EXPECT_LT(ground.stack_model.FindComponent(gone), 0) << gone;
  for (const char* kept : {"Bodenplatte", "Innenwand Küche", "Treppenlauf", "Tür Küche", "Esstisch"})
    EXPECT_GE(ground.stack_model.FindComponent(kept), 0) << kept;
  EXPECT_EQ(ground.stack_model.components().size(), 17u);
  EXPECT_EQ(ground.site.model.components().size(), 27u);   // the simulator keeps the whole house
  EXPECT_DOUBLE_EQ(ground.start.floor_search_z_m, 1.0);
  // The open kitchen door is taken out of the as-built world; the closed bathroom door stays.
  bool kitchen_removed = false;
  for (const auto& d : ground.as_built.components) {
    EXPECT_NE(d.component, "Tür Bad");
    kitchen_removed = kitchen_removed || (d.component == "Tür Küche" && d.removed);
  }
  EXPECT_TRUE(kitchen_removed);

  const Scenario upper = LoadScenario(Write("scenario_under_test.yaml", "name: x\n" + house + start +
                                                                          "storey: Obergeschoss\n"
                                                                          "doors: {\"Tür Küche\": closed}\n"));
  EXPECT_EQ(upper.working_storey, 1);
  EXPECT_NEAR(upper.start.floor_search_z_m, 4.0, 1e-6);   // assimp's floats
  EXPECT_GE(upper.stack_model.FindComponent("Geschossdecke"), 0);
  EXPECT_LT(upper.stack_model.FindComponent("Bodenplatte"), 0);
  for (const auto& d : upper.as_built.components) EXPECT_NE(d.component, "Tür Küche");

  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + house + start + "storey: Keller\n"),
                       {"scenario_under_test.yaml:4", "storey", "no storey 'Keller'", "'Erdgeschoss'"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + house + start + "doors: {Sofa: open}\n"),
                       {"scenario_under_test.yaml:4", "doors", "'Sofa' is no door", "'Tür Küche'"}));
  EXPECT_TRUE(Mentions(ErrorOf("name: x\n" + house + start + "doors: {\"Tür Bad\": ajar}\n"),
                       {"doors.Tür Bad", "'ajar' is not one of: open, closed"}));
}

}  // namespace
}  // namespace waco::runner
