#include "live_view.hpp"

#include <cstdio>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/live/protocol.hpp"

namespace waco::runner {

std::unique_ptr<live::Server> StartLiveView(const RunOptions& options) {
  if (!options.live) return nullptr;
  std::unique_ptr<live::Server> server;
  try {
    server = std::make_unique<live::Server>(*options.live);
  } catch (const std::exception& e) {
    throw common::ConfigError(std::string("--live-port ") + std::to_string(options.live->port) + ": " + e.what());
  }
  std::fprintf(stderr, "waco: live: Foxglove WebSocket on ws://%s:%d (%s)\n", options.live->host.c_str(),
               server->port(), live::protocol::kSubprotocol);
  std::fflush(stderr);
  return server;
}

nlohmann::json StopLiveView(live::Server& server) {
  server.Shutdown();
  const live::ServerStats s = server.Stats();
  return {{"port", server.port()},
          {"clients", s.connections},
          {"clients_peak", s.clients_peak},
          {"messages_sent", s.messages_sent},
          {"bytes_sent", s.bytes_sent},
          {"dropped", s.dropped()},
          {"dropped_queue_full", s.dropped_queue_full},
          {"dropped_slow_client", s.dropped_slow_client},
          {"messages_unsubscribed", s.messages_unsubscribed},
          {"client_errors", s.client_errors},
          {"refused_handshakes", s.refused_handshakes},
          {"write_wall_time_s", s.write_wall_time_s}};
}

}  // namespace waco::runner
