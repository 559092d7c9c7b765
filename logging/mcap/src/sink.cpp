#include "waco/mcap/sink.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <variant>

#include "waco/common/thread_priority.hpp"

#include "waco/common/profile.hpp"

namespace waco::mcap {
namespace {

constexpr std::uint32_t kMaxId = std::numeric_limits<std::uint16_t>::max();
// Bytes a queued call is counted as besides its payload (its bookkeeping).
constexpr std::size_t kCallOverheadBytes = 64;
// The recording thread is woken once this many calls or bytes are queued, and
// otherwise every kPoll (the live view's latency, at most).
constexpr std::size_t kWakeCalls = 256;
constexpr std::size_t kWakeBytes = 1u << 20;
constexpr std::chrono::milliseconds kPoll{5};

using SteadyClock = std::chrono::steady_clock;

double SecondsSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

struct AttachCall {
  MessageSink* sink = nullptr;
};

struct MessageCall {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::string data;          // the bytes, or empty with
  Bus::Encoder encoder;      // ... the encoder that makes them
};

// Exceptions caught on the recording thread: counted, the first one kept.
struct Errors {
  std::uint64_t count = 0;
  std::string first;
  void Add(const char* what) {
    if (count++ == 0) first = what;
  }
};

// Runs `fn`; with `errors`, an exception is kept there instead of thrown.
template <class Fn>
void Guarded(Errors* errors, Fn&& fn) {
  if (!errors) return fn();
  try {
    fn();
  } catch (const std::exception& e) {
    errors->Add(e.what());
  } catch (...) {
    errors->Add("unknown exception (not a std::exception)");
  }
}

}  // namespace

struct Bus::Call {
  std::variant<AttachCall, Schema, Channel, MessageCall> what;
};

// The sinks and the schemas and channels they were told, on the thread that
// calls them (the recording thread, or inline the producer's).
struct Bus::Fanout {
  std::vector<MessageSink*> sinks;
  std::vector<Schema> schemas;
  std::vector<Channel> channels;

  // Inline (`errors` null) the first exception propagates, as Write's always did.
  void Do(Call& call, Errors* errors, double& encode_s) {
    if (auto* a = std::get_if<AttachCall>(&call.what)) {
      Guarded(errors, [&] {
        for (const Schema& schema : schemas) a->sink->AddSchema(schema);
        for (const Channel& channel : channels) a->sink->AddChannel(channel);
      });
      sinks.push_back(a->sink);
    } else if (auto* s = std::get_if<Schema>(&call.what)) {
      schemas.push_back(std::move(*s));
      for (MessageSink* sink : sinks) Guarded(errors, [&] { sink->AddSchema(schemas.back()); });
    } else if (auto* c = std::get_if<Channel>(&call.what)) {
      channels.push_back(std::move(*c));
      for (MessageSink* sink : sinks) Guarded(errors, [&] { sink->AddChannel(channels.back()); });
    } else {
      Write(std::get<MessageCall>(call.what), errors, encode_s);
    }
  }

  void Write(MessageCall& m, Errors* errors, double& encode_s) {
    if (m.encoder) {
      const auto t0 = SteadyClock::now();
      bool encoded = false;
      Guarded(errors, [&] {
        m.data = m.encoder();
        encoded = true;
      });
      encode_s += SecondsSince(t0);
      if (!encoded) return;   // counted in `errors`; no sink gets a message that could not be made
    }
    for (MessageSink* sink : sinks)
      Guarded(errors, [&] { sink->Write(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data); });
  }
};

// The recording thread and its FIFO of calls (shared state under `mutex`).
struct Bus::Thread {
  struct Queued {
    Call call;
    std::size_t bytes = 0;
  };

  Thread(const Params& params_in, Fanout& fanout_in) : params(params_in), fanout(fanout_in) {
    thread = std::thread([this] { Loop(); });
  }

  static inline const common::profile::Section kBatch{"record.encode_and_write"};
  static inline const common::profile::Section kBlocked{"wait.recording_queue"};
  static inline const common::profile::Section kDrain{"wait.recording_drain"};

  void Push(Call call, std::size_t bytes) {
    std::unique_lock<std::mutex> lock(mutex);
    // queued_bytes counts the batch the thread is running too: the memory bound.
    const auto fits = [&] { return queued_bytes == 0 || queued_bytes + bytes <= params.queue_bytes_limit; };
    if (!fits()) {
      common::profile::Scope blocked(kBlocked);
      const auto t0 = SteadyClock::now();
      ++producer_waiting;
      work.notify_one();
      room.wait(lock, fits);
      --producer_waiting;
      stats.post_blocked_s += SecondsSince(t0);
    }
    queue.push_back({std::move(call), bytes});
    queued_bytes += bytes;
    stats.queue_bytes_peak = std::max(stats.queue_bytes_peak, queued_bytes);
    ++posted;
    // Woken per batch, not per call: a wake-up per message costs the producer
    // more than the message (the thread also wakes every kPoll on its own).
    const bool wake = thread_waiting && (queue.size() >= kWakeCalls || queued_bytes >= kWakeBytes);
    lock.unlock();
    if (wake) work.notify_one();
  }

  void Drain() {
    common::profile::Scope drain(kDrain);
    std::unique_lock<std::mutex> lock(mutex);
    const std::uint64_t target = posted;
    ++producer_waiting;
    work.notify_one();
    room.wait(lock, [&] { return finished >= target; });
    --producer_waiting;
  }

  void StopAndJoin() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
    }
    work.notify_one();
    thread.join();
  }

  // Under `mutex`: a batch worth waking for, or calls someone waits for.
  bool Ready() const {
    if (stopping) return true;
    return !queue.empty() && (queue.size() >= kWakeCalls || queued_bytes >= kWakeBytes || producer_waiting > 0);
  }

  void Loop() {
    common::profile::NameThisThread("recorder");
    common::LowerThisThreadPriority(params.thread_nice);   // refused: the thread runs at the process's priority
    for (;;) {
      std::deque<Queued> batch;
      {
        std::unique_lock<std::mutex> lock(mutex);
        thread_waiting = true;
        work.wait_for(lock, kPoll, [&] { return Ready(); });
        thread_waiting = false;
        if (queue.empty()) {
          if (stopping) return;   // and everything queued is done
          continue;
        }
        batch.swap(queue);
      }
      RunBatch(batch);
    }
  }

  void RunBatch(std::deque<Queued>& batch) {
    common::profile::Scope scope(kBatch);
    const auto t0 = SteadyClock::now();
    Errors errors;
    double encode_s = 0.0;
    std::size_t bytes = 0;
    const std::size_t calls = batch.size();
    for (Queued& q : batch) {
      Guarded(&errors, [&] { fanout.Do(q.call, &errors, encode_s); });
      bytes += q.bytes;
      q.call = Call{};   // its copies freed now, not with the batch
    }
    const double busy_s = SecondsSince(t0);
    std::unique_lock<std::mutex> lock(mutex);
    queued_bytes -= bytes;
    finished += calls;
    stats.calls += calls;
    Account(busy_s, encode_s, errors);
    const bool wake = producer_waiting > 0;
    lock.unlock();
    if (wake) room.notify_all();
  }

  // Under `mutex`.
  void Account(double busy_s, double encode_s, const Errors& errors) {
    stats.thread_busy_s += busy_s;
    stats.thread_encode_s += encode_s;
    if (errors.count > 0 && stats.errors == 0) stats.first_error = errors.first;
    stats.errors += errors.count;
  }

  const Params params;
  Fanout& fanout;
  mutable std::mutex mutex;
  std::condition_variable work, room;
  std::deque<Queued> queue;
  std::size_t queued_bytes = 0;
  std::uint64_t posted = 0, finished = 0;
  int producer_waiting = 0;
  bool thread_waiting = false;
  bool stopping = false;
  Stats stats;
  std::thread thread;   // last: started once everything above exists
};

void Bus::Params::Validate() const {
  if (queue_bytes_limit == 0)
    throw std::invalid_argument("mcap::Bus::Params: queue_bytes_limit is 0; it must be > 0 bytes (e.g. 64 MiB)");
  if (thread_nice < 0 || thread_nice > common::kNiceMax)
    throw std::invalid_argument("mcap::Bus::Params: thread_nice = " + std::to_string(thread_nice) + ": must be 0.." +
                                std::to_string(common::kNiceMax));
}

Bus::Bus() : Bus(Params{}) {}

Bus::Bus(Params params) : fanout_(std::make_unique<Fanout>()) {
  params.Validate();
  if (params.threaded) thread_ = std::make_unique<Thread>(params, *fanout_);
}

Bus::~Bus() { Stop(); }

void Bus::Run(Call call) {
  double encode_s = 0.0;
  if (!thread_) return fanout_->Do(call, nullptr, encode_s);
  std::size_t bytes = kCallOverheadBytes;
  if (const auto* s = std::get_if<Schema>(&call.what)) bytes += s->name.size() + s->data.size();
  if (const auto* c = std::get_if<Channel>(&call.what)) bytes += c->topic.size();
  if (const auto* m = std::get_if<MessageCall>(&call.what)) bytes += m->data.size();
  thread_->Push(std::move(call), bytes);
}

void Bus::Attach(MessageSink* sink) {
  if (sink == nullptr) throw std::invalid_argument("mcap::Bus::Attach: sink is null");
  if (std::find(attached_.begin(), attached_.end(), sink) != attached_.end()) {
    throw std::invalid_argument("mcap::Bus::Attach: this sink is already attached");
  }
  Run(Call{AttachCall{sink}});
  attached_.push_back(sink);
}

std::uint16_t Bus::AddSchema(std::string name, std::string encoding, std::string data) {
  if (schemas_.size() >= kMaxId) {
    throw std::length_error("mcap::Bus::AddSchema: all 65535 schema ids are taken (schema '" + name + "')");
  }
  Schema schema;
  schema.id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schema.name = std::move(name);
  schema.encoding = std::move(encoding);
  schema.data = std::move(data);
  schemas_.push_back(schema);
  Run(Call{std::move(schema)});
  return schemas_.back().id;
}

std::uint16_t Bus::AddChannel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                              std::map<std::string, std::string> metadata) {
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("mcap::Bus::AddChannel: topic '" + topic + "': schema id " +
                                std::to_string(schema_id) + " was never added (" +
                                std::to_string(schemas_.size()) + " schemas so far; 0 means none)");
  }
  if (channels_.size() >= kMaxId) {
    throw std::length_error("mcap::Bus::AddChannel: all 65535 channel ids are taken (topic '" + topic + "')");
  }
  Channel channel;
  channel.id = static_cast<std::uint16_t>(channels_.size() + 1);
  channel.schema_id = schema_id;
  channel.topic = std::move(topic);
  channel.message_encoding = std::move(message_encoding);
  channel.metadata = std::move(metadata);
  channels_.push_back(channel);
  if (counts_.empty()) counts_.push_back(0);  // index 0 is unused
  counts_.push_back(0);
  Run(Call{std::move(channel)});
  return channels_.back().id;
}

std::uint32_t Bus::NextSequence(std::uint16_t channel_id, const char* what) {
  if (channel_id == 0 || channel_id > channels_.size()) {
    throw std::invalid_argument(std::string("mcap::Bus::") + what + ": channel id " + std::to_string(channel_id) +
                                " was never added (" + std::to_string(channels_.size()) + " channels)");
  }
  std::uint64_t& count = counts_[channel_id];
  // The sequence wraps like the field it fills (uint32, spec: Message.sequence).
  const auto sequence = static_cast<std::uint32_t>(count);
  ++count;
  return sequence;
}

void Bus::Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                std::string_view data) {
  const std::uint32_t sequence = NextSequence(channel_id, "Write");
  if (!thread_) {
    // Inline: the caller's bytes as they are, no copy.
    for (MessageSink* sink : fanout_->sinks) sink->Write(channel_id, sequence, log_time_ns, publish_time_ns, data);
    return;
  }
  Run(Call{MessageCall{channel_id, sequence, log_time_ns, publish_time_ns, std::string(data), nullptr}});
}

void Bus::Post(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, Encoder encoder,
               std::size_t held_bytes) {
  if (!encoder) throw std::invalid_argument("mcap::Bus::Post: channel id " + std::to_string(channel_id) +
                                            ": the encoder is empty");
  const std::uint32_t sequence = NextSequence(channel_id, "Post");
  MessageCall message{channel_id, sequence, log_time_ns, publish_time_ns, {}, std::move(encoder)};
  if (!thread_) {
    double encode_s = 0.0;
    return fanout_->Write(message, nullptr, encode_s);
  }
  thread_->Push(Call{std::move(message)}, kCallOverheadBytes + held_bytes);
}

void Bus::Drain() {
  if (thread_) thread_->Drain();
}

void Bus::Stop() noexcept {
  if (!thread_) return;
  thread_->StopAndJoin();
  stopped_stats_ = thread_->stats;
  thread_.reset();
}

bool Bus::threaded() const { return thread_ != nullptr; }

Bus::Stats Bus::stats() const {
  if (!thread_) return stopped_stats_;
  std::lock_guard<std::mutex> lock(thread_->mutex);
  return thread_->stats;
}

std::uint64_t Bus::Count(std::uint16_t channel_id) const {
  if (channel_id == 0 || channel_id >= counts_.size()) {
    throw std::out_of_range("mcap::Bus::Count: channel id " + std::to_string(channel_id) + " was never added (" +
                            std::to_string(channels_.size()) + " channels)");
  }
  return counts_[channel_id];
}

std::uint64_t ToNanoseconds(double t_s) {
  constexpr double kNanosecondsPerSecond = 1e9;
  if (std::isnan(t_s)) throw std::invalid_argument("mcap::ToNanoseconds: the time is NaN");
  if (t_s <= 0.0) return 0;
  const double t_ns = std::round(t_s * kNanosecondsPerSecond);
  constexpr auto kMax = static_cast<double>(std::numeric_limits<std::uint64_t>::max());
  if (t_ns >= kMax) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(t_ns);
}

}  // namespace waco::mcap
