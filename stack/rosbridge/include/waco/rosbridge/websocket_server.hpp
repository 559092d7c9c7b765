#pragma once
// websocketpp on standalone asio, C++11 standard library only (no Boost), and
// what every WebSocket server of the project does with it the same way (the
// rosbridge endpoint, logging/live's Foxglove view): listen quietly within
// limits, run the network thread, refuse a handshake with a reason. The
// target waco_rosbridge_websocketpp defines ASIO_STANDALONE and
// _WEBSOCKETPP_CPP11_STL_; this header checks they reached every includer.
// Header-only; each function on the thread noted.
#if !defined(ASIO_STANDALONE) || !defined(_WEBSOCKETPP_CPP11_STL_)
#error "link waco_rosbridge_websocketpp: ASIO_STANDALONE and _WEBSOCKETPP_CPP11_STL_ must be defined"
#endif

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <future>
#include <stdexcept>
#include <string>
#include <thread>

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace waco::rosbridge {
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

struct WsLimits {
  std::size_t max_message_bytes = 1 << 20;   // a larger incoming frame (or HTTP body) closes the connection (1009)
  long open_handshake_timeout_ms = 5000;
  long close_handshake_timeout_ms = 500;
};

// Owner's thread, before the network thread runs, after the handlers are set:
// silences websocketpp's own logs, applies `limits`, binds host:port (address
// reuse on) and starts accepting. Returns the port bound (the chosen one for
// port 0). Throws std::runtime_error "<who>: cannot listen on host:port: ..."
// (with `hint` appended) when it cannot.
inline int ListenQuietly(WsServer& ws, const WsLimits& limits, const std::string& host, int port,
                         const std::string& who, const std::string& hint = "") {
  ws.clear_access_channels(websocketpp::log::alevel::all);
  ws.clear_error_channels(websocketpp::log::elevel::all);
  ws.set_max_message_size(limits.max_message_bytes);
  ws.set_max_http_body_size(limits.max_message_bytes);
  ws.set_close_handshake_timeout(limits.close_handshake_timeout_ms);
  ws.set_open_handshake_timeout(limits.open_handshake_timeout_ms);
  ws.set_reuse_addr(true);
  std::error_code ec;
  ws.init_asio(ec);
  if (!ec) ws.listen(host, std::to_string(port), ec);
  if (!ec) ws.start_accept(ec);
  if (ec) throw std::runtime_error(who + ": cannot listen on " + host + ":" + std::to_string(port) + ": " + ec.message() + hint);
  const int bound = ws.get_local_endpoint(ec).port();
  if (ec) throw std::runtime_error(who + ": cannot read the bound port: " + ec.message());
  return bound;
}

// Starts the network thread: ws.run() until it returns; a handler that threw
// past its guard (a websocketpp or asio bug) is counted in `errors` and the
// thread serves on (asio allows run() again). `done` is ready when it ends.
inline std::thread RunNetworkThread(WsServer& ws, std::atomic<std::uint64_t>& errors, std::future<void>& done) {
  std::promise<void> ended;
  done = ended.get_future();
  return std::thread([&ws, &errors, ended = std::move(ended)]() mutable {
    for (;;) {
      try {
        ws.run();
        break;
      } catch (...) {
        ++errors;
      }
    }
    ended.set_value();
  });
}

// Network thread, in a validate handler: refuses the handshake with HTTP
// `status`, `reason` as the status text and the body (text/plain), counted in
// `refused`. Returns false, the validate handler's answer for a refusal.
inline bool RefuseHandshake(WsServer& ws, Hdl hdl, websocketpp::http::status_code::value status,
                            const std::string& reason, std::atomic<std::uint64_t>& refused) {
  ++refused;
  std::error_code ec;
  auto con = ws.get_con_from_hdl(hdl, ec);
  if (ec) return false;
  con->set_status(status, reason);
  con->set_body(reason + "\n");
  con->replace_header("Content-Type", "text/plain");
  return false;
}

// Network thread, in a validate handler, after the server's own checks:
// admits the handshake into `admitted` (a set of handles, which the close
// handler empties again), or refuses it with HTTP 503 naming the limit when
// `max_clients` are admitted already. Returns the validate handler's answer.
template <class HandleSet>
bool AdmitWithinMaxClients(WsServer& ws, Hdl hdl, HandleSet& admitted, int max_clients,
                           std::atomic<std::uint64_t>& refused) {
  if (static_cast<int>(admitted.size()) >= max_clients)
    return RefuseHandshake(ws, hdl, websocketpp::http::status_code::service_unavailable,
                           "Service Unavailable: " + std::to_string(admitted.size()) +
                               " clients connected, max_clients = " + std::to_string(max_clients),
                           refused);
  admitted.insert(hdl);
  return true;
}

}  // namespace waco::rosbridge
