// Scenario loading: a malformed scenario stops with a message that names the
// file, the field and the value.

#include "waco/runner/scenario.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "support/fixtures.hpp"
#include "waco/common/config.hpp"

namespace waco::runner {
namespace {

std::string Write(const std::string& name, const std::string& body) {
  const std::string path = testing::TempDir() + "/" + name;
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

}  // namespace
}  // namespace waco::runner
