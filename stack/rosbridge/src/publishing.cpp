// Server::Impl: what the server sends. Publish and Respond run on the owner's
// threads and hand the serialized frame to the network thread; the rest runs
// there.

#include <algorithm>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "server_impl.hpp"

namespace waco::rosbridge {

void Server::Impl::Publish(const std::string& topic, const std::string& type, const json& msg) {
  if (!msg.is_object()) throw std::invalid_argument("rosbridge: Publish on '" + topic + "': msg must be an object");
  Declare(topic, type, Direction::kRobotPublishes);
  if (stopped_) return;
  auto text = std::make_shared<const std::string>(protocol::PublishFrame(topic, msg));
  asio::post(ws_.get_io_service(), [this, topic, text] { Guarded([&] { Deliver(topic, *text); }); });
}

void Server::Impl::Respond(const Request& call, const ServiceReply& reply) {
  if (call.kind != Request::Kind::kServiceCall || stopped_) return;
  auto text = std::make_shared<const std::string>(
      protocol::ServiceResponseFrame(call.name, reply.values, reply.result, call.id));
  const ClientId client = call.client;
  asio::post(ws_.get_io_service(), [this, client, text] {
    Guarded([&] {
      auto it = by_id_.find(client);
      if (it != by_id_.end()) Send(it->second, *text);
    });
  });
}

void Server::Impl::Deliver(const std::string& topic, const std::string& text) {
  const auto now = Clock::now();
  for (auto& [hdl, s] : sessions_) {
    auto it = s.subscriptions.find(topic);
    if (it == s.subscriptions.end()) continue;
    Subscription& sub = it->second;
    long throttle = std::numeric_limits<long>::max();   // the least throttled subscription wins
    for (const auto& [sid, t] : sub.throttle_ms) throttle = std::min(throttle, t);
    if (throttle > 0 && sub.last_sent != Clock::time_point{} && now - sub.last_sent < std::chrono::milliseconds(throttle))
      continue;   // throttled: dropped, not delayed
    std::error_code ec;
    auto con = ws_.get_con_from_hdl(hdl, ec);
    if (ec) continue;
    if (con->get_buffered_amount() > static_cast<std::size_t>(params_.max_send_buffer_bytes)) {
      ++dropped_;
      continue;
    }
    con->send(text, websocketpp::frame::opcode::text);
    sub.last_sent = now;
    ++published_;
  }
}

void Server::Impl::ReplyError(Hdl hdl, const std::string& what, const json& id, bool is_call,
                              const std::string& service) {
  try {
    SendStatus(hdl, protocol::StatusLevel::kError, what, id);
    ++errors_;
    if (is_call) Send(hdl, protocol::ServiceResponseFrame(service, what, false, id));
  } catch (...) {
    // Nothing more to tell a client we cannot even write to.
  }
}

void Server::Impl::SendStatus(Hdl hdl, protocol::StatusLevel level, const std::string& what, const json& id) {
  auto it = sessions_.find(hdl);
  if (it != sessions_.end() && !protocol::Reaches(level, it->second.status_level)) return;
  Send(hdl, protocol::StatusFrame(level, what, id));
}

void Server::Impl::Send(Hdl hdl, const std::string& text) {
  std::error_code ec;
  ws_.send(hdl, text, websocketpp::frame::opcode::text, ec);
}

}  // namespace waco::rosbridge
