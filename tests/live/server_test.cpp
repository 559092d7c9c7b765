// The live Foxglove WebSocket server (waco/live/server.hpp) with a raw
// WebSocket client: the handshake, serverInfo, advertise / unadvertise,
// subscribe, the messageData and time bytes, refusals of malformed input,
// the limits, the bounded queue, shutdown.

#include "waco/live/server.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "rosbridge/ws_client.hpp"
#include "waco/live/protocol.hpp"
#include "waco/mcap/sink.hpp"

namespace waco::live {
namespace {

using Client = rosbridge::testing::WsClient;
using nlohmann::json;
using namespace std::chrono_literals;

const std::map<std::string, std::string> kFoxglove = {{"Sec-WebSocket-Protocol", protocol::kSubprotocol}};
constexpr const char* kSchemaText = R"({"type":"object","properties":{"level":{"type":"integer"}}})";

ServerParams AnyPort() {
  ServerParams p;
  p.port = 0;
  return p;
}

std::uint64_t LittleEndian(const std::string& bytes, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

bool IsMessageData(const std::string& b) { return !b.empty() && b[0] == protocol::kMessageDataOpcode; }
bool IsTime(const std::string& b) { return !b.empty() && b[0] == protocol::kTimeOpcode; }

// The server handles a client's messages in order: once the answer to a probe
// arrives, everything sent before it has been acted on.
void Sync(Client& c) {
  c.Send({{"op", "sync_probe"}});
  ASSERT_TRUE(c.WaitFor([](const json& j) {
    return j.value("op", "") == "status" && j.value("message", "").find("sync_probe") != std::string::npos;
  })) << "no answer to the probe";
}

std::optional<json> WaitStatus(Client& c, int level) {
  return c.WaitFor([level](const json& j) { return j.value("op", "") == "status" && j.value("level", -1) == level; });
}

// A server with one schema and channel 1 ("/log") registered through a Bus.
struct Fixture {
  explicit Fixture(const ServerParams& p = AnyPort()) : server(p) {
    bus.Attach(&server);
    schema = bus.AddSchema("foxglove.Log", "jsonschema", kSchemaText);
    channel = bus.AddChannel(schema, "/log", "json");
  }
  std::unique_ptr<Client> Connect() {
    auto c = std::make_unique<Client>(server.port(), kFoxglove);
    EXPECT_TRUE(c->open());
    EXPECT_TRUE(c->WaitForOp("serverInfo"));
    EXPECT_TRUE(c->WaitForOp("advertise"));
    return c;
  }
  void Subscribe(Client& c, std::uint32_t id, std::uint16_t ch) {
    c.Send({{"op", "subscribe"}, {"subscriptions", {{{"id", id}, {"channelId", ch}}}}});
    Sync(c);
  }
  Server server;
  mcap::Bus bus;
  std::uint16_t schema = 0, channel = 0;
};

TEST(LiveServer, RefusesAHandshakeWithoutTheSubprotocol) {
  Server server(AnyPort());
  Client c(server.port());
  EXPECT_FALSE(c.open());
  EXPECT_EQ(c.http_status(), 400);
  EXPECT_NE(c.http_body().find("foxglove.websocket.v1"), std::string::npos) << c.http_body();
  EXPECT_EQ(server.Stats().refused_handshakes, 1u);
}

TEST(LiveServer, SendsServerInfoThenEveryChannelOnConnect) {
  Fixture f;
  Client c(f.server.port(), kFoxglove);
  ASSERT_TRUE(c.open());
  const auto info = c.WaitForOp("serverInfo");
  ASSERT_TRUE(info);
  EXPECT_EQ((*info)["name"], "waco-twin");
  EXPECT_EQ((*info)["capabilities"], json::array({"time"}));
  const auto adv = c.WaitForOp("advertise");
  ASSERT_TRUE(adv);
  ASSERT_EQ((*adv)["channels"].size(), 1u);
  const json& ch = (*adv)["channels"][0];
  EXPECT_EQ(ch["id"], f.channel);
  EXPECT_EQ(ch["topic"], "/log");
  EXPECT_EQ(ch["encoding"], "json");
  EXPECT_EQ(ch["schemaName"], "foxglove.Log");
  EXPECT_EQ(ch["schemaEncoding"], "jsonschema");
  EXPECT_EQ(ch["schema"], kSchemaText);
}

TEST(LiveServer, AdvertisesNewChannelsAndUnadvertisesRemovedOnes) {
  Fixture f;
  auto c = f.Connect();
  const std::uint16_t pose = f.bus.AddChannel(0, "/pose", "json");
  const auto adv = c->WaitForOp("advertise");
  ASSERT_TRUE(adv);
  EXPECT_EQ((*adv)["channels"][0]["topic"], "/pose");
  EXPECT_EQ((*adv)["channels"][0]["schemaName"], "");
  f.Subscribe(*c, 3, pose);
  f.server.RemoveChannel(pose);
  const auto unadv = c->WaitForOp("unadvertise");
  ASSERT_TRUE(unadv);
  EXPECT_EQ((*unadv)["channelIds"], json::array({pose}));
  // Its subscription ended with it: a message on it reaches no one.
  f.bus.Write(pose, 1, 1, "{}");
  f.Subscribe(*c, 4, f.channel);   // and the id space is the client's again
  EXPECT_FALSE(c->WaitForBinary(IsMessageData, 200ms));
}

TEST(LiveServer, SendsMessageDataWithTheSubscriptionIdAndLogTime) {
  Fixture f;
  auto c = f.Connect();
  f.Subscribe(*c, 7, f.channel);
  const std::uint64_t t_ns = 123'456'789'012ull;
  const std::string payload = R"({"level":2})";
  f.bus.Write(f.channel, t_ns, t_ns, payload);
  const auto data = c->WaitForBinary(IsMessageData);
  ASSERT_TRUE(data);
  ASSERT_EQ(data->size(), protocol::kMessageDataHeaderBytes + payload.size());
  EXPECT_EQ(LittleEndian(*data, 1, 4), 7u);
  EXPECT_EQ(LittleEndian(*data, 5, 8), t_ns);
  EXPECT_EQ(data->substr(protocol::kMessageDataHeaderBytes), payload);
  const auto time = c->WaitForBinary(IsTime);
  ASSERT_TRUE(time);
  ASSERT_EQ(time->size(), protocol::kTimeFrameBytes);
  EXPECT_EQ(LittleEndian(*time, 1, 8), t_ns);
  EXPECT_EQ(f.server.Stats().messages_sent, 1u);
}

// What a channel wrote at its first log time (static data: the scene, the
// static frames) reaches clients that subscribe later; once it writes at a
// later time, nothing is replayed.
TEST(LiveServer, ALateSubscriberGetsAChannelsFirstTimeMessages) {
  Fixture f;
  const std::uint16_t frames = f.bus.AddChannel(f.schema, "/tf_static", "json");
  f.bus.Write(frames, 11, 11, R"({"level":1})");
  f.bus.Write(frames, 11, 11, R"({"level":2})");
  auto c = f.Connect();
  f.Subscribe(*c, 5, frames);
  for (const char* want : {R"({"level":1})", R"({"level":2})"}) {
    const auto latched = c->WaitForBinary(IsMessageData);
    ASSERT_TRUE(latched);
    EXPECT_EQ(LittleEndian(*latched, 1, 4), 5u);
    EXPECT_EQ(LittleEndian(*latched, 5, 8), 11u);
    EXPECT_EQ(latched->substr(protocol::kMessageDataHeaderBytes), want);
  }

  f.bus.Write(f.channel, 1, 1, "{}");   // channel 1 at two times, nobody subscribed
  f.bus.Write(f.channel, 2, 2, "{}");
  auto late = f.Connect();
  f.Subscribe(*late, 6, f.channel);
  EXPECT_FALSE(late->WaitForBinary(IsMessageData, 200ms));
  EXPECT_EQ(f.server.Stats().messages_sent, 2u);
}

// A channel registered and written at once (as the run's static content is)
// is known on the network thread before its message: every one is latched.
TEST(LiveServer, ChannelsWrittenRightAfterTheyAreAddedAreAllLatched) {
  Fixture f;
  auto early = f.Connect();   // the network thread is busy advertising to it meanwhile
  constexpr int kChannels = 50;
  std::vector<std::uint16_t> ids;
  for (int i = 0; i < kChannels; ++i) {
    ids.push_back(f.bus.AddChannel(f.schema, "/static/" + std::to_string(i), "json"));
    f.bus.Write(ids.back(), 0, 0, "{}");
  }
  auto late = f.Connect();
  json subs = json::array();
  for (std::size_t i = 0; i < ids.size(); ++i) subs.push_back({{"id", i}, {"channelId", ids[i]}});
  late->Send({{"op", "subscribe"}, {"subscriptions", subs}});
  Sync(*late);
  for (int i = 0; i < kChannels; ++i) ASSERT_TRUE(late->WaitForBinary(IsMessageData, 1s)) << "message " << i;
}

TEST(LiveServer, LatchingStopsAtItsLimit) {
  ServerParams p = AnyPort();
  p.latch_max_messages = 1;
  Fixture f(p);
  f.bus.Write(f.channel, 7, 7, "{}");
  f.bus.Write(f.channel, 7, 7, "{}");   // beyond latch_max_messages: the channel is not latched
  auto c = f.Connect();
  f.Subscribe(*c, 1, f.channel);
  EXPECT_FALSE(c->WaitForBinary(IsMessageData, 200ms));
}

TEST(LiveServer, TwoClientsEachGetTheirOwnSubscriptionIds) {
  Fixture f;
  auto a = f.Connect();
  auto b = f.Connect();
  f.Subscribe(*a, 1, f.channel);
  f.Subscribe(*b, 99, f.channel);
  f.bus.Write(f.channel, 5, 5, "{}");
  const auto da = a->WaitForBinary(IsMessageData), db = b->WaitForBinary(IsMessageData);
  ASSERT_TRUE(da && db);
  EXPECT_EQ(LittleEndian(*da, 1, 4), 1u);
  EXPECT_EQ(LittleEndian(*db, 1, 4), 99u);
  EXPECT_EQ(f.server.Stats().clients_peak, 2);
}

TEST(LiveServer, UnsubscribedChannelsAreNotQueued) {
  Fixture f;
  auto c = f.Connect();
  f.Subscribe(*c, 1, f.channel);
  c->Send({{"op", "unsubscribe"}, {"subscriptionIds", {1}}});
  Sync(*c);
  for (int i = 0; i < 1000; ++i) f.bus.Write(f.channel, i, i, "{}");
  EXPECT_FALSE(c->WaitForBinary(IsMessageData, 200ms));
  EXPECT_EQ(f.server.Stats().messages_unsubscribed, 1000u);
  EXPECT_EQ(f.server.Stats().messages_sent, 0u);
}

// Every malformed message gets a status error; the connection and the
// server go on (a valid subscribe afterwards works).
TEST(LiveServer, RefusesMalformedMessagesWithAStatusAndGoesOn) {
  Fixture f;
  auto c = f.Connect();
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{not json", "not JSON"},
      {"[]", "JSON object"},
      {R"({"op":"setParameters","parameters":[]})", "'parameters' capability"},
      {R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":-3}]})", "channelId must be an unsigned"},
      {R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":77}]})", "channel 77 is not advertised"},
      {R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":70000}]})", "channel 70000 is not advertised"},
      {std::string(40, '[') + std::string(40, ']'), "max_json_depth"},
  };
  for (const auto& [text, want] : bad) {
    c->SendText(text);
    const auto status = WaitStatus(*c, 2);
    ASSERT_TRUE(status) << text;
    EXPECT_NE((*status)["message"].get<std::string>().find(want), std::string::npos) << text << " -> " << *status;
  }
  c->SendBinary(std::string("\x01\x05\x00\x00\x00", 5));
  const auto binary = WaitStatus(*c, 2);
  ASSERT_TRUE(binary);
  EXPECT_NE((*binary)["message"].get<std::string>().find("binary message"), std::string::npos);

  f.Subscribe(*c, 1, f.channel);
  c->Send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", f.channel}}}}});
  const auto reused = WaitStatus(*c, 2);
  ASSERT_TRUE(reused);
  EXPECT_NE((*reused)["message"].get<std::string>().find("in use"), std::string::npos) << *reused;
  c->Send({{"op", "subscribe"}, {"subscriptions", {{{"id", 2}, {"channelId", f.channel}}}}});
  const auto twice = WaitStatus(*c, 2);
  ASSERT_TRUE(twice);
  EXPECT_NE((*twice)["message"].get<std::string>().find("already subscribed"), std::string::npos) << *twice;
  c->Send({{"op", "unsubscribe"}, {"subscriptionIds", {42}}});
  const auto warning = WaitStatus(*c, 1);
  ASSERT_TRUE(warning);
  EXPECT_NE((*warning)["message"].get<std::string>().find("42"), std::string::npos);

  f.bus.Write(f.channel, 1, 1, "{}");
  const auto data = c->WaitForBinary(IsMessageData);
  ASSERT_TRUE(data);
  EXPECT_EQ(LittleEndian(*data, 1, 4), 1u);   // subscription 1 survived the refused ones
  EXPECT_TRUE(c->open());
  EXPECT_EQ(f.server.Stats().internal_errors, 0u);
}

TEST(LiveServer, ClosesAConnectionSendingAnOversizedFrame) {
  ServerParams p = AnyPort();
  p.max_message_bytes = 256;
  Fixture f(p);
  auto c = f.Connect();
  c->SendText(R"({"op":"subscribe","subscriptions":[],"pad":")" + std::string(300, 'x') + "\"}");
  ASSERT_TRUE(c->WaitClosed(5s));
  EXPECT_EQ(c->close_code(), 1009);
}

TEST(LiveServer, RefusesClientsBeyondMaxClients) {
  ServerParams p = AnyPort();
  p.max_clients = 1;
  Fixture f(p);
  auto first = f.Connect();
  Client second(f.server.port(), kFoxglove);
  EXPECT_FALSE(second.open());
  EXPECT_EQ(second.http_status(), 503);
  EXPECT_NE(second.http_body().find("max_clients = 1"), std::string::npos) << second.http_body();
}

TEST(LiveServer, AFullQueueDropsAndCounts) {
  ServerParams p = AnyPort();
  p.queue_bytes = 8;
  Fixture f(p);
  f.bus.Write(f.channel, 1, 1, "{}");   // the messages that (un)latch a channel: never dropped
  f.bus.Write(f.channel, 2, 2, "{}");
  auto c = f.Connect();
  f.Subscribe(*c, 1, f.channel);
  f.bus.Write(f.channel, 3, 3, "123456789");   // 9 bytes > queue_bytes: never fits
  EXPECT_EQ(f.server.Stats().dropped_queue_full, 1u);
  f.bus.Write(f.channel, 4, 4, "1234");
  ASSERT_TRUE(c->WaitForBinary(IsMessageData));
  EXPECT_EQ(f.server.Stats().messages_sent, 1u);
}

// A client whose send buffer is over the limit misses messages (counted)
// instead of the server buffering without bound; every message is either
// sent to it or counted as dropped for it.
TEST(LiveServer, ASlowClientMissesMessagesInsteadOfGrowingMemory) {
  ServerParams p = AnyPort();
  p.max_send_buffer_bytes = 1;
  Fixture f(p);
  auto c = f.Connect();
  f.Subscribe(*c, 1, f.channel);
  constexpr int kMessages = 200;
  const std::string big(100'000, 'x');
  for (int i = 0; i < kMessages; ++i) f.bus.Write(f.channel, i, i, big);
  f.server.Shutdown();   // sends what is queued first
  const ServerStats s = f.server.Stats();
  EXPECT_GT(s.dropped_slow_client, 0u);
  EXPECT_GT(s.messages_sent, 0u);
  EXPECT_EQ(s.messages_sent + s.dropped_slow_client + s.dropped_queue_full, static_cast<std::uint64_t>(kMessages));
}

TEST(LiveServer, ShutdownUnadvertisesAndClosesGoingAway) {
  Fixture f;
  auto c = f.Connect();
  f.server.Shutdown();
  const auto unadv = c->WaitForOp("unadvertise");
  ASSERT_TRUE(unadv);
  EXPECT_EQ((*unadv)["channelIds"], json::array({f.channel}));
  ASSERT_TRUE(c->WaitClosed(5s));
  EXPECT_EQ(c->close_code(), 1001);
  f.bus.Write(f.channel, 1, 1, "{}");   // a no-op now
  f.server.Shutdown();                  // idempotent
}

TEST(LiveServer, ValidatesItsParametersAndReportsTheBoundPort) {
  ServerParams p = AnyPort();
  p.host = "0.0.0.0";
  try {
    Server s(p);
    FAIL() << "accepted a non-loopback host";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("host = '0.0.0.0'"), std::string::npos) << e.what();
  }
  p = AnyPort();
  p.port = 70000;
  EXPECT_THROW(Server{p}, std::invalid_argument);
  Server first(AnyPort());
  EXPECT_GT(first.port(), 0);
  ServerParams same;
  same.port = first.port();
  try {
    Server second(same);
    FAIL() << "bound a port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(first.port())), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace waco::live
