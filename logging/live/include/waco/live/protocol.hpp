#pragma once
// The bytes of the Foxglove WebSocket protocol v1 (subprotocol
// `foxglove.websocket.v1`, foxglove/ws-protocol docs/spec.md) that
// waco/live/server.hpp speaks: the server's JSON messages and binary frames,
// and the parsing of a client's messages. Pure functions, any thread; all
// integers in binary frames are little-endian, times in nanoseconds.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "waco/mcap/sink.hpp"

namespace waco::live::protocol {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;   // server -> client: subscription u32, time u64, payload
inline constexpr std::uint8_t kTimeOpcode = 0x02;          // server -> client: time u64
inline constexpr std::size_t kMessageDataHeaderBytes = 1 + 4 + 8;
inline constexpr std::size_t kTimeFrameBytes = 1 + 8;
inline constexpr const char* kTimeCapability = "time";

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

// {"op":"serverInfo", name, capabilities (["time"] when `time_capability`),
// supportedEncodings: [], sessionId}.
std::string ServerInfoMessage(const std::string& name, bool time_capability, const std::string& session_id);
// One entry of an advertise message: id, topic, encoding (the channel's
// message encoding), schemaName, schema (the schema's text), schemaEncoding;
// without a schema (nullptr) schemaName and schema are "" and schemaEncoding is absent.
nlohmann::json ChannelEntry(const mcap::Channel& channel, const mcap::Schema* schema);
// Whether a schema's text can go into an advertise message as it is: every
// encoding but the binary ones (protobuf, flatbuffer), which the protocol
// wants base64-encoded.
bool IsTextSchemaEncoding(const std::string& schema_encoding);
std::string AdvertiseMessage(const std::vector<nlohmann::json>& channel_entries);
std::string UnadvertiseMessage(const std::vector<std::uint16_t>& channel_ids);
std::string StatusMessage(StatusLevel level, const std::string& message);

// Binary frames. WriteSubscriptionId patches the id of a message-data frame
// (so that one frame serves every subscriber).
std::string MessageDataFrame(std::uint32_t subscription_id, std::uint64_t t_ns, std::string_view payload);
void WriteSubscriptionId(std::string& message_data_frame, std::uint32_t subscription_id);
std::string TimeFrame(std::uint64_t t_ns);

// A client's message that cannot be acted on; what() says why (for a status message).
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SubscriptionRequest {
  std::uint32_t subscription_id = 0;
  std::uint32_t channel_id = 0;   // as the client sent it; may name no channel
};

struct ClientMessage {
  enum class Op { kSubscribe, kUnsubscribe };
  Op op = Op::kSubscribe;
  std::vector<SubscriptionRequest> subscribe;   // kSubscribe
  std::vector<std::uint32_t> unsubscribe;       // kUnsubscribe: subscription ids
};

// Parses one frame from a client (`is_text`: a text frame). Throws
// ProtocolError for a binary frame, JSON nested deeper than `max_json_depth`,
// text that is not JSON, not an object or has no string "op", an op of a
// capability this server does not have (naming it), an unknown op, and a
// subscribe / unsubscribe whose fields are missing or not unsigned 32-bit
// integers (naming the field, e.g. "subscriptions[2].channelId").
ClientMessage ParseClientMessage(std::string_view payload, bool is_text, std::size_t max_json_depth);

}  // namespace waco::live::protocol
