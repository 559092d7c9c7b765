#pragma once
// Server::Impl (private to waco_rosbridge), in three parts by responsibility:
//   server.cpp      connection handling: the WebSocket server, its thread,
//                   handshake checks (origin, client limit), open / close /
//                   frame handlers (rate limit), shutdown;
//   auth.cpp        the token: the auth op, its deadline and attempts;
//   ops.cpp         the protocol ops a client sends, on its session;
//   publishing.cpp  what the server sends: publish frames to subscribers,
//                   service responses, status messages (by the client's level).
// Parsing and validation are in protocol.hpp, the declarations in
// registry.hpp, the owner's queue in request_queue.hpp.
//
// Threads: Declare / Publish / Poll / Respond / Stats / Shutdown run on the
// owner's threads; everything else, and every member marked "network thread",
// on the network thread only.

#include <atomic>
#include <chrono>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "protocol.hpp"
#include "registry.hpp"
#include "request_queue.hpp"
#include "token_bucket.hpp"
#include "waco/rosbridge/server.hpp"
#include "websocket.hpp"

namespace waco::rosbridge {

class Server::Impl {
  // tests/fuzz/rosbridge_message_fuzz.cpp hands it frames as OnMessage gets them
  // from the network thread, without a client socket.
  friend struct ImplFuzzAccess;

 public:
  explicit Impl(const ServerParams& params);
  ~Impl() { Shutdown(); }
  void Shutdown();

  // ---- owner side
  void Declare(const std::string& name, const std::string& type, Direction dir) { registry_.Declare(name, type, dir); }
  void Publish(const std::string& topic, const std::string& type, const nlohmann::json& msg);
  std::vector<Request> Poll() { return queue_.TakeAll(); }
  void Respond(const Request& call, const ServiceReply& reply);
  ServerStats Stats() const;

  ServerParams params_;
  int port_ = 0;

 private:
  using Clock = std::chrono::steady_clock;
  using json = nlohmann::json;
  struct Subscription {
    std::map<std::string, long> throttle_ms;   // per subscription id ("" when none given)
    Clock::time_point last_sent{};
  };
  struct Session {
    ClientId id = 0;
    std::map<std::string, Subscription> subscriptions;   // by topic
    std::set<std::string> advertised;                     // topics this client advertised
    protocol::StatusLevel status_level = protocol::kDefaultStatusLevel;   // set_level
    bool authenticated = false;                           // true from the start without a token
    int auth_attempts = 0;                                // messages while not authenticated
    WsServer::timer_ptr auth_deadline;                    // closes an unauthenticated client
    TokenBucket budget{1.0, 1.0, 0.0};                    // replaced in OnOpen
  };

  // ---- connection handling (server.cpp)
  template <class F>
  void Guarded(F&& f) noexcept {   // a handler's exception counts as an error and goes no further
    try {
      f();
    } catch (...) {
      ++errors_;
    }
  }
  bool OnValidate(Hdl hdl);
  void OnOpen(Hdl hdl);
  void OnClose(Hdl hdl);
  void OnMessage(Hdl hdl, const WsServer::message_ptr& m) noexcept;
  double Now_s() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

  // ---- authentication (auth.cpp)
  void StartAuthDeadline(Session& s, Hdl hdl);
  void OnAuthDeadline(Hdl hdl);
  // A message from a client not yet authenticated: the auth op with the right
  // token authenticates it; anything else is refused (and at the limit closes it).
  void Authenticate(Session& s, Hdl hdl, const protocol::Frame& f);
  void RefuseUnauthenticated(Session& s, Hdl hdl, const protocol::Frame& f, const std::string& why);

  // ---- ops (ops.cpp); a ProtocolError refuses the request
  void Dispatch(Session& s, Hdl hdl, const protocol::Frame& f);
  void OpSubscribe(Session& s, const json& msg, const json& id);
  void OpUnsubscribe(Session& s, Hdl hdl, const json& msg, const json& id);
  void OpAdvertise(Session& s, const json& msg);
  void OpUnadvertise(Session& s, Hdl hdl, const json& msg, const json& id);
  void OpPublish(Session& s, const json& msg, const json& id);
  void OpCallService(Session& s, const json& msg, const json& id);
  void OpSetLevel(Session& s, const json& msg);
  void Enqueue(const Session& s, Request::Kind kind, const std::string& name, const std::string& type, json args,
               const json& id);

  // ---- outgoing (publishing.cpp)
  void Deliver(const std::string& topic, const std::string& text);   // to the topic's subscribers
  // A status error, and for a call a failed service_response; never throws.
  void ReplyError(Hdl hdl, const std::string& what, const json& id, bool is_call, const std::string& service);
  void SendStatus(Hdl hdl, protocol::StatusLevel level, const std::string& what, const json& id);
  void Send(Hdl hdl, const std::string& text);

  std::string token_;                   // "" without token_file
  const Clock::time_point t0_ = Clock::now();

  WsServer ws_;
  std::thread thread_;
  std::future<void> done_;
  std::atomic<bool> stopped_{false};
  std::mutex shutdown_mu_;

  Registry registry_;
  RequestQueue queue_;

  // Network thread only.
  std::map<Hdl, Session, std::owner_less<Hdl>> sessions_;
  std::map<ClientId, Hdl> by_id_;
  std::set<Hdl, std::owner_less<Hdl>> admitted_;   // handshakes accepted and not yet closed (max_clients)
  ClientId next_id_ = 1;

  std::atomic<int> clients_{0};
  std::atomic<std::uint64_t> connections_{0}, requests_{0}, errors_{0}, published_{0}, dropped_{0};
  std::atomic<std::uint64_t> refused_handshakes_{0}, auth_refusals_{0}, rate_limited_{0};
};

}  // namespace waco::rosbridge
