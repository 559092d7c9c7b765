#include "waco/live/protocol.hpp"

#include <cstdio>
#include <limits>
#include <map>

#include "waco/common/json_depth.hpp"

namespace waco::live::protocol {

namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxQuotedChars = 80;   // of a client's text quoted back in a status message

// Text from the producer or a client may hold invalid UTF-8: replaced, never thrown on.
std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string Quoted(std::string_view text) {
  std::string q(text.substr(0, kMaxQuotedChars));
  if (text.size() > kMaxQuotedChars) q += "...";
  return Dump(json(q));
}

void PutLittleEndian(std::string& bytes, std::size_t at, std::uint64_t value, int n_bytes) {
  for (int i = 0; i < n_bytes; ++i) bytes[at + i] = static_cast<char>((value >> (8 * i)) & 0xffu);
}

// The capability a client op of the specification needs (none of which this
// server advertises besides subscribe / unsubscribe, which need none).
const std::map<std::string, std::string>& OpsOfCapabilities() {
  static const std::map<std::string, std::string> ops = {
      {"advertise", "clientPublish"},
      {"unadvertise", "clientPublish"},
      {"getParameters", "parameters"},
      {"setParameters", "parameters"},
      {"subscribeParameterUpdates", "parametersSubscribe"},
      {"unsubscribeParameterUpdates", "parametersSubscribe"},
      {"subscribeConnectionGraph", "connectionGraph"},
      {"unsubscribeConnectionGraph", "connectionGraph"},
      {"fetchAsset", "assets"},
  };
  return ops;
}

std::uint32_t UnsignedField(const json& object, const char* field, const std::string& where) {
  const auto it = object.find(field);
  if (it == object.end()) throw ProtocolError(where + "." + field + " is missing");
  if (!it->is_number_unsigned() || it->get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max())
    throw ProtocolError(where + "." + field + " must be an unsigned 32-bit integer, got " + Quoted(Dump(*it)));
  return it->get<std::uint32_t>();
}

const json& ArrayField(const json& message, const char* field, const std::string& op) {
  const auto it = message.find(field);
  if (it == message.end()) throw ProtocolError(op + ": the field '" + field + "' is missing");
  if (!it->is_array())
    throw ProtocolError(op + ": '" + field + "' must be an array, got " + std::string(it->type_name()));
  return *it;
}

ClientMessage ParseSubscribe(const json& message) {
  ClientMessage out;
  out.op = ClientMessage::Op::kSubscribe;
  const json& subs = ArrayField(message, "subscriptions", "subscribe");
  for (std::size_t i = 0; i < subs.size(); ++i) {
    const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
    if (!subs[i].is_object())
      throw ProtocolError(where + " must be an object {id, channelId}, got " + std::string(subs[i].type_name()));
    out.subscribe.push_back({UnsignedField(subs[i], "id", where), UnsignedField(subs[i], "channelId", where)});
  }
  return out;
}

ClientMessage ParseUnsubscribe(const json& message) {
  ClientMessage out;
  out.op = ClientMessage::Op::kUnsubscribe;
  const json& ids = ArrayField(message, "subscriptionIds", "unsubscribe");
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const json wrapped = {{"id", ids[i]}};
    out.unsubscribe.push_back(UnsignedField(wrapped, "id", "unsubscribe: subscriptionIds[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace

std::string ServerInfoMessage(const std::string& name, bool time_capability, const std::string& session_id) {
  json caps = json::array();
  if (time_capability) caps.push_back(kTimeCapability);
  return Dump({{"op", "serverInfo"},
               {"name", name},
               {"capabilities", caps},
               {"supportedEncodings", json::array()},
               {"metadata", json::object()},
               {"sessionId", session_id}});
}

bool IsTextSchemaEncoding(const std::string& schema_encoding) {
  return schema_encoding != "protobuf" && schema_encoding != "flatbuffer";
}

json ChannelEntry(const mcap::Channel& channel, const mcap::Schema* schema) {
  json entry = {{"id", channel.id},
                {"topic", channel.topic},
                {"encoding", channel.message_encoding},
                {"schemaName", schema ? schema->name : std::string()},
                {"schema", schema ? schema->data : std::string()}};
  if (schema && !schema->encoding.empty()) entry["schemaEncoding"] = schema->encoding;
  return entry;
}

std::string AdvertiseMessage(const std::vector<json>& channel_entries) {
  return Dump({{"op", "advertise"}, {"channels", channel_entries}});
}

std::string UnadvertiseMessage(const std::vector<std::uint16_t>& channel_ids) {
  return Dump({{"op", "unadvertise"}, {"channelIds", channel_ids}});
}

std::string StatusMessage(StatusLevel level, const std::string& message) {
  return Dump({{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}});
}

std::string MessageDataFrame(std::uint32_t subscription_id, std::uint64_t t_ns, std::string_view payload) {
  std::string frame(kMessageDataHeaderBytes + payload.size(), '\0');
  frame[0] = static_cast<char>(kMessageDataOpcode);
  PutLittleEndian(frame, 1, subscription_id, 4);
  PutLittleEndian(frame, 5, t_ns, 8);
  frame.replace(kMessageDataHeaderBytes, payload.size(), payload.data(), payload.size());
  return frame;
}

void WriteSubscriptionId(std::string& message_data_frame, std::uint32_t subscription_id) {
  if (message_data_frame.size() < kMessageDataHeaderBytes)
    throw std::invalid_argument("WriteSubscriptionId: " + std::to_string(message_data_frame.size()) +
                                " bytes is shorter than a message-data header (" +
                                std::to_string(kMessageDataHeaderBytes) + ")");
  PutLittleEndian(message_data_frame, 1, subscription_id, 4);
}

std::string TimeFrame(std::uint64_t t_ns) {
  std::string frame(kTimeFrameBytes, '\0');
  frame[0] = static_cast<char>(kTimeOpcode);
  PutLittleEndian(frame, 1, t_ns, 8);
  return frame;
}

ClientMessage ParseClientMessage(std::string_view payload, bool is_text, std::size_t max_json_depth) {
  if (!is_text) {
    char opcode[8] = "none";
    if (!payload.empty()) std::snprintf(opcode, sizeof opcode, "0x%02x", static_cast<unsigned char>(payload[0]));
    throw ProtocolError("binary message (opcode " + std::string(opcode) + ", " + std::to_string(payload.size()) +
                        " bytes) refused: this server advertises neither clientPublish nor services, so clients "
                        "send text messages only");
  }
  if (const auto deep = common::FindJsonNestingBeyond(payload, max_json_depth))
    throw ProtocolError("message refused: JSON nested deeper than max_json_depth = " + std::to_string(max_json_depth) +
                        " (at byte " + std::to_string(deep->byte) + ")");
  json message;
  try {
    message = json::parse(payload.begin(), payload.end());
  } catch (const json::parse_error& e) {
    throw ProtocolError("message is not JSON (" + std::string(e.what()) + "): " + Quoted(payload));
  }
  if (!message.is_object())
    throw ProtocolError("a message must be a JSON object with a string 'op', got a " + std::string(message.type_name()));
  const auto op_it = message.find("op");
  if (op_it == message.end() || !op_it->is_string())
    throw ProtocolError("a message must have a string 'op': " + Quoted(payload));
  const std::string op = op_it->get<std::string>();
  if (op == "subscribe") return ParseSubscribe(message);
  if (op == "unsubscribe") return ParseUnsubscribe(message);
  const auto cap = OpsOfCapabilities().find(op);
  if (cap != OpsOfCapabilities().end())
    throw ProtocolError("op '" + op + "' needs the '" + cap->second +
                        "' capability, which this server does not advertise (clients may only subscribe and unsubscribe)");
  throw ProtocolError("unknown op " + Quoted(op) + " (this server takes subscribe and unsubscribe)");
}

}  // namespace waco::live::protocol
