// Server::Impl: the protocol ops a client sends, each on the client's session
// (network thread). A protocol::ProtocolError refuses the request (OnMessage
// answers it with a status error).

#include <set>
#include <string>
#include <utility>

#include "server_impl.hpp"

namespace waco::rosbridge {

using protocol::OptCount;
using protocol::OptString;
using protocol::ProtocolError;
using protocol::ReqString;
using protocol::StatusLevel;

void Server::Impl::Dispatch(Session& s, Hdl hdl, const protocol::Frame& f) {
  const std::string& op = f.op;
  if (op == "subscribe") return OpSubscribe(s, f.msg, f.id);
  if (op == "unsubscribe") return OpUnsubscribe(s, hdl, f.msg, f.id);
  if (op == "advertise") return OpAdvertise(s, f.msg);
  if (op == "unadvertise") return OpUnadvertise(s, hdl, f.msg, f.id);
  if (op == "publish") return OpPublish(s, f.msg, f.id);
  if (op == "call_service") return OpCallService(s, f.msg, f.id);
  if (op == "set_level") return OpSetLevel(s, f.msg);
  if (op == "auth")   // reaches here only when authenticated, or without a token (as rosbridge: ignored)
    return SendStatus(hdl, StatusLevel::kWarning,
                      token_.empty() ? "auth ignored: this server has no token" : "auth ignored: already authenticated",
                      f.id);
  static const std::set<std::string> kUnsupported = {
      "advertise_service", "unadvertise_service", "service_response", "fragment", "png",
      "send_action_goal", "cancel_action_goal", "advertise_action", "unadvertise_action", "action_result",
      "action_feedback"};
  if (kUnsupported.count(op)) throw ProtocolError("op '" + op + "' is not supported by this server");
  throw ProtocolError("unknown op '" + op + "'");
}

void Server::Impl::OpSubscribe(Session& s, const json& msg, const json& id) {
  const std::string topic = ReqString(msg, "topic");
  const std::string compression = OptString(msg, "compression", "none");
  if (compression != "none") throw ProtocolError("compression '" + compression + "' is not supported (use 'none')");
  const long throttle = OptCount(msg, "throttle_rate");
  OptCount(msg, "queue_length");   // accepted; we never queue on the server side
  OptCount(msg, "fragment_size");
  registry_.Lookup(topic, Direction::kRobotPublishes, OptString(msg, "type"));
  s.subscriptions[topic].throttle_ms[id.is_null() ? std::string() : protocol::IdText(id)] = throttle;
}

void Server::Impl::OpUnsubscribe(Session& s, Hdl hdl, const json& msg, const json& id) {
  const std::string topic = ReqString(msg, "topic");
  auto it = s.subscriptions.find(topic);
  if (it == s.subscriptions.end())
    return SendStatus(hdl, StatusLevel::kWarning, "not subscribed to '" + topic + "'", id);
  if (id.is_null()) {
    s.subscriptions.erase(it);
    return;
  }
  if (!it->second.throttle_ms.erase(protocol::IdText(id)))
    return SendStatus(hdl, StatusLevel::kWarning, "no subscription '" + protocol::IdText(id) + "' on '" + topic + "'",
                      id);
  if (it->second.throttle_ms.empty()) s.subscriptions.erase(it);
}

void Server::Impl::OpAdvertise(Session& s, const json& msg) {
  const std::string topic = ReqString(msg, "topic");
  registry_.Lookup(topic, Direction::kClientsPublish, OptString(msg, "type"));
  s.advertised.insert(topic);
}

void Server::Impl::OpUnadvertise(Session& s, Hdl hdl, const json& msg, const json& id) {
  const std::string topic = ReqString(msg, "topic");
  if (!s.advertised.erase(topic)) SendStatus(hdl, StatusLevel::kWarning, "'" + topic + "' was not advertised", id);
}

void Server::Impl::OpPublish(Session& s, const json& msg, const json& id) {
  const std::string topic = ReqString(msg, "topic");
  const Declaration decl = registry_.Lookup(topic, Direction::kClientsPublish, "");
  const json& m = protocol::ReqObject(msg, "msg");
  Enqueue(s, Request::Kind::kTopicMessage, topic, decl.type, m, id);
}

void Server::Impl::OpCallService(Session& s, const json& msg, const json& id) {
  const std::string service = ReqString(msg, "service");
  const Declaration decl = registry_.Lookup(service, Direction::kService, OptString(msg, "type"));
  Enqueue(s, Request::Kind::kServiceCall, service, decl.type, protocol::OptArgs(msg), id);
}

void Server::Impl::OpSetLevel(Session& s, const json& msg) {
  // A bad level leaves the client's level as it was.
  s.status_level = protocol::ParseStatusLevel(ReqString(msg, "level"));
}

void Server::Impl::Enqueue(const Session& s, Request::Kind kind, const std::string& name, const std::string& type,
                           json args, const json& id) {
  Request r;
  r.kind = kind;
  r.client = s.id;
  r.name = name;
  r.type = type;
  r.args = std::move(args);
  r.id = id;
  r.received = Clock::now();
  queue_.Push(std::move(r));
  ++requests_;
}

}  // namespace waco::rosbridge
