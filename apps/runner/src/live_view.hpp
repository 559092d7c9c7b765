#pragma once
// `waco run --live` (docs/logs.md): the run's Foxglove WebSocket view, one
// more sink on the run's mcap::Bus (logging/live). Started before the run's
// world is loaded, so its port is known early; stopped after the run, before
// results.json is written, so the counters are final. Owner's thread.

#include <memory>

#include <nlohmann/json.hpp>

#include "waco/live/server.hpp"
#include "waco/runner/run.hpp"

namespace waco::runner {

// nullptr without RunOptions::live. Binds, then prints
// "waco: live: Foxglove WebSocket on ws://HOST:PORT (foxglove.websocket.v1)"
// on stderr (also with --quiet: clients and tests read the port from it).
// A port that cannot be bound is a ConfigError naming --live-port.
std::unique_ptr<live::Server> StartLiveView(const RunOptions& options);

// Shuts the server down (the queue sent, channels unadvertised, clients
// closed) and returns results.json's live: {port, clients (connections over
// the run), clients_peak, messages_sent, bytes_sent, dropped (queue full +
// slow clients, also apart), messages_unsubscribed, client_errors,
// refused_handshakes, write_wall_time_s (the run thread's time in the server)}.
nlohmann::json StopLiveView(live::Server& server);

}  // namespace waco::runner
