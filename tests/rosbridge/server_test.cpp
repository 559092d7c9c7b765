// The rosbridge server against a raw WebSocket client, in process, on an
// ephemeral loopback port: protocol errors, status levels (set_level), the
// queued service round trip, publish / subscribe, limits and shutdown.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "rosbridge/ws_client.hpp"
#include "waco/rosbridge/operator_api.hpp"
#include "waco/rosbridge/server.hpp"

namespace waco::rosbridge {
namespace {

using nlohmann::json;
using testing::WsClient;
using namespace std::chrono_literals;

constexpr const char* kPing = "/test/ping";

class RosbridgeServer : public ::testing::Test {
 protected:
  void SetUp() override { Start({}); }
  void Start(ServerParams p) {
    p.port = 0;
    server_.reset();
    server_ = std::make_unique<Server>(p);
    server_->AdvertiseService(kPing, "std_srvs/Trigger");
    operator_api::Declare(*server_);
  }
  std::unique_ptr<WsClient> Connect() {
    auto c = std::make_unique<WsClient>(server_->port());
    EXPECT_TRUE(c->open());
    return c;
  }
  // Messages of one connection are handled in order: once a ping sent after
  // them is answered, the server has processed everything the client sent.
  void Sync(WsClient& c) {
    const std::string id = "sync" + std::to_string(++syncs_);
    c.Send({{"op", "call_service"}, {"service", kPing}, {"id", id}});
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
      server_->Drain([&](const Request& r) { return r.name == kPing ? ServiceReply::Ok() : ServiceReply::Failure("?"); });
      if (c.WaitFor([&](const json& j) { return j.value("id", json()) == id; }, 10ms)) return;
    }
    FAIL() << "no answer to " << id;
  }
  // The next status error for `c`.
  json StatusError(WsClient& c) {
    auto st = c.WaitForOp("status");
    EXPECT_TRUE(st.has_value()) << "no status reply";
    if (!st) return json::object();
    EXPECT_EQ(st->value("level", ""), "error");
    return *st;
  }
  std::vector<Request> PollFor(std::size_t n, std::chrono::milliseconds timeout = 5s) {
    std::vector<Request> all;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (all.size() < n && std::chrono::steady_clock::now() < deadline) {
      for (auto& r : server_->Poll()) all.push_back(std::move(r));
      std::this_thread::sleep_for(2ms);
    }
    return all;
  }

  std::unique_ptr<Server> server_;
  int syncs_ = 0;
};

TEST_F(RosbridgeServer, EphemeralPortIsReported) {
  EXPECT_GT(server_->port(), 0);
  EXPECT_NE(server_->port(), 9090);
  auto c = Connect();
  Sync(*c);
  EXPECT_EQ(server_->Stats().clients, 1);
}

TEST_F(RosbridgeServer, MalformedJsonIsAStatusError) {
  auto c = Connect();
  c->SendText("{\"op\": \"subscribe\", ");
  EXPECT_NE(StatusError(*c).value("msg", "").find("malformed JSON"), std::string::npos);
  c->SendText("[1, 2, 3]");
  EXPECT_NE(StatusError(*c).value("msg", "").find("must be a JSON object"), std::string::npos);
  const std::string deep(200000, '[');
  c->SendText("{\"op\": \"publish\", \"msg\": " + deep + std::string(200000, ']') + "}");
  EXPECT_NE(StatusError(*c).value("msg", "").find("nested deeper than 64"), std::string::npos);
  c->SendText("{\"op\": \"x\", \"s\": \"" + deep + "\"}");   // brackets in a string are fine
  EXPECT_EQ(StatusError(*c).value("msg", ""), "unknown op 'x'");
  c->SendBinary(std::string("\x00\x01", 2));
  EXPECT_NE(StatusError(*c).value("msg", "").find("binary"), std::string::npos);
  // The connection survives all of that.
  Sync(*c);
  EXPECT_TRUE(c->open());
}

TEST_F(RosbridgeServer, MissingOrUnknownOpIsAStatusErrorWithTheId) {
  auto c = Connect();
  c->Send({{"id", "a1"}, {"topic", "/x"}});
  json st = StatusError(*c);
  EXPECT_EQ(st.value("msg", ""), "missing field 'op'");
  EXPECT_EQ(st.value("id", ""), "a1");
  c->Send({{"op", 7}, {"id", "a2"}});
  st = StatusError(*c);
  EXPECT_NE(st.value("msg", "").find("'op' must be a string"), std::string::npos);
  EXPECT_EQ(st.value("id", ""), "a2");
  c->Send({{"op", "teleport"}, {"id", "a3"}});
  st = StatusError(*c);
  EXPECT_EQ(st.value("msg", ""), "unknown op 'teleport'");
  EXPECT_EQ(st.value("id", ""), "a3");
  c->Send({{"op", "advertise_service"}, {"service", "/mine"}, {"type", "x/Y"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("not supported"), std::string::npos);
  EXPECT_GE(server_->Stats().errors, 4u);
}

TEST_F(RosbridgeServer, UnknownServiceFailsTheCallAndNamesTheServices) {
  auto c = Connect();
  c->Send({{"op", "call_service"}, {"service", "/waco/fly"}, {"id", "c1"}, {"args", json::object()}});
  json st = StatusError(*c);
  EXPECT_EQ(st.value("id", ""), "c1");
  EXPECT_NE(st.value("msg", "").find("unknown service '/waco/fly'"), std::string::npos);
  EXPECT_NE(st.value("msg", "").find("/waco/pause"), std::string::npos);
  auto resp = c->WaitForOp("service_response");
  ASSERT_TRUE(resp);
  EXPECT_EQ((*resp)["id"], "c1");
  EXPECT_EQ((*resp)["result"], false);
  EXPECT_TRUE((*resp)["values"].is_string());
  EXPECT_TRUE(server_->Poll().empty());   // never reaches the robot
}

TEST_F(RosbridgeServer, WrongFieldTypesAreStatusErrors) {
  auto c = Connect();
  c->Send({{"op", "subscribe"}, {"topic", 42}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("field 'topic' must be a string, got number"), std::string::npos);
  c->Send({{"op", "subscribe"}});
  EXPECT_EQ(StatusError(*c).value("msg", ""), "missing field 'topic'");
  c->Send({{"op", "subscribe"}, {"topic", operator_api::kTaskStatusTopic}, {"throttle_rate", "fast"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("'throttle_rate' must be a number"), std::string::npos);
  c->Send({{"op", "subscribe"}, {"topic", operator_api::kTaskStatusTopic}, {"compression", "png"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("compression 'png'"), std::string::npos);
  c->Send({{"op", "subscribe"}, {"topic", operator_api::kTaskStatusTopic}, {"type", "std_msgs/String"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("type mismatch"), std::string::npos);
  c->Send({{"op", "publish"}, {"topic", operator_api::kOperatorCommandTopic}, {"msg", "pause"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("'msg' must be an object, got string"), std::string::npos);
  c->Send({{"op", "call_service"}, {"service", kPing}, {"args", 3}, {"id", "w1"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("'args' must be an object"), std::string::npos);
  auto resp = c->WaitForOp("service_response");
  ASSERT_TRUE(resp);
  EXPECT_EQ((*resp)["result"], false);
  Sync(*c);
  EXPECT_TRUE(server_->Poll().empty());
}

TEST_F(RosbridgeServer, UnknownOrWrongDirectionTopicsAreStatusErrors) {
  auto c = Connect();
  c->Send({{"op", "subscribe"}, {"topic", "/nope"}, {"id", "s1"}});
  json st = StatusError(*c);
  EXPECT_EQ(st.value("id", ""), "s1");
  EXPECT_NE(st.value("msg", "").find("unknown topic '/nope'"), std::string::npos);
  EXPECT_NE(st.value("msg", "").find("/waco/task_status"), std::string::npos);
  c->Send({{"op", "subscribe"}, {"topic", operator_api::kOperatorCommandTopic}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("published by clients"), std::string::npos);
  c->Send({{"op", "publish"}, {"topic", operator_api::kRobotStateTopic}, {"msg", json::object()}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("published by the robot"), std::string::npos);
  c->Send({{"op", "advertise"}, {"topic", "/nope"}, {"type", "std_msgs/String"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("unknown topic '/nope'"), std::string::npos);
}

TEST_F(RosbridgeServer, SetLevelFiltersStatusMessagesPerClient) {
  auto a = Connect();
  auto b = Connect();
  // The protocol's default level is "error": a warning is not sent.
  const json unsubscribe{{"op", "unsubscribe"}, {"topic", operator_api::kTaskStatusTopic}};
  a->Send(unsubscribe);
  Sync(*a);
  EXPECT_EQ(a->CountOp("status"), 0u);
  // "warning": now it is, to this client only.
  a->Send({{"op", "set_level"}, {"level", "warning"}, {"id", "l1"}});
  a->Send(unsubscribe);
  auto st = a->WaitForOp("status");
  ASSERT_TRUE(st);
  EXPECT_EQ(st->value("level", ""), "warning");
  EXPECT_NE(st->value("msg", "").find("not subscribed"), std::string::npos);
  b->Send(unsubscribe);
  Sync(*b);
  EXPECT_EQ(b->CountOp("status"), 0u);
  // "none": not even errors; a failed call still gets its service_response.
  a->Send({{"op", "set_level"}, {"level", "none"}});
  a->Send({{"op", "teleport"}});
  a->Send({{"op", "call_service"}, {"service", "/waco/fly"}, {"id", "c1"}});
  auto resp = a->WaitForOp("service_response");
  ASSERT_TRUE(resp);
  EXPECT_EQ((*resp)["id"], "c1");
  EXPECT_EQ((*resp)["result"], false);
  Sync(*a);
  EXPECT_EQ(a->CountOp("status"), 0u);
  // A bad level is refused, naming the value and the allowed ones, and the
  // client's level stays as it was ("error" for b).
  b->Send({{"op", "set_level"}, {"level", "debug"}, {"id", "l2"}});
  const json refused = StatusError(*b);
  EXPECT_EQ(refused.value("msg", ""), "level 'debug' is not one of: info, warning, error, none");
  EXPECT_EQ(refused.value("id", ""), "l2");
  b->Send({{"op", "set_level"}, {"level", 3}});
  EXPECT_NE(StatusError(*b).value("msg", "").find("field 'level' must be a string"), std::string::npos);
  b->Send({{"op", "set_level"}});
  EXPECT_EQ(StatusError(*b).value("msg", ""), "missing field 'level'");
  b->Send(unsubscribe);
  Sync(*b);
  EXPECT_EQ(b->CountOp("status"), 0u);
  // "info": errors and warnings again.
  a->Send({{"op", "set_level"}, {"level", "info"}});
  a->Send({{"op", "teleport"}, {"id", "t1"}});
  EXPECT_EQ(StatusError(*a).value("msg", ""), "unknown op 'teleport'");
  a->Send(unsubscribe);
  st = a->WaitForOp("status");
  ASSERT_TRUE(st);
  EXPECT_EQ(st->value("level", ""), "warning");
}

TEST_F(RosbridgeServer, ServiceCallIsAnsweredOnlyWhenTheOwnerDrains) {
  auto c = Connect();
  c->Send({{"op", "call_service"},
           {"service", operator_api::kSubmitTaskService},
           {"id", "call:1"},
           {"args", {{"task", {{"id", "B_grid"}, {"position_m", {12.5, 16.0, 1.0}}}}}}});
  std::vector<Request> got = PollFor(1);
  ASSERT_EQ(got.size(), 1u);
  const Request& r = got[0];
  EXPECT_EQ(r.kind, Request::Kind::kServiceCall);
  EXPECT_EQ(r.name, operator_api::kSubmitTaskService);
  EXPECT_EQ(r.type, operator_api::kSubmitTaskType);
  EXPECT_EQ(r.id, "call:1");
  ASSERT_TRUE(operator_api::IsSubmitTask(r));
  std::string error;
  auto task = operator_api::SubmitTaskArgs(r, &error);
  ASSERT_TRUE(task) << error;
  EXPECT_EQ((*task)["position_m"][1], 16.0);
  // Not answered until the owner responds.
  EXPECT_FALSE(c->WaitForOp("service_response", 100ms));
  server_->Respond(r, operator_api::TriggerReply(true, "queued B_grid"));
  auto resp = c->WaitForOp("service_response");
  ASSERT_TRUE(resp);
  EXPECT_EQ((*resp)["id"], "call:1");
  EXPECT_EQ((*resp)["service"], operator_api::kSubmitTaskService);
  EXPECT_EQ((*resp)["result"], true);
  EXPECT_EQ((*resp)["values"], json({{"success", true}, {"message", "queued B_grid"}}));
}

TEST_F(RosbridgeServer, DrainAnswersEachCallWithTheHandlersReply) {
  auto c = Connect();
  c->Send({{"op", "call_service"}, {"service", operator_api::kPauseService}, {"id", 17}});
  c->Send({{"op", "call_service"}, {"service", operator_api::kAbortService}, {"id", "b"}, {"args", json::array()}});
  c->Send({{"op", "publish"}, {"topic", operator_api::kOperatorCommandTopic}, {"msg", {{"data", "skip"}}}});
  std::vector<std::string> order;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (order.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    server_->Drain([&](const Request& r) -> ServiceReply {
      auto cmd = operator_api::ParseCommand(r);
      EXPECT_TRUE(cmd);
      order.push_back(cmd ? operator_api::CommandName(*cmd) : "?");
      if (cmd == operator_api::Command::kAbort) throw std::runtime_error("cannot abort now");
      return operator_api::TriggerReply(true, "ok");
    });
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_EQ(order, (std::vector<std::string>{"pause", "abort", "skip"}));
  auto pause = c->WaitFor([](const json& j) { return j.value("id", json()) == 17; });
  ASSERT_TRUE(pause);
  EXPECT_EQ((*pause)["result"], true);
  auto abort = c->WaitFor([](const json& j) { return j.value("id", json()) == "b"; });
  ASSERT_TRUE(abort);
  EXPECT_EQ((*abort)["result"], false);
  EXPECT_NE((*abort)["values"].get<std::string>().find("cannot abort now"), std::string::npos);
}

TEST_F(RosbridgeServer, PublishReachesSubscribersOnly) {
  auto a = Connect();
  auto b = Connect();
  a->Send({{"op", "subscribe"}, {"topic", operator_api::kTaskStatusTopic}, {"id", "sub:1"},
           {"type", operator_api::kTaskStatusType}, {"queue_length", 1}});
  Sync(*a);
  Sync(*b);
  operator_api::PublishTaskStatus(*server_, {{"B_grid", "active", ""}, {"C", "failed", "unreachable"}});
  auto m = a->WaitForOp("publish");
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["topic"], operator_api::kTaskStatusTopic);
  ASSERT_EQ((*m)["msg"]["tasks"].size(), 2u);
  EXPECT_EQ((*m)["msg"]["tasks"][1], json({{"id", "C"}, {"state", "failed"}, {"reason", "unreachable"}}));
  EXPECT_FALSE(b->WaitForOp("publish", 100ms));
  // After unsubscribing, nothing more.
  a->Send({{"op", "unsubscribe"}, {"topic", operator_api::kTaskStatusTopic}, {"id", "sub:1"}});
  Sync(*a);
  operator_api::PublishTaskStatus(*server_, {});
  EXPECT_FALSE(a->WaitForOp("publish", 100ms));
  EXPECT_EQ(server_->Stats().published, 1u);
}

TEST_F(RosbridgeServer, ThrottleRateDropsMessagesWithinThePeriod) {
  auto c = Connect();
  c->Send({{"op", "subscribe"}, {"topic", operator_api::kRobotStateTopic}, {"throttle_rate", 60000}});
  Sync(*c);
  for (int i = 0; i < 3; ++i) operator_api::PublishRobotState(*server_, {1.0 * i, 2.0, 0.5, "driving", 0.01 * i});
  auto m = c->WaitForOp("publish");
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["msg"]["pose"]["x"], 0.0);
  EXPECT_EQ((*m)["msg"]["mode"], "driving");
  EXPECT_FALSE(c->WaitForOp("publish", 100ms));
}

TEST_F(RosbridgeServer, PublishChecksTheOwnersArguments) {
  EXPECT_THROW(server_->Publish(operator_api::kRobotStateTopic, "other/Type", json::object()), std::invalid_argument);
  EXPECT_THROW(server_->Publish(operator_api::kOperatorCommandTopic, operator_api::kOperatorCommandType,
                                json::object()),
               std::invalid_argument);
  EXPECT_THROW(server_->Publish("/new", "x/Y", json::array()), std::invalid_argument);
  server_->Publish("/new", "x/Y", json::object());   // advertises /new
  auto c = Connect();
  c->Send({{"op", "subscribe"}, {"topic", "/new"}});
  Sync(*c);
  EXPECT_EQ(c->CountOp("status"), 0u);
}

TEST_F(RosbridgeServer, OversizedFrameClosesOnlyThatConnection) {
  ServerParams p;
  p.max_message_bytes = 1024;
  Start(p);
  auto big = Connect();
  auto small = Connect();
  big->Send({{"op", "publish"}, {"topic", operator_api::kOperatorCommandTopic}, {"msg", {{"data", std::string(4096, 'x')}}}});
  EXPECT_TRUE(big->WaitClosed(5s));
  EXPECT_EQ(big->close_code(), 1009);
  EXPECT_EQ(big->close_reason(), "A message was too large");   // websocketpp's reason for 1009
  Sync(*small);
  EXPECT_TRUE(small->open());
}

TEST_F(RosbridgeServer, ClientsBeyondTheLimitAreRefused) {
  ServerParams p;
  p.max_clients = 2;
  Start(p);
  auto a = Connect();
  auto b = Connect();
  Sync(*a);
  Sync(*b);
  WsClient c(server_->port());
  EXPECT_FALSE(c.open());
  EXPECT_EQ(c.http_status(), 503);
  EXPECT_NE(c.http_reason().find("2 clients connected, max_clients = 2"), std::string::npos) << c.http_reason();
  EXPECT_NE(c.http_body().find("max_clients = 2"), std::string::npos) << c.http_body();
  b.reset();
  // The slot frees once the close is processed.
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (server_->Stats().clients > 1 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  WsClient d(server_->port());
  EXPECT_TRUE(d.open());
}

TEST_F(RosbridgeServer, FullQueueRefusesRequests) {
  ServerParams p;
  p.max_pending_requests = 2;
  Start(p);
  auto c = Connect();
  for (int i = 0; i < 3; ++i)
    c->Send({{"op", "call_service"}, {"service", operator_api::kSkipService}, {"id", "q" + std::to_string(i)}});
  json st = StatusError(*c);
  EXPECT_EQ(st.value("id", ""), "q2");
  EXPECT_NE(st.value("msg", "").find("queue full"), std::string::npos);
  EXPECT_EQ(PollFor(2).size(), 2u);
}

TEST_F(RosbridgeServer, ShutdownClosesClientsAndIsIdempotent) {
  auto c = Connect();
  Sync(*c);
  server_->Shutdown();
  EXPECT_TRUE(c->WaitClosed(3s));
  EXPECT_EQ(c->close_code(), 1001);
  server_->Shutdown();
  operator_api::PublishTaskStatus(*server_, {});   // a no-op now
  EXPECT_TRUE(server_->Poll().empty());
}

// ---- who may talk: origins, the token, the rate

constexpr const char* kToken = "s3cret-token-0123456789";   // >= kMinTokenChars

// A private temporary folder holding token files, removed with the fixture.
class TokenFiles {
 public:
  TokenFiles() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "waco_rosbridge_test.XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~TokenFiles() { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text, mode_t mode) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    ::chmod(path.c_str(), mode);
    return path;
  }

 private:
  std::filesystem::path dir_;
};

std::string InvalidArgument(const ServerParams& p) {
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST_F(RosbridgeServer, BrowserOriginIsRefusedWith403AndTheReason) {
  WsClient page(server_->port(), {{"Origin", "https://evil.example"}});
  EXPECT_FALSE(page.open());
  EXPECT_EQ(page.http_status(), 403);
  EXPECT_NE(page.http_reason().find("Origin 'https://evil.example' is not allowed"), std::string::npos)
      << page.http_reason();
  EXPECT_NE(page.http_body().find("allowed_origins is empty"), std::string::npos) << page.http_body();
  EXPECT_EQ(server_->Stats().connections, 0u);
  EXPECT_EQ(server_->Stats().refused_handshakes, 1u);
  auto cli = Connect();   // no Origin: a command-line client
  Sync(*cli);
}

TEST_F(RosbridgeServer, AllowedOriginIsLetInOthersAreNot) {
  ServerParams p;
  p.allowed_origins = {"https://console.example:8443"};
  Start(p);
  WsClient listed(server_->port(), {{"Origin", "https://Console.Example:8443"}});
  EXPECT_TRUE(listed.open()) << "origins compare case-insensitively";
  WsClient other_port(server_->port(), {{"Origin", "https://console.example"}});
  EXPECT_FALSE(other_port.open());
  EXPECT_EQ(other_port.http_status(), 403);
  WsClient opaque(server_->port(), {{"Origin", "null"}});   // a sandboxed page or a file:// page
  EXPECT_FALSE(opaque.open());
  EXPECT_EQ(opaque.http_status(), 403);
}

TEST_F(RosbridgeServer, MalformedNumberNamesTheFieldAndFailsTheCall) {
  auto c = Connect();
  c->SendText(R"({"op": "call_service", "service": "/waco/submit_task", "id": "n1",)"
              R"( "args": {"task": {"id": "x", "position_m": [1.7, 1e999, 1.0]}}})");
  const json st = StatusError(*c);
  EXPECT_EQ(st.value("id", ""), "n1");
  EXPECT_NE(st.value("msg", "").find("at 'args.task.position_m[1]'"), std::string::npos) << st.dump();
  EXPECT_NE(st.value("msg", "").find("1e999"), std::string::npos) << st.dump();
  auto resp = c->WaitForOp("service_response");
  ASSERT_TRUE(resp);
  EXPECT_EQ((*resp)["id"], "n1");
  EXPECT_EQ((*resp)["result"], false);
  c->SendText(R"({"op": "publish", "topic": "/waco/operator_command", "msg": {"data": NaN}})");
  EXPECT_NE(StatusError(*c).value("msg", "").find("at 'msg.data'"), std::string::npos);
  Sync(*c);
  EXPECT_TRUE(server_->Poll().empty()) << "nothing reached the robot";
}

TEST_F(RosbridgeServer, AuthWithoutATokenIsIgnored) {
  auto c = Connect();
  c->Send({{"op", "set_level"}, {"level", "warning"}});
  c->Send({{"op", "auth"}, {"mac", "anything"}});
  auto st = c->WaitForOp("status");
  ASSERT_TRUE(st);
  EXPECT_EQ(st->value("level", ""), "warning");
  EXPECT_EQ(st->value("msg", ""), "auth ignored: this server has no token");
  Sync(*c);
}

TEST_F(RosbridgeServer, RateLimitRefusesExcessMessagesWithAStatus) {
  ServerParams p;
  p.max_messages_per_s = 0.001;   // one more message every 1000 s: none within this test
  p.message_burst = 5;
  Start(p);
  auto c = Connect();
  constexpr int kSent = 12;
  for (int i = 0; i < kSent; ++i)
    c->Send({{"op", "call_service"}, {"service", operator_api::kSkipService}, {"id", "r" + std::to_string(i)}});
  for (int i = p.message_burst; i < kSent; ++i) {
    const json st = StatusError(*c);
    EXPECT_EQ(st.value("id", ""), "r" + std::to_string(i));
    EXPECT_NE(st.value("msg", "").find("rate limit, max_messages_per_s = 0.001 after a burst of message_burst = 5"),
              std::string::npos)
        << st.dump();
    auto resp = c->WaitFor([&](const json& j) { return j.value("op", "") == "service_response"; });
    ASSERT_TRUE(resp);
    EXPECT_EQ((*resp)["result"], false);
  }
  // The burst reached the robot; nothing beyond it did.
  EXPECT_EQ(PollFor(p.message_burst).size(), static_cast<std::size_t>(p.message_burst));
  EXPECT_TRUE(server_->Poll().empty());
  EXPECT_TRUE(c->open()) << "refused, not disconnected";
  EXPECT_EQ(server_->Stats().rate_limited, static_cast<std::uint64_t>(kSent - p.message_burst));
}

class RosbridgeTokenServer : public RosbridgeServer {
 protected:
  // A deadline far beyond any test's duration, unless a test sets its own.
  static constexpr double kLongAuthTimeout_s = 600.0;
  void SetUp() override {
    ServerParams p;
    p.auth_timeout_s = kLongAuthTimeout_s;
    StartWithToken(p);
  }
  void StartWithToken(ServerParams p) {
    p.token_file = files_.Write("token", std::string(kToken) + "\n", 0600);
    Start(p);
  }
  static json Auth(const std::string& mac) {
    // roslib's Ros.authenticate(mac, client, dest, rand, t, level, end) fields.
    return {{"op", "auth"}, {"mac", mac}, {"client", "127.0.0.1"}, {"dest", "127.0.0.1"},
            {"rand", "r"},  {"t", 0},     {"level", "admin"},      {"end", 0}};
  }
  TokenFiles files_;
};

TEST_F(RosbridgeTokenServer, WithoutAuthEveryMessageIsRefusedThenTheClientIsClosed) {
  auto c = Connect();
  c->Send({{"op", "call_service"}, {"service", operator_api::kPauseService}, {"id", "p1"}});
  json st = StatusError(*c);
  EXPECT_EQ(st.value("id", ""), "p1");
  EXPECT_NE(st.value("msg", "").find("authentication required"), std::string::npos) << st.dump();
  EXPECT_NE(st.value("msg", "").find("2 of max_auth_attempts = 3 attempts left"), std::string::npos) << st.dump();
  auto resp = c->WaitForOp("service_response");
  ASSERT_TRUE(resp) << "the call fails at once: its callback never hangs";
  EXPECT_EQ((*resp)["result"], false);
  c->Send({{"op", "subscribe"}, {"topic", operator_api::kRobotStateTopic}});
  c->Send({{"op", "publish"}, {"topic", operator_api::kOperatorCommandTopic}, {"msg", {{"data", "abort"}}}});
  EXPECT_TRUE(c->WaitClosed(10s));
  EXPECT_EQ(c->close_code(), 1008);
  EXPECT_EQ(c->close_reason(), "not authenticated after max_auth_attempts = 3 messages");
  EXPECT_TRUE(server_->Poll().empty()) << "nothing reached the robot";
  EXPECT_EQ(server_->Stats().auth_refusals, 3u);
  operator_api::PublishRobotState(*server_, {});
  EXPECT_FALSE(c->WaitForOp("publish", 100ms));
}

TEST_F(RosbridgeTokenServer, WrongTokenIsRefused) {
  auto c = Connect();
  c->Send(Auth(std::string(kToken) + "x"));
  EXPECT_NE(StatusError(*c).value("msg", "").find("auth refused: wrong token"), std::string::npos);
  c->Send(Auth(""));
  EXPECT_NE(StatusError(*c).value("msg", "").find("auth refused: wrong token"), std::string::npos);
  c->SendText("{\"op\": \"auth\", \"mac\": ");   // malformed: one more attempt
  EXPECT_NE(StatusError(*c).value("msg", "").find("malformed JSON"), std::string::npos);
  EXPECT_TRUE(c->WaitClosed(10s));
  EXPECT_EQ(c->close_code(), 1008);
}

TEST_F(RosbridgeTokenServer, MacMustBeAString) {
  auto c = Connect();
  c->Send({{"op", "auth"}, {"mac", 12345}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("'mac' (the token) must be a string"), std::string::npos);
  c->Send({{"op", "auth"}});
  EXPECT_NE(StatusError(*c).value("msg", "").find("'mac' (the token) must be a string"), std::string::npos);
}

TEST_F(RosbridgeTokenServer, RightTokenOpensTheProtocol) {
  auto c = Connect();
  c->Send(Auth(kToken));
  Sync(*c);   // a service call answered
  EXPECT_EQ(c->CountOp("status"), 0u);
  c->Send(Auth(kToken));   // again: ignored
  Sync(*c);
  EXPECT_TRUE(c->open());
  // Another client is not authenticated by the first one.
  auto d = Connect();
  d->Send({{"op", "call_service"}, {"service", kPing}, {"id", "d1"}});
  EXPECT_NE(StatusError(*d).value("msg", "").find("authentication required"), std::string::npos);
}

TEST_F(RosbridgeTokenServer, SilentClientIsClosedAtTheDeadline) {
  ServerParams p;
  p.auth_timeout_s = 0.5;
  StartWithToken(p);
  auto c = Connect();
  EXPECT_TRUE(c->WaitClosed(20s));
  EXPECT_EQ(c->close_code(), 1008);
  EXPECT_NE(c->close_reason().find("not authenticated within auth_timeout_s = 0.5 s"), std::string::npos)
      << c->close_reason();
  // An authenticated client is not closed by its (cancelled) deadline; 3 s is
  // ample to authenticate even on a loaded machine.
  p.auth_timeout_s = 3.0;
  StartWithToken(p);
  auto d = Connect();
  d->Send(Auth(kToken));
  Sync(*d);
  EXPECT_FALSE(d->WaitClosed(4s));
}

TEST(RosbridgeServerParams, NonLoopbackBindNeedsAToken) {
  ServerParams p;
  p.host = "0.0.0.0";
  const std::string what = InvalidArgument(p);
  EXPECT_EQ(what.rfind("token_file: host '0.0.0.0' is not a loopback address", 0), 0u) << what;
  p.host = "192.168.1.20";
  EXPECT_NE(InvalidArgument(p), "");
  p.host = "robot.local";   // a name is not known to be loopback
  EXPECT_NE(InvalidArgument(p), "");
  for (const char* loopback : {"127.0.0.1", "127.0.1.1", "::1", "localhost"}) {
    p.host = loopback;
    EXPECT_EQ(InvalidArgument(p), "") << loopback;
  }
  TokenFiles files;
  p.host = "0.0.0.0";
  p.token_file = files.Write("token", kToken, 0600);
  EXPECT_EQ(InvalidArgument(p), "");
  EXPECT_EQ(ReadTokenFile(p.token_file), kToken);
}

TEST(RosbridgeServerParams, TokenFileMustBeTheOwnersAloneAndHoldAToken) {
  TokenFiles files;
  ServerParams p;
  p.token_file = files.Write("shared", kToken, 0644);
  EXPECT_NE(InvalidArgument(p).find("mode 0644 lets group or others at the token"), std::string::npos)
      << InvalidArgument(p);
  p.token_file = files.Write("group_writable", kToken, 0620);
  EXPECT_NE(InvalidArgument(p).find("mode 0620"), std::string::npos);
  p.token_file = files.Write("short", "abc\n", 0600);
  EXPECT_NE(InvalidArgument(p).find("at least 16 printable characters"), std::string::npos) << InvalidArgument(p);
  p.token_file = files.Write("empty", "", 0400);
  EXPECT_NE(InvalidArgument(p).find("at least 16"), std::string::npos);
  p.token_file = "relative/token";
  EXPECT_NE(InvalidArgument(p).find("must be an absolute path"), std::string::npos);
  p.token_file = files.Write("x", kToken, 0600) + ".missing";
  EXPECT_NE(InvalidArgument(p).find("cannot be read"), std::string::npos);
  p.token_file = files.Write("crlf", std::string(kToken) + " \r\nsecond line\n", 0400);
  EXPECT_EQ(InvalidArgument(p), "");
  EXPECT_EQ(ReadTokenFile(p.token_file), kToken) << "the first line, trailing whitespace cut";
  p.token_file = files.Write("shared", kToken, 0644);
  EXPECT_THROW(Server s(p), std::invalid_argument) << "the server refuses to start";
}

TEST(RosbridgeServerParams, LimitsAndOriginsAreChecked) {
  auto refused = [](auto&& set) {
    ServerParams p;
    set(p);
    return InvalidArgument(p);
  };
  EXPECT_NE(refused([](ServerParams& p) { p.max_messages_per_s = 0.0; }).find("max_messages_per_s"), std::string::npos);
  EXPECT_NE(refused([](ServerParams& p) { p.max_messages_per_s = std::nan(""); }), "");
  EXPECT_NE(refused([](ServerParams& p) { p.message_burst = 0; }).find("message_burst"), std::string::npos);
  EXPECT_NE(refused([](ServerParams& p) { p.auth_timeout_s = -1.0; }).find("auth_timeout_s"), std::string::npos);
  EXPECT_NE(refused([](ServerParams& p) { p.max_auth_attempts = 0; }).find("max_auth_attempts"), std::string::npos);
  for (const char* bad : {"*", "console.example", "https://console.example/", "https://", "ftp://x", "null",
                          "https://a b"})
    EXPECT_NE(refused([&](ServerParams& p) { p.allowed_origins = {bad}; }).find("allowed_origins"), std::string::npos)
        << bad;
  EXPECT_EQ(refused([](ServerParams& p) { p.allowed_origins = {"http://localhost:8080", "https://c.example"}; }), "");
}

TEST(RosbridgeServerParams, ValidateNamesTheField) {
  ServerParams p;
  p.port = 70000;
  try {
    p.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("port"), std::string::npos);
  }
  p = {};
  p.max_clients = 0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  EXPECT_NO_THROW(ServerParams{}.Validate());
  EXPECT_EQ(ServerParams{}.host, "127.0.0.1");
}

TEST(RosbridgeServerBind, PortInUseThrows) {
  ServerParams p;
  p.port = 0;
  Server a(p);
  p.port = a.port();
  EXPECT_THROW(Server b(p), std::runtime_error);
}

}  // namespace
}  // namespace waco::rosbridge
