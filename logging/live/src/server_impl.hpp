#pragma once
// Server::Impl (private to waco_live), in two parts:
//   server.cpp     the WebSocket server, its thread, handshake checks
//                  (subprotocol, client limit), open / close, a client's
//                  subscribe / unsubscribe, status replies, shutdown;
//   streaming.cpp  what the producer hands over (schemas, channels, messages
//                  through the bounded queue) and what the network thread
//                  sends from it (advertise, unadvertise, messageData, time).
//
// Threads: AddSchema / AddChannel / RemoveChannel / Write / Stats / Shutdown
// run on the owner's thread; every member marked "network thread" is touched
// on the network thread only (the owner's calls post to it).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "waco/live/protocol.hpp"
#include "waco/live/server.hpp"

#include "waco/rosbridge/websocket_server.hpp"   // websocketpp on standalone asio, the server helpers

namespace waco::live {

using WsServer = rosbridge::WsServer;
using Hdl = rosbridge::Hdl;

class Server::Impl {
 public:
  explicit Impl(const ServerParams& params);
  ~Impl() { Shutdown(); }
  void Shutdown();

  // ---- owner side (streaming.cpp)
  void AddSchema(const mcap::Schema& schema);
  void AddChannel(const mcap::Channel& channel);
  void RemoveChannel(std::uint16_t channel_id);
  void Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data);
  ServerStats Stats() const;

  const ServerParams params_;
  int port_ = 0;

 private:
  static constexpr std::size_t kChannelIds = 1u << 16;   // mcap channel ids are u16
  struct Session {   // one client's subscriptions, both ways
    std::map<std::uint32_t, std::uint16_t> channel_of;        // subscription id -> channel
    std::map<std::uint16_t, std::uint32_t> subscription_of;   // channel -> subscription id
  };
  // What a queued message does to its channel's latched message (header comment of server.hpp).
  enum class Latch { kNone, kKeep, kDrop };
  // One item of the owner's calls, in their order: schemas and channels go
  // through the same queue as the messages, so that a message is never sent
  // (or latched) before its channel is known on the network thread.
  struct Queued {
    enum class Kind { kMessage, kSchema, kChannel, kRemoveChannel };
    Kind kind = Kind::kMessage;
    std::uint16_t channel_id = 0;
    std::uint64_t log_time_ns = 0;
    std::string data;
    Latch latch = Latch::kNone;
    bool deliver = true;   // false: a kDrop marker for a channel nobody subscribes to
    std::shared_ptr<const mcap::Schema> schema;     // kSchema
    std::shared_ptr<const mcap::Channel> channel;   // kChannel
  };
  // Queues `item` and makes sure a drain is coming; a `bounded` item beyond
  // queue_messages / queue_bytes is dropped (counted). Owner's thread.
  void Enqueue(Queued item, bool bounded);
  void Apply(Queued& item);   // network thread: one item of a drained batch

  // ---- connection handling (server.cpp), network thread
  bool OnValidate(Hdl hdl);
  void OnOpen(Hdl hdl);
  void OnClose(Hdl hdl);
  void OnMessage(Hdl hdl, const WsServer::message_ptr& m) noexcept;
  void Subscribe(Session& s, Hdl hdl, const protocol::ClientMessage& request);
  void Unsubscribe(Session& s, Hdl hdl, const protocol::ClientMessage& request);
  void EndSubscription(Session& s, std::uint32_t subscription_id);
  void SendStatus(Hdl hdl, protocol::StatusLevel level, const std::string& what) noexcept;
  void SendText(Hdl hdl, const std::string& text) noexcept;
  template <class F>
  void Post(F&& f) {   // runs f on the network thread; its exceptions are counted, never thrown
    asio::post(ws_.get_io_service(), [this, f = std::forward<F>(f)]() mutable {
      try {
        f();
      } catch (...) {
        ++internal_errors_;
      }
    });
  }

  // ---- streaming (streaming.cpp), network thread
  void OnChannel(const mcap::Channel& channel);
  void OnRemoveChannel(std::uint16_t channel_id);
  std::string AdvertiseAll() const;   // every channel, for a new client
  // The owner's calls never wake the network thread (a wake-up per message
  // cost the run's thread a context switch each on a loaded machine): it
  // drains the queue every drain_period_s instead.
  void ScheduleDrain();
  void Drain();                        // sends what the queue holds
  void SendToSubscribers(const Queued& message);
  void SendLatched(Hdl hdl, std::uint16_t channel_id, std::uint32_t subscription_id);
  void SendTime(std::uint64_t t_ns);

  WsServer ws_;
  std::thread thread_;
  std::future<void> done_;
  std::atomic<bool> stopped_{false};
  std::mutex shutdown_mu_;
  const std::string session_id_;

  // Network thread only.
  std::map<std::uint16_t, mcap::Schema> schemas_;
  std::map<std::uint16_t, mcap::Channel> channels_;   // advertised
  std::map<Hdl, Session, std::owner_less<Hdl>> sessions_;
  std::set<Hdl, std::owner_less<Hdl>> admitted_;     // handshakes accepted, not yet closed (max_clients)
  std::uint64_t last_time_ns_ = 0;
  bool time_sent_ = false;
  std::map<std::uint16_t, std::vector<Queued>> latched_;   // per channel: its messages at its first log time

  // Owner's thread only: where each channel is in latching its first log time's messages.
  struct LatchState {
    enum class Phase : std::uint8_t { kNew, kLatching, kDone } phase = Phase::kNew;
    std::uint64_t first_log_time_ns = 0;
    std::size_t messages = 0, bytes = 0;
  };
  std::vector<LatchState> latch_state_;   // by channel id
  Latch NextLatch(std::uint16_t channel_id, std::uint64_t log_time_ns, std::size_t bytes);

  // Shared: subscriptions per channel id (network thread writes, Write reads),
  // and the queue (under queue_mu_).
  std::unique_ptr<std::atomic<std::uint32_t>[]> subscribers_;
  std::mutex queue_mu_;
  std::deque<Queued> queue_;
  std::size_t queued_bytes_ = 0;
  std::unique_ptr<asio::steady_timer> drain_timer_;   // network thread (created before it starts)

  // Adds the wall time of the owner's Write() call it lives in to `total_ns`.
  class WriteTimer {
   public:
    explicit WriteTimer(std::atomic<std::uint64_t>& total_ns) : total_ns_(total_ns) {}
    ~WriteTimer() {
      total_ns_ += static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0_).count());
    }
    WriteTimer(const WriteTimer&) = delete;
    WriteTimer& operator=(const WriteTimer&) = delete;

   private:
    std::atomic<std::uint64_t>& total_ns_;
    const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  };
  std::atomic<std::uint64_t> write_ns_{0};

  std::atomic<int> clients_{0}, clients_peak_{0};
  std::atomic<std::uint64_t> connections_{0}, refused_handshakes_{0}, messages_sent_{0}, bytes_sent_{0},
      messages_unsubscribed_{0}, dropped_queue_full_{0}, dropped_slow_client_{0}, client_errors_{0},
      internal_errors_{0};
};

}  // namespace waco::live
