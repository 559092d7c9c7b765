#pragma once
// A rosbridge v2 endpoint: a WebSocket server speaking the rosbridge JSON
// protocol, so that unmodified roslibjs / roslibpy clients can talk to the
// robot without ROS being installed on either side.
//
// Protocol subset (text frames, one JSON object per frame):
//   client -> server   auth, advertise, unadvertise, publish, subscribe,
//                      unsubscribe, call_service, set_level
//   server -> client   publish (to subscribers), service_response, status
// Anything else - malformed JSON, a missing or unknown op, an unknown topic or
// service, a field of the wrong type, an unsupported compression, a bad
// set_level level - is answered with {"op":"status","level":"error","msg":<what
// was wrong>,"id":<echoed>} and otherwise ignored; a failed call_service is
// additionally answered with a service_response whose result is false and whose
// values is the reason (as rosbridge does), so that a client's callback never
// hangs. Bad input never throws out of, or stops, the network thread. A frame
// larger than `max_message_bytes` closes that connection (WebSocket code 1009,
// websocketpp's reason "A message was too large").
//
// Status levels (set_level, per client): "info" < "warning" < "error" <
// "none". A status message below the client's level is not sent to it; the
// level starts at "error" (the protocol's default), so warnings (unsubscribing
// what was not subscribed, unadvertising what was not advertised) reach only
// clients that set "warning" or "info", and "none" silences every status
// (service responses are still sent). This server sends no info statuses.
// Not supported: compression other than "none", fragment, png, cbor,
// advertise_service (clients cannot offer services), call_service timeouts.
//
// Who may talk (ServerParams): a handshake whose Origin header is not in
// `allowed_origins` gets HTTP 403, one beyond `max_clients` HTTP 503, each with
// the reason as the status text and the body. With a `token_file`, a client's
// first message must be the rosbridge v2 auth op with the token as `mac` (its
// other fields, client, dest, rand, t, level, end, are optional and not
// checked); every other message before it is refused with a status error (a
// call also with a failed service_response), and after `max_auth_attempts`
// such messages or wrong tokens, or `auth_timeout_s` without auth, the
// connection is closed with code 1008 (policy violation) and the reason.
// Without a token, an auth op is ignored (a warning status). Each connection
// may send `max_messages_per_s` messages per second sustained after a burst of
// `message_burst`; a message beyond is refused with a status error naming the
// limit (and is not acted on).
//
// Threading and determinism. The server owns one network thread (started by
// the constructor, joined by Shutdown() or the destructor). The robot side is a
// lockstep simulation, so nothing a client sends acts directly: service calls
// and messages on accepted topics are queued, in arrival order over all
// clients, and the owner takes them once per control step from its own thread
// with Poll() (then answers each service call with Respond()) or Drain(handler)
// (which answers each call with the handler's return value, after the handler
// returns). Publish() may be called from any thread; it serializes the message
// once and hands it to the network thread, which sends it to every current
// subscriber of the topic. All public member functions are thread-safe.
//
// Topic direction. Advertise(topic, type) declares a topic the robot
// publishes: clients may subscribe to it. AcceptTopic(topic, type) declares a
// topic clients may publish to: its messages arrive through Poll(). A topic is
// one or the other. AdvertiseService(name, type) declares a service clients
// may call. Names not declared are "unknown" to clients. Declared types are
// checked against the `type` a client gives (when it gives one).
//
// Ownership: the Server owns its sockets and thread; Request values are plain
// copies the owner keeps as long as it likes.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace waco::rosbridge {

struct ServerParams {
  // Interface to listen on: loopback by default. Any other address (e.g.
  // "0.0.0.0" for remote operators) needs `token_file`: Validate() refuses it
  // without one.
  std::string host = "127.0.0.1";
  int port = 9090;                       // 0: an ephemeral port, see Server::port()
  // Web origins ("https://console.example:8443": scheme://host[:port], exact,
  // case-insensitive) whose pages may connect. A handshake with an Origin header
  // not listed is refused with HTTP 403 and the reason; one without an Origin
  // (command-line clients, roslibpy, Node) is let in. Empty: no browser page at
  // all (a browser always sends Origin), so no web page open on the operator's
  // machine can command the robot.
  std::vector<std::string> allowed_origins;
  // An absolute path to a file holding the token (one line, >= kMinTokenChars
  // printable characters), readable by its owner only (mode 0600 or 0400: a
  // file group or others may read or write is refused, as ssh refuses a key).
  // With a token, a client's first message must be {"op":"auth","mac":<token>};
  // "" (default): no authentication (loopback only).
  std::string token_file;
  double auth_timeout_s = 5.0;           // s, wall clock; a client not authenticated by then is closed (1008)
  int max_auth_attempts = 3;             // messages before a successful auth; at the limit the client is closed (1008)
  int max_message_bytes = 1 << 20;       // a larger incoming frame closes the connection (1009)
  int max_json_depth = 64;               // deeper nesting of arrays / objects is refused (status error)
  int max_clients = 16;                  // further handshakes are refused (HTTP 503)
  int max_pending_requests = 1024;       // queued and not yet polled; beyond, requests are refused
  // Per connection, a token bucket: a console sends a few messages a second
  // (the robot answers at its 100 Hz manager step); a message beyond the
  // sustained rate once `message_burst` are spent is refused with a status error.
  double max_messages_per_s = 100.0;     // 1/s, sustained
  int message_burst = 200;               // messages at once
  // Outgoing publish messages to a client with more than this many bytes not yet
  // written to its socket are dropped for that client (a slow client must not
  // grow memory without bound). Service responses and status are never dropped.
  int max_send_buffer_bytes = 8 << 20;
  template <class V>
  void VisitFields(V& v) {
    v("host", host);
    v("port", port);
    v("allowed_origins", allowed_origins);
    v("token_file", token_file);
    v("auth_timeout_s", auth_timeout_s);
    v("max_auth_attempts", max_auth_attempts);
    v("max_message_bytes", max_message_bytes);
    v("max_json_depth", max_json_depth);
    v("max_clients", max_clients);
    v("max_pending_requests", max_pending_requests);
    v("max_messages_per_s", max_messages_per_s);
    v("message_burst", message_burst);
    v("max_send_buffer_bytes", max_send_buffer_bytes);
  }
  // Throws std::invalid_argument naming the field: also for a non-loopback host
  // without token_file, and for a token file that cannot be read, is not the
  // owner's alone, or holds no usable token (the file is read here).
  void Validate() const;
};

inline constexpr std::size_t kMinTokenChars = 16;       // a token shorter than this is refused
inline constexpr std::uintmax_t kMaxTokenFileBytes = 4096;

// The token in `path` (its first line without trailing whitespace). Throws
// std::invalid_argument naming token_file and the file for any of the reasons
// under ServerParams::token_file.
std::string ReadTokenFile(const std::string& path);

// Whether `host` is a loopback address (127.0.0.0/8, ::1) or "localhost".
bool IsLoopbackHost(const std::string& host);

// Identifies one WebSocket connection for the lifetime of the Server (never reused).
using ClientId = std::uint64_t;

// One thing a client asked for, in the order received.
struct Request {
  enum class Kind {
    kServiceCall,    // call_service on a service from AdvertiseService(): answer it
    kTopicMessage,   // publish on a topic from AcceptTopic(): no answer
  };
  Kind kind = Kind::kServiceCall;
  ClientId client = 0;
  std::string name;                          // the service or topic name
  std::string type;                          // its declared type
  nlohmann::json args = nlohmann::json::object();   // call: the request; message: the msg
  nlohmann::json id;                         // the client's "id" (null when absent), echoed in the response
  std::chrono::steady_clock::time_point received;  // wall clock, for diagnostics only
};

// The answer to a service call: sent as {"op":"service_response", "result":
// result, "values": values, "id": ..., "service": ...}.
struct ServiceReply {
  bool result = true;
  nlohmann::json values = nlohmann::json::object();  // the response message (an object when result is true)
  static ServiceReply Ok(nlohmann::json values = nlohmann::json::object()) { return {true, std::move(values)}; }
  // result false; values is the reason (rosbridge's convention for a failed call).
  static ServiceReply Failure(const std::string& reason) { return {false, reason}; }
};

// Counters since construction, for logs and tests.
struct ServerStats {
  int clients = 0;                   // currently connected
  std::uint64_t connections = 0;     // accepted, in total
  std::uint64_t requests = 0;        // queued for the owner
  std::uint64_t errors = 0;          // requests refused with a status error (sent or not: set_level), internal errors
  std::uint64_t published = 0;       // publish frames written to clients
  std::uint64_t dropped = 0;         // publish frames dropped (send buffer full)
  std::uint64_t refused_handshakes = 0;   // HTTP 403 (origin) and 503 (max_clients)
  std::uint64_t auth_refusals = 0;        // messages refused before auth (no auth op, wrong token)
  std::uint64_t rate_limited = 0;         // messages refused beyond the rate limit
};

class Server {
 public:
  // Binds host:port and starts the network thread. Throws std::invalid_argument
  // for bad params and std::runtime_error when the address cannot be bound.
  explicit Server(const ServerParams& params = {});
  // Shutdown().
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // The port actually bound (the ephemeral one when params.port is 0).
  int port() const;
  const ServerParams& params() const;

  // Declarations (see the header comment). Re-declaring with the same type is a
  // no-op; with another type, or in the other direction, throws std::invalid_argument.
  void Advertise(const std::string& topic, const std::string& type);
  void AcceptTopic(const std::string& topic, const std::string& type);
  void AdvertiseService(const std::string& service, const std::string& type);

  // Sends `msg` (a JSON object) to every subscriber of `topic`, advertising the
  // topic first if needed. Non-blocking; any thread. Throws std::invalid_argument
  // if `msg` is not an object or the topic is declared with another type or as
  // an accepted topic.
  void Publish(const std::string& topic, const std::string& type, const nlohmann::json& msg);

  // Takes every queued request (possibly none). Each kServiceCall must be
  // answered with exactly one Respond(); until then the client waits.
  std::vector<Request> Poll();
  // Answers a call taken by Poll(); a no-op when its client has gone.
  void Respond(const Request& call, const ServiceReply& reply);
  // Poll(), then handler(request) for each in order; for a kServiceCall its
  // return value is sent as the response (the return value of a kTopicMessage is
  // ignored). A handler that throws std::exception answers the call with
  // ServiceReply::Failure(what()) and the next request is handled. Returns the
  // number of requests handled.
  using Handler = std::function<ServiceReply(const Request&)>;
  std::size_t Drain(const Handler& handler);

  ServerStats Stats() const;

  // Closes every connection (code 1001, going away), stops the network thread and
  // joins it, waiting at most about a second for clients to acknowledge. Idempotent.
  // Afterwards Publish/Respond are no-ops and Poll returns nothing new.
  void Shutdown();

 private:
  friend struct ImplFuzzAccess;   // tests/fuzz/rosbridge_message_fuzz.cpp: frames without a socket
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace waco::rosbridge
