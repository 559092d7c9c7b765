// The mission's operator endpoint (apps/runner OperatorLink) with a raw
// rosbridge client: tasks submitted over submit_task reach the manager (or are
// refused with the field or the reason), operator commands act on it, robot
// state and task status are published. The manager runs on hal::MockRobot with
// a fixed estimate; nothing here moves.

#include "waco/runner/operator_link.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "rosbridge/ws_client.hpp"
#include "support/fixtures.hpp"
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
