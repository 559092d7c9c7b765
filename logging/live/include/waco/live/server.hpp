#pragma once
// The live view of a run (issue #24, docs/logs.md): a Foxglove WebSocket
// server (subprotocol `foxglove.websocket.v1`, the foxglove/ws-protocol
// specification) that is one more mcap::MessageSink on the run's Bus, so
// Foxglove (or any client of the protocol) sees the same channels as the
// run's MCAP file while the run goes on.
//
// Protocol (waco/live/protocol.hpp has the bytes):
//   on connect      serverInfo (capabilities: "time"), then advertise of every
//                   channel registered so far (an empty list when none yet)
//   AddChannel      advertise to every client; RemoveChannel: unadvertise
//   client          subscribe {subscriptions: [{id, channelId}]},
//                   unsubscribe {subscriptionIds: [...]}: ids chosen by the client
//   Write           binary messageData (0x01, subscription id u32 LE, log time
//                   u64 LE ns, payload) to each client subscribed to the channel,
//                   then a binary time message (0x02, u64 LE ns: the newest log
//                   time sent) once per batch
// Refused with a status message (level 2, error; the text names what was
// wrong) and otherwise ignored: text that is not a JSON object with a string
// `op`, JSON nested deeper than max_json_depth, an unknown op, an op of a
// capability not advertised (clientPublish, parameters, services, ...), any
// binary frame (no client-to-server binary capability is advertised), a
// subscription entry whose id / channelId is not an unsigned 32-bit integer,
// an unknown channel, a subscription id in use, a second subscription to a
// channel. Unsubscribing an id that is not subscribed is a warning (level 1).
// A handshake that does not offer `foxglove.websocket.v1` gets HTTP 400, one
// beyond max_clients HTTP 503; an incoming frame larger than
// max_message_bytes closes that connection (1009). Bad input never throws
// out of, or stops, the network thread.
//
// Static data for late clients: every channel keeps the messages it wrote at
// its first log time (the scene, /tf_static's frames, the as-built world:
// written at once at the start), and each new subscription to it gets them at
// once; the channel's first message at a later log time ends that (nothing
// stale is sent), as does passing latch_max_messages or latch_max_bytes.
//
// Times are nanoseconds on the robot clock (mcap::Bus's log time), the one
// source of both messageData timestamps and time messages.
//
// Threads and the run. The server owns one network thread (started by the
// constructor, joined by Shutdown() or the destructor). The MessageSink calls
// come from the producer's thread (one at a time, mcap::Bus's rule) and never
// wait on the network: AddSchema / AddChannel / RemoveChannel queue a copy,
// in order with the messages; Write() returns at once when no client
// subscribes to the channel (but for the messages that latch and unlatch
// it), and otherwise copies the message into a bounded queue
// (queue_messages, queue_bytes). The network thread takes the queue every
// drain_period_s: the owner's calls never wake it (a wake-up per message cost
// the run's thread a context switch each on a loaded machine). A full queue
// drops the message (counted, dropped_queue_full), and a client with more
// than max_send_buffer_bytes not yet written to its socket misses messages
// (counted, dropped_slow_client) instead of growing memory. Nothing flows
// back: the run's results are the same with or without clients.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "waco/mcap/sink.hpp"

namespace waco::live {

struct ServerParams {
  // Loopback only: the protocol has no authentication (Validate refuses others).
  std::string host = "127.0.0.1";
  int port = 8765;                          // Foxglove's default; 0: any free port (Server::port())
  std::string name = "waco-twin";           // serverInfo's name
  int max_clients = 8;                      // further handshakes: HTTP 503
  int max_message_bytes = 64 << 10;         // an incoming frame larger closes the connection (1009)
  int max_json_depth = 16;                  // nesting of a client's JSON; deeper is refused (status error)
  std::size_t queue_messages = 8192;        // Write()s queued for the network thread; beyond, dropped
  std::size_t queue_bytes = 64u << 20;      // their payload bytes; beyond, dropped
  std::size_t max_send_buffer_bytes = 16u << 20;   // per client not yet on the socket; beyond, dropped for it
  double drain_period_s = 0.01;             // s, wall clock: how often the network thread takes the queue
  std::size_t latch_max_messages = 1024;    // per channel, kept for late subscribers (see above)
  std::size_t latch_max_bytes = 16u << 20;  // their payload bytes, per channel
  bool send_time = true;                    // advertise "time" and send time messages
  // Throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

// Counters since construction; any thread.
struct ServerStats {
  int clients = 0;                        // connected now
  int clients_peak = 0;                   // most at once
  std::uint64_t connections = 0;          // accepted in total
  std::uint64_t refused_handshakes = 0;   // HTTP 400 (subprotocol) and 503 (max_clients)
  std::uint64_t messages_sent = 0;        // messageData frames handed to a client's socket
  std::uint64_t bytes_sent = 0;           // their bytes (header included)
  std::uint64_t messages_unsubscribed = 0;   // Write()s no client subscribed to (not queued)
  std::uint64_t dropped_queue_full = 0;      // Write()s dropped: the queue was full
  std::uint64_t dropped_slow_client = 0;     // messageData not sent to a client whose send buffer was full
  std::uint64_t client_errors = 0;        // client messages refused with a status error or warning
  std::uint64_t internal_errors = 0;      // handler exceptions caught on the network thread
  double write_wall_time_s = 0.0;         // wall time spent in Write() on the producer's thread: the run's cost
  std::uint64_t dropped() const { return dropped_queue_full + dropped_slow_client; }
};

class Server final : public mcap::MessageSink {
 public:
  // Validates, binds host:port and starts the network thread. Throws
  // std::invalid_argument for bad params, std::runtime_error when the address
  // cannot be bound (the message names it).
  explicit Server(const ServerParams& params = {});
  ~Server() override;   // Shutdown()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;     // the port bound (the chosen one when params.port is 0)
  const ServerParams& params() const;

  // mcap::MessageSink, from the producer's thread (see the header comment).
  // AddChannel with an id already advertised and different content
  // unadvertises the old channel first; a schema_id not registered advertises
  // the channel with an empty schema.
  void AddSchema(const mcap::Schema& schema) override;
  void AddChannel(const mcap::Channel& channel) override;
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::string_view data) override;
  // Unadvertises the channel (its subscriptions end); unknown ids are ignored.
  void RemoveChannel(std::uint16_t channel_id);

  ServerStats Stats() const;

  // Sends what is queued (waiting at most about a second for it), unadvertises
  // every channel, closes every connection (1001, going away) and joins the
  // network thread. Idempotent; afterwards the MessageSink calls are no-ops.
  void Shutdown();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace waco::live
