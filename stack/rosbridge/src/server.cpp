// The Server facade and Server::Impl's connection handling (see server_impl.hpp).

#include "waco/rosbridge/server.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "server_impl.hpp"

namespace waco::rosbridge {

namespace {
constexpr auto kShutdownWait = std::chrono::milliseconds(1500);   // for clients to acknowledge the close
constexpr std::size_t kMaxQuotedChars = 200;   // of a client's Origin quoted in a refusal

const ServerParams& Validated(const ServerParams& params) {
  params.Validate();
  return params;
}
}  // namespace

// params_ is declared before queue_: validated before the queue takes its capacity.
Server::Impl::Impl(const ServerParams& params) : params_(Validated(params)), queue_(params_.max_pending_requests) {
  if (!params_.token_file.empty()) token_ = ReadTokenFile(params_.token_file);
  ws_.set_validate_handler([this](Hdl h) { return OnValidate(h); });
  ws_.set_open_handler([this](Hdl h) { OnOpen(h); });
  ws_.set_close_handler([this](Hdl h) { OnClose(h); });
  ws_.set_fail_handler([this](Hdl h) { OnClose(h); });
  ws_.set_message_handler([this](Hdl h, WsServer::message_ptr m) { OnMessage(h, m); });
  WsLimits limits;
  limits.max_message_bytes = static_cast<std::size_t>(params_.max_message_bytes);
  port_ = ListenQuietly(ws_, limits, params_.host, params_.port, "rosbridge");
  thread_ = RunNetworkThread(ws_, errors_, done_);
}

void Server::Impl::Shutdown() {
  std::lock_guard<std::mutex> lock(shutdown_mu_);
  if (!thread_.joinable()) return;
  stopped_ = true;
  asio::post(ws_.get_io_service(), [this] {
    std::error_code ec;
    ws_.stop_listening(ec);
    std::vector<Hdl> open;
    for (const auto& [hdl, s] : sessions_) open.push_back(hdl);
    for (const Hdl& hdl : open) ws_.close(hdl, websocketpp::close::status::going_away, "server shutdown", ec);
  });
  // Clients normally acknowledge the close at once; do not wait on one that does not.
  if (done_.wait_for(kShutdownWait) != std::future_status::ready) ws_.stop();
  if (thread_.joinable()) thread_.join();
}

ServerStats Server::Impl::Stats() const {
  ServerStats s;
  s.clients = clients_;
  s.connections = connections_;
  s.requests = requests_;
  s.errors = errors_;
  s.published = published_;
  s.dropped = dropped_;
  s.refused_handshakes = refused_handshakes_;
  s.auth_refusals = auth_refusals_;
  s.rate_limited = rate_limited_;
  return s;
}

bool Server::Impl::OnValidate(Hdl hdl) {
  std::error_code ec;
  auto con = ws_.get_con_from_hdl(hdl, ec);
  if (ec) return false;
  const std::string& origin = con->get_request_header("Origin");
  auto same = [&](const std::string& allowed) {
    return std::equal(allowed.begin(), allowed.end(), origin.begin(), origin.end(), [](char a, char b) {
      return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
    });
  };
  if (!origin.empty() && std::none_of(params_.allowed_origins.begin(), params_.allowed_origins.end(), same)) {
    const std::string allowed = params_.allowed_origins.empty()
                                    ? "none are allowed (allowed_origins is empty)"
                                    : "it is not in allowed_origins (" +
                                          std::to_string(params_.allowed_origins.size()) + " configured)";
    return RefuseHandshake(ws_, hdl, websocketpp::http::status_code::forbidden,
                           "Forbidden: Origin '" + origin.substr(0, kMaxQuotedChars) + "' is not allowed: " + allowed +
                               "; clients outside a browser send no Origin",
                           refused_handshakes_);
  }
  return AdmitWithinMaxClients(ws_, hdl, admitted_, params_.max_clients, refused_handshakes_);
}

void Server::Impl::OnOpen(Hdl hdl) {
  Session s;
  s.id = next_id_++;
  s.authenticated = token_.empty();
  s.budget = TokenBucket(params_.max_messages_per_s, params_.message_burst, Now_s());
  by_id_[s.id] = hdl;
  Session& stored = sessions_[hdl] = std::move(s);
  if (!stored.authenticated) StartAuthDeadline(stored, hdl);
  ++connections_;
  clients_ = static_cast<int>(sessions_.size());
}

void Server::Impl::OnClose(Hdl hdl) {
  admitted_.erase(hdl);
  auto it = sessions_.find(hdl);
  if (it == sessions_.end()) return;
  if (it->second.auth_deadline) it->second.auth_deadline->cancel();
  by_id_.erase(it->second.id);
  sessions_.erase(it);
  clients_ = static_cast<int>(sessions_.size());
}

void Server::Impl::OnMessage(Hdl hdl, const WsServer::message_ptr& m) noexcept {
  protocol::Frame frame;   // its id, op and service are echoed in error replies once known
  try {
    auto it = sessions_.find(hdl);
    if (it == sessions_.end()) return;
    Session& s = it->second;
    const bool within_rate = s.budget.Take(Now_s());
    std::string malformed;   // why the frame did not parse ("" when it did)
    try {
      protocol::ParseFrame(m->get_payload(), m->get_opcode() == websocketpp::frame::opcode::text,
                           params_.max_json_depth, &frame);
    } catch (const protocol::ProtocolError& e) {
      malformed = e.what();
    }
    if (!within_rate) {
      ++rate_limited_;
      std::ostringstream what;
      what << "message refused: rate limit, max_messages_per_s = " << params_.max_messages_per_s
           << " after a burst of message_burst = " << params_.message_burst << " on this connection";
      throw protocol::ProtocolError(what.str());
    }
    if (!s.authenticated) {   // a malformed frame is one more attempt too
      if (!malformed.empty()) return RefuseUnauthenticated(s, hdl, frame, malformed);
      return Authenticate(s, hdl, frame);
    }
    if (!malformed.empty()) throw protocol::ProtocolError(malformed);
    Dispatch(s, hdl, frame);
  } catch (const std::exception& e) {
    ReplyError(hdl, e.what(), frame.id, frame.op == "call_service", frame.service);
  } catch (...) {
    ReplyError(hdl, "internal error", frame.id, frame.op == "call_service", frame.service);
  }
}

// ---- the facade

Server::Server(const ServerParams& params) : impl_(std::make_unique<Impl>(params)) {}
Server::~Server() = default;

int Server::port() const { return impl_->port_; }
const ServerParams& Server::params() const { return impl_->params_; }

void Server::Advertise(const std::string& topic, const std::string& type) {
  impl_->Declare(topic, type, Direction::kRobotPublishes);
}
void Server::AcceptTopic(const std::string& topic, const std::string& type) {
  impl_->Declare(topic, type, Direction::kClientsPublish);
}
void Server::AdvertiseService(const std::string& service, const std::string& type) {
  impl_->Declare(service, type, Direction::kService);
}
void Server::Publish(const std::string& topic, const std::string& type, const nlohmann::json& msg) {
  impl_->Publish(topic, type, msg);
}
std::vector<Request> Server::Poll() { return impl_->Poll(); }
void Server::Respond(const Request& call, const ServiceReply& reply) { impl_->Respond(call, reply); }

std::size_t Server::Drain(const Handler& handler) {
  std::vector<Request> requests = Poll();
  for (const Request& r : requests) {
    ServiceReply reply;
    try {
      reply = handler(r);
    } catch (const std::exception& e) {
      reply = ServiceReply::Failure(std::string("handler failed: ") + e.what());
    }
    if (r.kind == Request::Kind::kServiceCall) Respond(r, reply);
  }
  return requests.size();
}

ServerStats Server::Stats() const { return impl_->Stats(); }
void Server::Shutdown() { impl_->Shutdown(); }

}  // namespace waco::rosbridge
