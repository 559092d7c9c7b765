#pragma once
// Where timestamped, schema-described messages go: the MCAP file writer
// (writer.hpp), the Foxglove live server (waco/live/server.hpp), or several at
// once through a Bus. The producer (the run's recorder) registers each schema
// and channel once, with ids it chooses through the Bus, then writes messages.
//
// Ids: schema ids and channel ids are 1-based and unique per Bus; every sink
// attached to the Bus sees the same ids, so a channel is the same number in the
// file and on the wire. Times are nanoseconds on the robot clock (0 at the
// robot's Activate).
//
// Threads. A sink's methods are called from one thread at a time; a sink that
// does I/O hands the bytes to its own thread. The Bus's own methods are called
// from one thread (the producer's). Without Params::threaded the sinks are
// called inline, on the producer's thread. With it, the Bus owns a recording
// thread: Attach, AddSchema, AddChannel, Write and Post only queue the call
// (ids, sequences and Count() are assigned at once, on the producer's thread)
// and the recording thread runs the queued calls in FIFO order, the same order
// and the same bytes as inline. Post's encoder runs there too, so it must own
// copies of what it encodes. Drain() waits until every call queued so far has
// reached the sinks; the sinks' own state (e.g. Writer::Close) may be touched
// by the producer only after Drain() or Stop().
// Back-pressure: when the queued bytes would pass queue_bytes_limit, the
// producer's call blocks until the recording thread has made room (counted in
// stats().post_blocked_s); a call larger than the limit waits for an empty queue.
// Errors: inline, an encoder's or a sink's exception propagates to the caller
// (as Write's always did). Threaded, it is caught on the recording thread,
// counted and the first message kept (stats()): never lost, never a crash; the
// other sinks still get the call. Unknown ids throw at once in both modes.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace waco::mcap {

struct Schema {
  std::uint16_t id = 0;
  std::string name;       // e.g. "foxglove.PointCloud"
  std::string encoding;   // e.g. "jsonschema"
  std::string data;       // the schema itself (a JSON Schema document)
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;             // e.g. "/lidar/points"
  std::string message_encoding;  // e.g. "json"
  std::map<std::string, std::string> metadata;
};

class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual void AddSchema(const Schema& schema) = 0;
  virtual void AddChannel(const Channel& channel) = 0;
  // `sequence` counts per channel from 0; `data` is one encoded message.
  virtual void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, std::string_view data) = 0;
};

// Hands out ids and fans every call out to the attached sinks (not owned; they
// must outlive the Bus or its Stop()). Sinks attached later are told every
// schema and channel registered so far.
class Bus {
 public:
  struct Params {
    bool threaded = false;                          // run the sinks (and encoders) on the Bus's own thread
    std::size_t queue_bytes_limit = 64ull << 20;    // bytes queued for that thread before the producer blocks
    int thread_nice = 0;                            // that thread's nice value (0..19; 0: the process's)
    // Throws std::invalid_argument naming the field and its value.
    void Validate() const;
  };
  // Produces one message's bytes; owns (copies of) whatever it encodes.
  using Encoder = std::function<std::string()>;
  // Bytes a Post is counted as holding when its caller gives no better figure.
  static constexpr std::size_t kPostDefaultBytes = 256;

  // What the recording thread did (all 0 inline). Wall times in seconds.
  struct Stats {
    double post_blocked_s = 0.0;     // producer: waiting for room in the queue
    double thread_busy_s = 0.0;      // recording thread: running encoders and sinks
    double thread_encode_s = 0.0;    // ... of it, running encoders
    std::uint64_t calls = 0;         // calls run by the recording thread
    std::size_t queue_bytes_peak = 0;
    std::uint64_t errors = 0;        // encoder or sink exceptions on the recording thread
    std::string first_error;
  };

  Bus();
  explicit Bus(Params params);
  ~Bus();   // Stop()
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  void Attach(MessageSink* sink);
  std::uint16_t AddSchema(std::string name, std::string encoding, std::string data);
  std::uint16_t AddChannel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                           std::map<std::string, std::string> metadata = {});
  void Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::string_view data);
  // A deferred Write: `encoder` makes the message's bytes on the recording
  // thread (inline: at once). `held_bytes`: what the encoder holds and makes,
  // for the queue's byte limit (e.g. a copied LiDAR sweep's size).
  void Post(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, Encoder encoder,
            std::size_t held_bytes = kPostDefaultBytes);
  // Waits until every call queued so far has reached the sinks (inline: no-op).
  void Drain();
  // Drains and joins the recording thread; later calls run inline. Idempotent.
  void Stop() noexcept;
  bool threaded() const;
  Stats stats() const;   // safe while the thread runs

  // Messages written per channel so far (index: channel id).
  std::uint64_t Count(std::uint16_t channel_id) const;
  const std::vector<Channel>& channels() const { return channels_; }
  const std::vector<Schema>& schemas() const { return schemas_; }

 private:
  struct Thread;
  struct Call;
  std::uint32_t NextSequence(std::uint16_t channel_id, const char* what);
  void Run(Call call);   // inline, or queued for the recording thread

  std::vector<MessageSink*> attached_;   // producer side: refuses a double Attach
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::uint64_t> counts_;  // per channel id (index 0 unused)
  std::unique_ptr<Thread> thread_;     // null inline (or after Stop)
  // The sinks and what they were told: the recording thread's (inline: the producer's).
  struct Fanout;
  std::unique_ptr<Fanout> fanout_;
  Stats stopped_stats_;                // the thread's stats, kept by Stop()
};

// Robot-clock seconds to MCAP nanoseconds (negative times clamp to 0).
std::uint64_t ToNanoseconds(double t_s);

}  // namespace waco::mcap
