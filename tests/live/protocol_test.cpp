// The bytes of the Foxglove WebSocket protocol v1 (waco/live/protocol.hpp)
// against the specification's layouts (foxglove/ws-protocol docs/spec.md).

#include "waco/live/protocol.hpp"

#include <gtest/gtest.h>

#include <string>

namespace waco::live::protocol {
namespace {

using nlohmann::json;

std::string Bytes(std::initializer_list<int> b) {
  std::string s;
  for (int v : b) s.push_back(static_cast<char>(v));
  return s;
}

TEST(LiveProtocol, MessageDataIsOpcodeSubscriptionTimeThenPayload) {
  const std::string frame = MessageDataFrame(0x04030201u, 0x0807060504030201ull, "xyz");
  EXPECT_EQ(frame, Bytes({0x01, 0x01, 0x02, 0x03, 0x04, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08}) + "xyz");
  std::string patched = frame;
  WriteSubscriptionId(patched, 0xA0B0C0D0u);
  EXPECT_EQ(patched.substr(1, 4), Bytes({0xD0, 0xC0, 0xB0, 0xA0}));
  EXPECT_EQ(patched.substr(5), frame.substr(5));
  std::string too_short = "ab";
  EXPECT_THROW(WriteSubscriptionId(too_short, 1), std::invalid_argument);
}

TEST(LiveProtocol, TimeIsOpcodeTwoThenNanoseconds) {
  EXPECT_EQ(TimeFrame(1'000'000'001ull), Bytes({0x02, 0x01, 0xCA, 0x9A, 0x3B, 0, 0, 0, 0}));
}

TEST(LiveProtocol, ServerInfoAndAdvertiseFields) {
  const json info = json::parse(ServerInfoMessage("twin", true, "s1"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "twin");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  EXPECT_EQ(info["sessionId"], "s1");
  EXPECT_EQ(json::parse(ServerInfoMessage("twin", false, "s1"))["capabilities"], json::array());

  mcap::Schema schema{3, "foxglove.Log", "jsonschema", R"({"type":"object"})"};
  mcap::Channel channel{9, 3, "/log", "json", {}};
  const json entry = ChannelEntry(channel, &schema);
  EXPECT_EQ(entry, json({{"id", 9}, {"topic", "/log"}, {"encoding", "json"}, {"schemaName", "foxglove.Log"},
                         {"schema", R"({"type":"object"})"}, {"schemaEncoding", "jsonschema"}}));
  const json bare = ChannelEntry(channel, nullptr);
  EXPECT_EQ(bare["schemaName"], "");
  EXPECT_FALSE(bare.contains("schemaEncoding"));
  EXPECT_EQ(json::parse(AdvertiseMessage({entry}))["channels"][0], entry);
  EXPECT_EQ(json::parse(UnadvertiseMessage({9, 4})), json({{"op", "unadvertise"}, {"channelIds", {9, 4}}}));
  EXPECT_EQ(json::parse(StatusMessage(StatusLevel::kWarning, "w")), json({{"op", "status"}, {"level", 1}, {"message", "w"}}));
  EXPECT_FALSE(IsTextSchemaEncoding("protobuf"));
  EXPECT_TRUE(IsTextSchemaEncoding("jsonschema"));
}

TEST(LiveProtocol, ParsesSubscribeAndUnsubscribe) {
  const ClientMessage sub = ParseClientMessage(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":4294967295,"channelId":5}]})", true, 8);
  ASSERT_EQ(sub.op, ClientMessage::Op::kSubscribe);
  ASSERT_EQ(sub.subscribe.size(), 2u);
  EXPECT_EQ(sub.subscribe[1].subscription_id, 4294967295u);
  EXPECT_EQ(sub.subscribe[1].channel_id, 5u);
  const ClientMessage unsub = ParseClientMessage(R"({"op":"unsubscribe","subscriptionIds":[0,7]})", true, 8);
  ASSERT_EQ(unsub.op, ClientMessage::Op::kUnsubscribe);
  EXPECT_EQ(unsub.unsubscribe, (std::vector<std::uint32_t>{0, 7}));
}

// Every refusal names what was wrong.
TEST(LiveProtocol, RefusesMalformedMessagesNamingTheProblem) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"not json", "not JSON"},
      {"[1]", "got a array"},
      {R"({"op":5})", "string 'op'"},
      {R"({"op":"getParameters"})", "'parameters' capability"},
      {R"({"op":"advertise","channels":[]})", "'clientPublish' capability"},
      {R"({"op":"dance"})", "unknown op \"dance\""},
      {R"({"op":"subscribe"})", "'subscriptions' is missing"},
      {R"({"op":"subscribe","subscriptions":{}})", "must be an array"},
      {R"({"op":"subscribe","subscriptions":[7]})", "subscriptions[0] must be an object"},
      {R"({"op":"subscribe","subscriptions":[{"id":1}]})", "subscriptions[0].channelId is missing"},
      {R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", "subscriptions[0].id must be an unsigned 32-bit"},
      {R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})", "subscriptions[0].id must be"},
      {R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1.5}]})", "subscriptions[0].channelId must be"},
      {R"({"op":"unsubscribe","subscriptionIds":["a"]})", "subscriptionIds[0].id must be"},
      {"[[[[[[[[[[1]]]]]]]]]]", "max_json_depth = 8"},
  };
  for (const auto& [text, want] : cases) {
    try {
      ParseClientMessage(text, true, 8);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << text << " -> " << e.what();
    }
  }
  try {
    ParseClientMessage(Bytes({0x01, 0, 0, 0, 0}), false, 8);
    ADD_FAILURE() << "accepted a binary frame";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("opcode 0x01, 5 bytes"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace waco::live::protocol
