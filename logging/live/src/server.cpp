// The Server facade, its parameters and Server::Impl's connection handling
// (see server_impl.hpp).

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <utility>

#include "server_impl.hpp"
#include "waco/rosbridge/server.hpp"   // IsLoopbackHost

namespace waco::live {

namespace {

constexpr int kMaxPort = 65535;
constexpr std::size_t kMinJsonDepth = 3;   // subscribe: object > array > object
constexpr double kMaxDrainPeriod_s = 1.0;   // a live view later than that is no longer live

const ServerParams& Validated(const ServerParams& p) {
  p.Validate();
  return p;
}

std::string NewSessionId() {   // tells a reconnecting client it met a new server
  return std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
}

}  // namespace

void ServerParams::Validate() const {
  auto fail = [](const std::string& field, const std::string& value, const std::string& why) {
    throw std::invalid_argument("live server: " + field + " = " + value + ": " + why);
  };
  if (!rosbridge::IsLoopbackHost(host))
    fail("host", "'" + host + "'", "must be a loopback address (the Foxglove protocol has no authentication)");
  if (port < 0 || port > kMaxPort) fail("port", std::to_string(port), "must be in [0, 65535] (0: any free port)");
  if (max_clients < 1) fail("max_clients", std::to_string(max_clients), "must be >= 1");
  if (max_message_bytes < 1) fail("max_message_bytes", std::to_string(max_message_bytes), "must be >= 1");
  if (max_json_depth < static_cast<int>(kMinJsonDepth))
    fail("max_json_depth", std::to_string(max_json_depth), "must be >= 3 (a subscribe message nests 3 deep)");
  if (queue_messages < 1) fail("queue_messages", std::to_string(queue_messages), "must be >= 1");
  if (queue_bytes < 1) fail("queue_bytes", std::to_string(queue_bytes), "must be >= 1");
  if (max_send_buffer_bytes < 1) fail("max_send_buffer_bytes", std::to_string(max_send_buffer_bytes), "must be >= 1");
  if (!(drain_period_s > 0.0 && drain_period_s <= kMaxDrainPeriod_s))
    fail("drain_period_s", std::to_string(drain_period_s), "must be in (0, 1] s");
}

Server::Impl::Impl(const ServerParams& params)
    : params_(Validated(params)),
      session_id_(NewSessionId()),
      latch_state_(kChannelIds),
      subscribers_(new std::atomic<std::uint32_t>[kChannelIds]()) {
  ws_.set_validate_handler([this](Hdl h) { return OnValidate(h); });
  ws_.set_open_handler([this](Hdl h) { OnOpen(h); });
  ws_.set_close_handler([this](Hdl h) { OnClose(h); });
  ws_.set_fail_handler([this](Hdl h) { OnClose(h); });
  ws_.set_message_handler([this](Hdl h, WsServer::message_ptr m) { OnMessage(h, m); });
  rosbridge::WsLimits limits;
  limits.max_message_bytes = static_cast<std::size_t>(params_.max_message_bytes);
  port_ = rosbridge::ListenQuietly(ws_, limits, params_.host, params_.port, "live server",
                                   params_.port ? " (choose another --live-port, or 0 for any)" : "");
  drain_timer_ = std::make_unique<asio::steady_timer>(ws_.get_io_service());
  ScheduleDrain();
  thread_ = rosbridge::RunNetworkThread(ws_, internal_errors_, done_);
}

bool Server::Impl::OnValidate(Hdl hdl) {
  std::error_code ec;
  auto con = ws_.get_con_from_hdl(hdl, ec);
  if (ec) return false;
  const auto& offered = con->get_requested_subprotocols();
  if (std::find(offered.begin(), offered.end(), protocol::kSubprotocol) == offered.end())
    return rosbridge::RefuseHandshake(ws_, hdl, websocketpp::http::status_code::bad_request,
                                      std::string("Bad Request: this server speaks the WebSocket subprotocol ") +
                                          protocol::kSubprotocol + ", which the handshake does not offer (" +
                                          std::to_string(offered.size()) + " offered)",
                                      refused_handshakes_);
  con->select_subprotocol(protocol::kSubprotocol, ec);
  if (ec)
    return rosbridge::RefuseHandshake(ws_, hdl, websocketpp::http::status_code::bad_request,
                                      "Bad Request: " + ec.message(), refused_handshakes_);
  return rosbridge::AdmitWithinMaxClients(ws_, hdl, admitted_, params_.max_clients, refused_handshakes_);
}

// A new client, and a client's message, meet everything the owner has handed
// over so far (the queue is drained first): every channel registered before.
void Server::Impl::OnOpen(Hdl hdl) {
  Drain();
  sessions_[hdl] = Session{};
  ++connections_;
  clients_ = static_cast<int>(sessions_.size());
  clients_peak_ = std::max(clients_peak_.load(), clients_.load());
  SendText(hdl, protocol::ServerInfoMessage(params_.name, params_.send_time, session_id_));
  SendText(hdl, AdvertiseAll());   // the specification: at least one advertise on connect
}

void Server::Impl::OnClose(Hdl hdl) {
  admitted_.erase(hdl);
  auto it = sessions_.find(hdl);
  if (it == sessions_.end()) return;
  for (const auto& [channel, sid] : it->second.subscription_of) --subscribers_[channel];
  sessions_.erase(it);
  clients_ = static_cast<int>(sessions_.size());
}

void Server::Impl::OnMessage(Hdl hdl, const WsServer::message_ptr& m) noexcept {
  try {
    Drain();
    auto it = sessions_.find(hdl);
    if (it == sessions_.end()) return;
    const protocol::ClientMessage request =
        protocol::ParseClientMessage(m->get_payload(), m->get_opcode() == websocketpp::frame::opcode::text,
                                     static_cast<std::size_t>(params_.max_json_depth));
    if (request.op == protocol::ClientMessage::Op::kSubscribe) Subscribe(it->second, hdl, request);
    else Unsubscribe(it->second, hdl, request);
  } catch (const protocol::ProtocolError& e) {
    ++client_errors_;
    SendStatus(hdl, protocol::StatusLevel::kError, e.what());
  } catch (const std::exception& e) {
    ++internal_errors_;
    SendStatus(hdl, protocol::StatusLevel::kError, std::string("internal error: ") + e.what());
  } catch (...) {
    ++internal_errors_;
    SendStatus(hdl, protocol::StatusLevel::kError, "internal error");
  }
}

// Each entry on its own: the valid ones subscribe, the others are named in one status error.
void Server::Impl::Subscribe(Session& s, Hdl hdl, const protocol::ClientMessage& request) {
  std::string problems;
  for (const auto& r : request.subscribe) {
    const std::string at = "subscription " + std::to_string(r.subscription_id) + ": ";
    if (r.channel_id >= kChannelIds || !channels_.count(static_cast<std::uint16_t>(r.channel_id))) {
      problems += "; " + at + "channel " + std::to_string(r.channel_id) + " is not advertised";
      continue;
    }
    const auto channel = static_cast<std::uint16_t>(r.channel_id);
    if (s.channel_of.count(r.subscription_id)) {
      problems += "; " + at + "the id is in use (for channel " + std::to_string(s.channel_of[r.subscription_id]) +
                  "): unsubscribe it first";
      continue;
    }
    if (s.subscription_of.count(channel)) {
      problems += "; " + at + "channel " + std::to_string(channel) + " is already subscribed as subscription " +
                  std::to_string(s.subscription_of[channel]) + " (one subscription per channel)";
      continue;
    }
    s.channel_of[r.subscription_id] = channel;
    s.subscription_of[channel] = r.subscription_id;
    ++subscribers_[channel];
    SendLatched(hdl, channel, r.subscription_id);
  }
  if (problems.empty()) return;
  ++client_errors_;
  SendStatus(hdl, protocol::StatusLevel::kError, "subscribe refused in part: " + problems.substr(2));
}

void Server::Impl::Unsubscribe(Session& s, Hdl hdl, const protocol::ClientMessage& request) {
  std::string unknown;
  for (const std::uint32_t sid : request.unsubscribe) {
    if (!s.channel_of.count(sid)) unknown += (unknown.empty() ? "" : ", ") + std::to_string(sid);
    else EndSubscription(s, sid);
  }
  if (unknown.empty()) return;
  ++client_errors_;
  SendStatus(hdl, protocol::StatusLevel::kWarning, "unsubscribe: not subscribed: " + unknown);
}

void Server::Impl::EndSubscription(Session& s, std::uint32_t subscription_id) {
  const auto it = s.channel_of.find(subscription_id);
  if (it == s.channel_of.end()) return;
  --subscribers_[it->second];
  s.subscription_of.erase(it->second);
  s.channel_of.erase(it);
}

void Server::Impl::SendText(Hdl hdl, const std::string& text) noexcept {
  std::error_code ec;
  ws_.send(hdl, text, websocketpp::frame::opcode::text, ec);   // a connection gone meanwhile: nothing to do
}

void Server::Impl::SendStatus(Hdl hdl, protocol::StatusLevel level, const std::string& what) noexcept {
  try {
    SendText(hdl, protocol::StatusMessage(level, what));
  } catch (...) {
    ++internal_errors_;   // cannot even tell the client
  }
}

void Server::Impl::Shutdown() {
  constexpr auto kShutdownWait = std::chrono::milliseconds(1500);   // for the last sends and the closes
  std::lock_guard<std::mutex> lock(shutdown_mu_);
  if (!thread_.joinable()) return;
  stopped_ = true;   // the owner's calls are no-ops from here
  Post([this] {
    drain_timer_->cancel();
    Drain();
    std::vector<std::uint16_t> ids;
    for (const auto& [id, c] : channels_) ids.push_back(id);
    for (const std::uint16_t id : ids) OnRemoveChannel(id);
    std::error_code ec;
    ws_.stop_listening(ec);
    std::vector<Hdl> open;
    for (const auto& [hdl, s] : sessions_) open.push_back(hdl);
    for (const Hdl& hdl : open) ws_.close(hdl, websocketpp::close::status::going_away, "run ended", ec);
  });
  if (done_.wait_for(kShutdownWait) != std::future_status::ready) ws_.stop();
  thread_.join();
}

// ---- the facade

Server::Server(const ServerParams& params) : impl_(std::make_unique<Impl>(params)) {}
Server::~Server() = default;
int Server::port() const { return impl_->port_; }
const ServerParams& Server::params() const { return impl_->params_; }
void Server::AddSchema(const mcap::Schema& schema) { impl_->AddSchema(schema); }
void Server::AddChannel(const mcap::Channel& channel) { impl_->AddChannel(channel); }
void Server::Write(std::uint16_t channel_id, std::uint32_t, std::uint64_t log_time_ns, std::uint64_t,
                   std::string_view data) {
  impl_->Write(channel_id, log_time_ns, data);
}
void Server::RemoveChannel(std::uint16_t channel_id) { impl_->RemoveChannel(channel_id); }
ServerStats Server::Stats() const { return impl_->Stats(); }
void Server::Shutdown() { impl_->Shutdown(); }

}  // namespace waco::live
