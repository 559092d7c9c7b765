// The mission's operator endpoint (apps/runner OperatorLink) with a raw
// rosbridge client: tasks submitted over submit_task reach the manager (or are
// refused with the field or the reason), operator commands act on it, robot
// state and task status are published. The manager runs on hal::MockRobot with
// a fixed estimate; nothing here moves.

#include "waco/runner/operator_link.hpp"

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "rosbridge/ws_client.hpp"
#include "support/fixtures.hpp"
#include "waco/common/config.hpp"
#include "waco/hal_iface/mock_robot.hpp"
#include "waco/hal_iface/multiplexer.hpp"
#include "waco/rosbridge/operator_api.hpp"
#include "waco/runner/scenario.hpp"

namespace waco::runner {
namespace {

using nlohmann::json;
using rosbridge::testing::WsClient;
using namespace std::chrono_literals;

// The robot's estimate: standing at (4, 3) in the hall.
std::optional<estimation::BaseEstimate> StandingAt43(double t) {
  estimation::BaseEstimate e;
  e.t_s = t;
  e.T_building_base.p = {4.0, 3.0, 0.0};
  return e;
}

class OperatorLinkTest : public ::testing::Test {
 protected:
  OperatorLinkTest()
      : mux_(robot_),
        manager_client_(mux_.NewClient("manager")),
        station_client_(mux_.NewClient("station")),
        tasks_(MakeTaskInterface(test::HallSite().model)) {
    manager_client_.Configure();
    manager_client_.Activate();
    mgr_ = std::make_unique<manager::Manager>(
        manager_client_, station_client_, test::Robot(), &test::HallSite().model, mpc::MpcParams{},
        control::WholeBodyControllerParams{}, manager::ManagerParams{}, StandingAt43);
    OperatorLinkParams p;
    p.server.port = 0;
    link_ = std::make_unique<OperatorLink>(p, *mgr_, tasks_, StandingAt43, test::HallSite().reference_points);
  }

  // Calls `service` and runs the link's steps (10 ms of simulated time each)
  // until the answer arrives.
  json Call(WsClient& c, const std::string& service, const json& args) {
    const std::string id = "call" + std::to_string(++calls_);
    c.Send({{"op", "call_service"}, {"service", service}, {"args", args}, {"id", id}});
    for (int i = 0; i < 500; ++i) {
      link_->Tick(t_);
      t_ += 0.01;
      if (auto r = c.WaitFor([&](const json& j) { return j.value("id", json()) == id; }, 10ms)) return *r;
    }
    ADD_FAILURE() << "no answer to " << service;
    return json::object();
  }

  hal::MockRobot robot_;
  hal::Multiplexer mux_;
  hal::RobotInterface& manager_client_;
  hal::RobotInterface& station_client_;
  task_interface::TaskInterface tasks_;
  std::unique_ptr<manager::Manager> mgr_;
  std::unique_ptr<OperatorLink> link_;
  double t_ = 0.0;
  int calls_ = 0;
};

json TaskAtA(const std::string& id) {
  return {{"id", id},           {"type", "mark"},
          {"component", "wall_A"}, {"position_m", {1.7, 0.0, 1.0}},
          {"lateral_reference", "wall_west"}, {"location", "A"}};
}

TEST_F(OperatorLinkTest, SubmittedTasksReachTheManagerOrAreRefusedWithTheReason) {
  WsClient c(link_->port());
  ASSERT_TRUE(c.open());
  namespace api = rosbridge::operator_api;
  c.Send({{"op", "subscribe"}, {"topic", api::kTaskStatusTopic}});
  c.Send({{"op", "subscribe"}, {"topic", api::kRobotStateTopic}});

  json a1 = TaskAtA("op/A1");
  a1["pattern"] = {{"rows", 3}, {"cols", 3}, {"spacing_m", 0.05}};
  json r = Call(c, api::kSubmitTaskService, {{"task", a1}});
  EXPECT_TRUE(r["values"].value("success", false)) << r.dump();
  ASSERT_EQ(mgr_->tasks().size(), 1u);
  EXPECT_EQ(mgr_->tasks()[0].id, "op/A1");
  EXPECT_EQ(mgr_->tasks()[0].dots.size(), 9u) << "the paper's 3 x 3 pattern";

  json bad = TaskAtA("op/bad");
  bad["colour"] = "red";
  r = Call(c, api::kSubmitTaskService, {{"task", bad}});
  EXPECT_FALSE(r["values"].value("success", true));
  EXPECT_NE(r["values"].value("message", "").find("colour"), std::string::npos) << r.dump();

  json off = TaskAtA("op/off");
  off["position_m"] = {1.7, 3.0, 1.0};   // 3 m in front of wall A's face
  r = Call(c, api::kSubmitTaskService, {{"task", off}});
  EXPECT_FALSE(r["values"].value("success", true));
  EXPECT_NE(r["values"].value("message", "").find("rejected"), std::string::npos) << r.dump();

  // By location alone: the site's reference point gives component, point and
  // lateral reference, as in a scenario's tasks.
  r = Call(c, api::kSubmitTaskService, {{"task", {{"id", "op/A_by_location"}, {"type", "mark"}, {"location", "A"}}}});
  EXPECT_TRUE(r["values"].value("success", false)) << r.dump();
  ASSERT_EQ(mgr_->tasks().size(), 2u);
  EXPECT_NEAR((mgr_->tasks()[1].dots.at(0).geometry.point_m - Eigen::Vector3d(1.7, 0.0, 1.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(mgr_->tasks()[1].geometry.lateral_direction.dot(Eigen::Vector3d(-1, 0, 0)), 1.0, 1e-9)
      << "toward wall_west, A's lateral reference";
  r = Call(c, api::kSubmitTaskService, {{"task", {{"id", "op/Z"}, {"type", "mark"}, {"location", "Z"}}}});
  EXPECT_FALSE(r["values"].value("success", true));
  EXPECT_NE(r["values"].value("message", "").find("no reference point 'Z'"), std::string::npos) << r.dump();

  r = Call(c, api::kSubmitTaskService, {{"task", TaskAtA("op/A1")}});
  EXPECT_FALSE(r["values"].value("success", true));
  EXPECT_NE(r["values"].value("message", "").find("exists already"), std::string::npos) << r.dump();
  EXPECT_EQ(mgr_->tasks().size(), 2u) << "refused tasks are not added";

  r = Call(c, api::kPauseService, json::object());
  EXPECT_TRUE(r["values"].value("success", false));
  EXPECT_EQ(mgr_->mode(), manager::Mode::kPaused);
  for (int i = 0; i < 50; ++i, t_ += 0.01) link_->Tick(t_);   // half a second: robot_state goes out at 10 Hz

  const auto status = c.WaitFor([](const json& j) {
    return j.value("op", "") == "publish" && j.value("topic", "") == rosbridge::operator_api::kTaskStatusTopic &&
           j["msg"]["tasks"].size() == 2;
  });
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ((*status)["msg"]["tasks"][0].value("id", ""), "op/A1");
  const auto state = c.WaitFor([](const json& j) {
    return j.value("op", "") == "publish" && j.value("topic", "") == rosbridge::operator_api::kRobotStateTopic;
  });
  ASSERT_TRUE(state.has_value());
  EXPECT_DOUBLE_EQ((*state)["msg"]["pose"].value("x", 0.0), 4.0);

  const json stats = link_->Stats();
  EXPECT_EQ(stats.value("tasks_submitted", 0), 2);
  EXPECT_EQ(stats.value("tasks_rejected", 0), 4);
  EXPECT_EQ(stats.value("commands", 0), 1);

  // The operator's emergency stop over the wire ends the mission (issue #23).
  r = Call(c, api::kEstopService, json::object());
  EXPECT_TRUE(r["values"].value("success", false)) << r.dump();
  ASSERT_TRUE(mgr_->mission_stop().has_value());
  EXPECT_EQ(mgr_->mission_stop()->status, "estop");
  EXPECT_EQ(link_->Stats().value("commands", 0), 2);
}

TEST_F(OperatorLinkTest, TasksWithBadNumbersOrUnknownFieldsAreRefusedAndChangeNothing) {
  WsClient c(link_->port());
  ASSERT_TRUE(c.open());
  namespace api = rosbridge::operator_api;
  auto refused = [&](const json& args, const std::string& expected) {
    const json r = Call(c, api::kSubmitTaskService, args);
    EXPECT_FALSE(r["values"].value("success", true)) << r.dump();
    EXPECT_NE(r["values"].value("message", "").find(expected), std::string::npos) << r.dump();
  };
  json t = TaskAtA("op/nan");
  t["position_m"] = {".nan", 0.0, 1.0};   // YAML's NaN, as a string
  refused({{"task", t}}, "task.position_m[0]: expected a number, got string \".nan\"");
  t = TaskAtA("op/inf");
  t["position_m"] = {1.7, ".inf", 1.0};
  refused({{"task", t}}, "task.position_m[1]: expected a number, got string");
  t = TaskAtA("op/rows");
  t["pattern"] = {{"rows", "3"}, {"cols", 3}, {"spacing_m", 0.05}};
  refused({{"task", t}}, "task.pattern.rows: expected a whole number, got string \"3\"");
  t = TaskAtA("op/hal");
  t["hal"] = "false";
  refused({{"task", t}}, "task.hal: expected true or false, got string \"false\"");
  t = TaskAtA("op/nested");
  t["pattern"] = {{"rows", 3}, {"colour", "red"}};
  refused({{"task", t}}, "colour");
  refused({{"task", TaskAtA("op/extra")}, {"priority", 1}}, "unknown field 'priority'");
  t = TaskAtA("op/far");
  t["position_m"] = {1e308, 0.0, 1.0};
  refused({{"task", t}}, "rejected");
  // 1e999 does not even parse: the frame is refused before the link sees it.
  c.SendText(R"({"op": "call_service", "service": "/waco/submit_task", "id": "big",)"
             R"( "args": {"task": {"id": "op/big", "position_m": [1e999, 0, 1]}}})");
  json r;
  for (int i = 0; i < 500 && r.is_null(); ++i, t_ += 0.01) {
    link_->Tick(t_);
    if (auto m = c.WaitFor([](const json& j) { return j.value("op", "") == "service_response"; }, 10ms)) r = *m;
  }
  EXPECT_EQ(r.value("result", true), false) << r.dump();
  EXPECT_NE(r.value("values", "").find("args.task.position_m[0]"), std::string::npos) << r.dump();
  EXPECT_TRUE(mgr_->tasks().empty()) << "no refused task was added";
  EXPECT_EQ(link_->Stats().value("tasks_rejected", 0), 7);
}

TEST(TaskSpecFromJson, RefusesWrongJsonTypesNamingTheField) {
  json t = {{"id", "t"}, {"position_m", {1.0, 2.0, std::nan("")}}};   // a NaN built in C++ dumps as null
  try {
    TaskSpecFromJson(t);
    FAIL() << "accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("task.position_m[2]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TaskSpecFromJson({{"id", 7}}), common::ConfigError);
  EXPECT_THROW(TaskSpecFromJson({{"id", "t"}, {"type", 1}}), common::ConfigError);
  EXPECT_THROW(TaskSpecFromJson({{"id", "t"}, {"pattern", {1, 2}}}), common::ConfigError);
  EXPECT_THROW(TaskSpecFromJson({{"id", "t"}, {"position_m", "1 2 3"}}), common::ConfigError);
  const task_interface::TaskSpec ok = TaskSpecFromJson(
      {{"id", "t"}, {"position_m", {1, 2.5, 3}}, {"hal", false}, {"pattern", {{"rows", 2}, {"cols", 3}}}});
  EXPECT_EQ(ok.position_m, Eigen::Vector3d(1.0, 2.5, 3.0));
  EXPECT_FALSE(ok.hal);
  EXPECT_EQ(ok.pattern.cols, 3);
}

TEST(OperatorLinkParams, NonLoopbackBindWithoutTokenIsAConfigErrorNamingTheField) {
  const common::ConfigContext ctx{"scenario.yaml", "operator_link"};
  auto load = [&](const char* yaml) {
    OperatorLinkParams p;
    common::LoadParams(YAML::Load(yaml), ctx, p);
    return p;
  };
  try {
    load("server: {host: 0.0.0.0, port: 9090}");
    FAIL() << "accepted";
  } catch (const common::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("scenario.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("operator_link.server"), std::string::npos) << what;
    EXPECT_NE(what.find("token_file: host '0.0.0.0' is not a loopback address"), std::string::npos) << what;
  }
  EXPECT_THROW(load("server: {allowed_origins: ['*']}"), common::ConfigError);
  EXPECT_THROW(load("server: {max_messages_per_s: .nan}"), common::ConfigError);
  const OperatorLinkParams p = load("server: {allowed_origins: ['https://console.example'], message_burst: 10}");
  EXPECT_EQ(p.server.allowed_origins, std::vector<std::string>{"https://console.example"});
  EXPECT_EQ(p.server.message_burst, 10);
}

TEST(OperatorLinkParams, ValidateNamesTheField) {
  OperatorLinkParams p;
  p.state_period_s = 0.0;
  try {
    p.Validate();
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("state_period_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace waco::runner
