#include "waco/rosbridge/server.hpp"

#include <atomic>
#include <future>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "websocket.hpp"

namespace waco::rosbridge {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

void ServerParams::Validate() const {
  if (host.empty()) throw std::invalid_argument("host must not be empty");
  if (port < 0 || port > 65535) throw std::invalid_argument("port = " + std::to_string(port) + ": must be in [0, 65535]");
  if (max_message_bytes < 64)
    throw std::invalid_argument("max_message_bytes = " + std::to_string(max_message_bytes) + ": must be >= 64");
  if (max_json_depth < 2)
    throw std::invalid_argument("max_json_depth = " + std::to_string(max_json_depth) + ": must be >= 2");
  if (max_clients < 1) throw std::invalid_argument("max_clients = " + std::to_string(max_clients) + ": must be >= 1");
  if (max_pending_requests < 1)
    throw std::invalid_argument("max_pending_requests = " + std::to_string(max_pending_requests) + ": must be >= 1");
  if (max_send_buffer_bytes < 1)
    throw std::invalid_argument("max_send_buffer_bytes = " + std::to_string(max_send_buffer_bytes) + ": must be >= 1");
}

namespace {

// A request we refuse; the message becomes the status `msg`.
struct ProtocolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* TypeName(const json& j) { return j.type_name(); }

// Optional string field; throws ProtocolError when present with another type.
std::string OptString(const json& m, const char* key, const std::string& fallback = "") {
  auto it = m.find(key);
  if (it == m.end() || it->is_null()) return fallback;
  if (!it->is_string())
    throw ProtocolError(std::string("field '") + key + "' must be a string, got " + TypeName(*it));
  return it->get<std::string>();
}
std::string ReqString(const json& m, const char* key) {
  auto it = m.find(key);
  if (it == m.end() || it->is_null()) throw ProtocolError(std::string("missing field '") + key + "'");
  std::string s = OptString(m, key);
  if (s.empty()) throw ProtocolError(std::string("field '") + key + "' must not be empty");
  return s;
}
// Optional non-negative integer (JSON numbers that are whole).
long OptCount(const json& m, const char* key) {
  auto it = m.find(key);
  if (it == m.end() || it->is_null()) return 0;
  if (it->is_number_unsigned()) return static_cast<long>(std::min<std::uint64_t>(it->get<std::uint64_t>(), 1u << 30));
  if (it->is_number_integer()) {
    if (it->get<std::int64_t>() < 0) throw ProtocolError(std::string("field '") + key + "' must be >= 0");
    return static_cast<long>(std::min<std::int64_t>(it->get<std::int64_t>(), 1 << 30));
  }
  if (it->is_number_float()) {
    const double v = it->get<double>();
    if (!(v >= 0.0)) throw ProtocolError(std::string("field '") + key + "' must be >= 0");
    return static_cast<long>(std::min(v, double(1 << 30)));
  }
  throw ProtocolError(std::string("field '") + key + "' must be a number, got " + TypeName(*it));
}

// Whether the brackets of JSON text (outside strings) nest deeper than `limit`:
// copying or printing a deeply nested value recurses, so a client could
// overflow the stack; depth is checked before parsing.
bool NestedDeeperThan(const std::string& text, int limit) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return true;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return false;
}

std::string IdText(const json& id) { return id.is_string() ? id.get<std::string>() : id.dump(); }

}  // namespace

class Server::Impl {
 public:
  enum class Direction { kRobotPublishes, kClientsPublish, kService };

  explicit Impl(const ServerParams& params) : params_(params) {
    params_.Validate();
    ws_.clear_access_channels(websocketpp::log::alevel::all);
    ws_.clear_error_channels(websocketpp::log::elevel::all);
    ws_.set_max_message_size(static_cast<std::size_t>(params_.max_message_bytes));
    ws_.set_max_http_body_size(static_cast<std::size_t>(params_.max_message_bytes));
    ws_.set_close_handshake_timeout(500);
    ws_.set_open_handshake_timeout(5000);
    ws_.set_reuse_addr(true);
    ws_.set_validate_handler([this](Hdl h) { return OnValidate(h); });
    ws_.set_open_handler([this](Hdl h) { OnOpen(h); });
    ws_.set_close_handler([this](Hdl h) { OnClose(h); });
    ws_.set_fail_handler([this](Hdl h) { OnClose(h); });
    ws_.set_message_handler([this](Hdl h, WsServer::message_ptr m) { OnMessage(h, m); });

    std::error_code ec;
    ws_.init_asio(ec);
    if (!ec) ws_.listen(params_.host, std::to_string(params_.port), ec);
    if (!ec) ws_.start_accept(ec);
    if (ec)
      throw std::runtime_error("rosbridge: cannot listen on " + params_.host + ":" + std::to_string(params_.port) +
                               ": " + ec.message());
    port_ = ws_.get_local_endpoint(ec).port();
    if (ec) throw std::runtime_error("rosbridge: cannot read the bound port: " + ec.message());

    std::promise<void> done;
    done_ = done.get_future();
    thread_ = std::thread([this, done = std::move(done)]() mutable {
      for (;;) {
        try {
          ws_.run();
          break;
        } catch (...) {
          // A handler threw despite the guards (a websocketpp or asio bug):
          // keep serving; asio allows run() again after a handler exception.
          ++errors_;
        }
      }
      done.set_value();
    });
  }

  ~Impl() { Shutdown(); }

  void Shutdown() {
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
    if (done_.wait_for(std::chrono::milliseconds(1500)) != std::future_status::ready) ws_.stop();
    if (thread_.joinable()) thread_.join();
  }

  // ---- owner side -------------------------------------------------------------

  void Declare(const std::string& name, const std::string& type, Direction dir) {
    if (name.empty()) throw std::invalid_argument("rosbridge: empty topic or service name");
    std::lock_guard<std::mutex> lock(decl_mu_);
    auto& table = dir == Direction::kService ? services_ : topics_;
    auto it = table.find(name);
    if (it == table.end()) {
      table.emplace(name, Decl{type, dir});
      return;
    }
    if (it->second.direction != dir)
      throw std::invalid_argument("rosbridge: topic '" + name + "' is already declared in the other direction");
    if (it->second.type != type)
      throw std::invalid_argument("rosbridge: '" + name + "' is declared with type '" + it->second.type +
                                  "', not '" + type + "'");
  }

  void Publish(const std::string& topic, const std::string& type, const json& msg) {
    if (!msg.is_object()) throw std::invalid_argument("rosbridge: Publish on '" + topic + "': msg must be an object");
    Declare(topic, type, Direction::kRobotPublishes);
    if (stopped_) return;
    auto text = std::make_shared<const std::string>(json{{"op", "publish"}, {"topic", topic}, {"msg", msg}}.dump());
    asio::post(ws_.get_io_service(), [this, topic, text] { Guarded([&] { Deliver(topic, *text); }); });
  }

  std::vector<Request> Poll() {
    std::vector<Request> out;
    std::lock_guard<std::mutex> lock(queue_mu_);
    out.swap(queue_);
    return out;
  }

  void Respond(const Request& call, const ServiceReply& reply) {
    if (call.kind != Request::Kind::kServiceCall || stopped_) return;
    json r{{"op", "service_response"}, {"service", call.name}, {"values", reply.values}, {"result", reply.result}};
    if (!call.id.is_null()) r["id"] = call.id;
    auto text = std::make_shared<const std::string>(r.dump());
    const ClientId client = call.client;
    asio::post(ws_.get_io_service(), [this, client, text] {
      Guarded([&] {
        auto it = by_id_.find(client);
        if (it != by_id_.end()) Send(it->second, *text);
      });
    });
  }

  ServerStats Stats() const {
    ServerStats s;
    s.clients = clients_;
    s.connections = connections_;
    s.requests = requests_;
    s.errors = errors_;
    s.published = published_;
    s.dropped = dropped_;
    return s;
  }

  ServerParams params_;
  int port_ = 0;

 private:
  struct Decl {
    std::string type;
    Direction direction;
  };
  struct Subscription {
    std::map<std::string, long> throttle_ms;   // per subscription id ("" when none given)
    Clock::time_point last_sent{};
  };
  struct Session {
    ClientId id = 0;
    std::map<std::string, Subscription> subscriptions;   // by topic
    std::set<std::string> advertised;                     // topics this client advertised
  };

  // ---- network thread -----------------------------------------------------------

  template <class F>
  void Guarded(F&& f) noexcept {
    try {
      f();
    } catch (...) {
      ++errors_;
    }
  }

  bool OnValidate(Hdl hdl) {
    if (static_cast<int>(sessions_.size()) < params_.max_clients) return true;
    std::error_code ec;
    auto con = ws_.get_con_from_hdl(hdl, ec);
    if (!ec) con->set_status(websocketpp::http::status_code::service_unavailable);
    return false;
  }

  void OnOpen(Hdl hdl) {
    Session s;
    s.id = next_id_++;
    by_id_[s.id] = hdl;
    sessions_[hdl] = std::move(s);
    ++connections_;
    clients_ = static_cast<int>(sessions_.size());
  }

  void OnClose(Hdl hdl) {
    auto it = sessions_.find(hdl);
    if (it == sessions_.end()) return;
    by_id_.erase(it->second.id);
    sessions_.erase(it);
    clients_ = static_cast<int>(sessions_.size());
  }

  void OnMessage(Hdl hdl, const WsServer::message_ptr& m) noexcept {
    json id;   // echoed in error replies once known
    bool is_call = false;
    std::string service;
    try {
      auto it = sessions_.find(hdl);
      if (it == sessions_.end()) return;
      if (m->get_opcode() != websocketpp::frame::opcode::text)
        throw ProtocolError("binary frames are not supported (only JSON text, compression 'none')");
      if (NestedDeeperThan(m->get_payload(), params_.max_json_depth))
        throw ProtocolError("JSON nested deeper than " + std::to_string(params_.max_json_depth) + " levels");
      json msg;
      try {
        msg = json::parse(m->get_payload());
      } catch (const json::parse_error& e) {
        throw ProtocolError(std::string("malformed JSON: ") + e.what());
      }
      if (!msg.is_object()) throw ProtocolError(std::string("message must be a JSON object, got ") + TypeName(msg));
      if (auto i = msg.find("id"); i != msg.end() && (i->is_string() || i->is_number())) id = *i;
      auto op_it = msg.find("op");
      if (op_it == msg.end()) throw ProtocolError("missing field 'op'");
      if (!op_it->is_string()) throw ProtocolError(std::string("field 'op' must be a string, got ") + TypeName(*op_it));
      const std::string op = op_it->get<std::string>();
      if (op == "call_service") {
        is_call = true;
        service = OptString(msg, "service");
      }
      Dispatch(it->second, hdl, op, msg, id);
    } catch (const std::exception& e) {
      ReplyError(hdl, e.what(), id, is_call, service);
    } catch (...) {
      ReplyError(hdl, "internal error", id, is_call, service);
    }
  }

  void Dispatch(Session& s, Hdl hdl, const std::string& op, const json& msg, const json& id) {
    if (op == "subscribe") return OpSubscribe(s, msg, id);
    if (op == "unsubscribe") return OpUnsubscribe(s, hdl, msg, id);
    if (op == "advertise") return OpAdvertise(s, msg);
    if (op == "unadvertise") return OpUnadvertise(s, hdl, msg, id);
    if (op == "publish") return OpPublish(s, msg, id);
    if (op == "call_service") return OpCallService(s, msg, id);
    if (op == "set_level") return;   // we only ever send errors and warnings
    static const std::set<std::string> kUnsupported = {
        "advertise_service", "unadvertise_service", "service_response", "fragment", "png", "auth",
        "send_action_goal", "cancel_action_goal", "advertise_action", "unadvertise_action", "action_result",
        "action_feedback"};
    if (kUnsupported.count(op)) throw ProtocolError("op '" + op + "' is not supported by this server");
    throw ProtocolError("unknown op '" + op + "'");
  }

  // The declared entry for `name` in `dir`, or a ProtocolError naming what exists.
  Decl Lookup(const std::string& name, Direction dir, const std::string& client_type) {
    std::lock_guard<std::mutex> lock(decl_mu_);
    const auto& table = dir == Direction::kService ? services_ : topics_;
    auto it = table.find(name);
    if (it == table.end() || it->second.direction != dir) {
      std::string what = dir == Direction::kService ? "service" : "topic";
      std::string msg = "unknown " + what + " '" + name + "'";
      if (it != table.end() && dir == Direction::kRobotPublishes)
        msg += " (it is published by clients, not by the robot)";
      else if (it != table.end())
        msg += " (it is published by the robot; clients cannot publish it)";
      msg += dir == Direction::kService           ? "; services:"
             : dir == Direction::kRobotPublishes ? "; the robot publishes:"
                                                  : "; the robot accepts:";
      for (const auto& [n, d] : table)
        if (d.direction == dir) msg += " " + n;
      throw ProtocolError(msg);
    }
    if (!client_type.empty() && client_type != it->second.type)
      throw ProtocolError("type mismatch on '" + name + "': the robot declares '" + it->second.type + "', got '" +
                          client_type + "'");
    return it->second;
  }

  void OpSubscribe(Session& s, const json& msg, const json& id) {
    const std::string topic = ReqString(msg, "topic");
    const std::string compression = OptString(msg, "compression", "none");
    if (compression != "none") throw ProtocolError("compression '" + compression + "' is not supported (use 'none')");
    const long throttle = OptCount(msg, "throttle_rate");
    OptCount(msg, "queue_length");   // accepted; we never queue on the server side
    OptCount(msg, "fragment_size");
    Lookup(topic, Direction::kRobotPublishes, OptString(msg, "type"));
    s.subscriptions[topic].throttle_ms[id.is_null() ? std::string() : IdText(id)] = throttle;
  }

  void OpUnsubscribe(Session& s, Hdl hdl, const json& msg, const json& id) {
    const std::string topic = ReqString(msg, "topic");
    auto it = s.subscriptions.find(topic);
    if (it == s.subscriptions.end()) return SendStatus(hdl, "warning", "not subscribed to '" + topic + "'", id);
    if (id.is_null()) {
      s.subscriptions.erase(it);
      return;
    }
    if (!it->second.throttle_ms.erase(IdText(id)))
      return SendStatus(hdl, "warning", "no subscription '" + IdText(id) + "' on '" + topic + "'", id);
    if (it->second.throttle_ms.empty()) s.subscriptions.erase(it);
  }

  void OpAdvertise(Session& s, const json& msg) {
    const std::string topic = ReqString(msg, "topic");
    Lookup(topic, Direction::kClientsPublish, OptString(msg, "type"));
    s.advertised.insert(topic);
  }

  void OpUnadvertise(Session& s, Hdl hdl, const json& msg, const json& id) {
    const std::string topic = ReqString(msg, "topic");
    if (!s.advertised.erase(topic)) SendStatus(hdl, "warning", "'" + topic + "' was not advertised", id);
  }

  void OpPublish(Session& s, const json& msg, const json& id) {
    const std::string topic = ReqString(msg, "topic");
    const Decl decl = Lookup(topic, Direction::kClientsPublish, "");
    auto m = msg.find("msg");
    if (m == msg.end()) throw ProtocolError("missing field 'msg'");
    if (!m->is_object()) throw ProtocolError(std::string("field 'msg' must be an object, got ") + TypeName(*m));
    Enqueue(s, Request::Kind::kTopicMessage, topic, decl.type, *m, id);
  }

  void OpCallService(Session& s, const json& msg, const json& id) {
    const std::string service = ReqString(msg, "service");
    const Decl decl = Lookup(service, Direction::kService, OptString(msg, "type"));
    json args = json::object();
    if (auto a = msg.find("args"); a != msg.end() && !a->is_null()) {
      if (a->is_object())
        args = *a;
      else if (!(a->is_array() && a->empty()))   // roslibpy and older clients send [] for no arguments
        throw ProtocolError(std::string("field 'args' must be an object, got ") + TypeName(*a));
    }
    Enqueue(s, Request::Kind::kServiceCall, service, decl.type, std::move(args), id);
  }

  void Enqueue(const Session& s, Request::Kind kind, const std::string& name, const std::string& type, json args,
               const json& id) {
    Request r;
    r.kind = kind;
    r.client = s.id;
    r.name = name;
    r.type = type;
    r.args = std::move(args);
    r.id = id;
    r.received = Clock::now();
    {
      std::lock_guard<std::mutex> lock(queue_mu_);
      if (static_cast<int>(queue_.size()) >= params_.max_pending_requests)
        throw ProtocolError("request queue full (" + std::to_string(params_.max_pending_requests) +
                            " pending): the robot is not polling; try again later");
      queue_.push_back(std::move(r));
    }
    ++requests_;
  }

  void ReplyError(Hdl hdl, const std::string& what, const json& id, bool is_call, const std::string& service) {
    try {
      SendStatus(hdl, "error", what, id);
      ++errors_;
      if (is_call) {
        json r{{"op", "service_response"}, {"service", service}, {"values", what}, {"result", false}};
        if (!id.is_null()) r["id"] = id;
        Send(hdl, r.dump());
      }
    } catch (...) {
      // Nothing more to tell a client we cannot even write to.
    }
  }

  void SendStatus(Hdl hdl, const char* level, const std::string& what, const json& id) {
    json st{{"op", "status"}, {"level", level}, {"msg", what}};
    if (!id.is_null()) st["id"] = id;
    // error_handler_t::replace: a client's invalid UTF-8 echoed in `what` must not throw.
    Send(hdl, st.dump(-1, ' ', false, json::error_handler_t::replace));
  }

  void Send(Hdl hdl, const std::string& text) {
    std::error_code ec;
    ws_.send(hdl, text, websocketpp::frame::opcode::text, ec);
  }

  void Deliver(const std::string& topic, const std::string& text) {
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

  WsServer ws_;
  std::thread thread_;
  std::future<void> done_;
  std::atomic<bool> stopped_{false};
  std::mutex shutdown_mu_;

  mutable std::mutex decl_mu_;
  std::map<std::string, Decl> topics_;     // both directions
  std::map<std::string, Decl> services_;

  std::mutex queue_mu_;
  std::vector<Request> queue_;

  // Network thread only.
  std::map<Hdl, Session, std::owner_less<Hdl>> sessions_;
  std::map<ClientId, Hdl> by_id_;
  ClientId next_id_ = 1;

  std::atomic<int> clients_{0};
  std::atomic<std::uint64_t> connections_{0}, requests_{0}, errors_{0}, published_{0}, dropped_{0};
};

Server::Server(const ServerParams& params) : impl_(std::make_unique<Impl>(params)) {}
Server::~Server() = default;

int Server::port() const { return impl_->port_; }
const ServerParams& Server::params() const { return impl_->params_; }

void Server::Advertise(const std::string& topic, const std::string& type) {
  impl_->Declare(topic, type, Impl::Direction::kRobotPublishes);
}
void Server::AcceptTopic(const std::string& topic, const std::string& type) {
  impl_->Declare(topic, type, Impl::Direction::kClientsPublish);
}
void Server::AdvertiseService(const std::string& service, const std::string& type) {
  impl_->Declare(service, type, Impl::Direction::kService);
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
