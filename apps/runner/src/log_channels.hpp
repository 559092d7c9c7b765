#pragma once
// LogChannels (private to the runner): JSON topics on the run's message bus
// (RunOptions::bus, docs/logs.md), each schema registered once by its name
// however many topics use it. Without a bus (record.mcap off) it is inert:
// Add returns 0 and Write drops, so callers need not check, and Enabled()
// lets them skip encoding. A write that fails (the disk is full) is counted,
// never thrown: recording must not take the robot down. One thread: the run's.
// Post defers the encoding to the bus's recording thread (mcap::Bus::Post):
// the encoder must own copies of what it encodes (capture by value, never
// `this` or references to the recorder's state). Failures on that thread are
// counted by the bus (results.json's recording.mcap.thread_errors).

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "waco/mcap/sink.hpp"

namespace waco::runner {

class LogChannels {
 public:
  explicit LogChannels(mcap::Bus* bus) : bus_(bus) {}
  bool Enabled() const { return bus_ != nullptr; }
  // A channel `topic` of JSON messages with the schema `schema_name`, whose
  // document `schema_text` gives (called only for a schema not registered yet).
  std::uint16_t Add(const std::string& topic, const std::string& schema_name,
                    const std::function<std::string()>& schema_text);
  // One message at robot time t_s (log and publish time: the same).
  void Write(std::uint16_t channel, double t_s, std::string_view data);
  // The same message, encoded later by `encoder` on the bus's recording thread
  // (at once without one); `held_bytes`: what the encoder holds, for the bus's
  // queue limit. Drops without a bus or for channel 0, as Write does.
  void Post(std::uint16_t channel, double t_s, mcap::Bus::Encoder encoder,
            std::size_t held_bytes = mcap::Bus::kPostDefaultBytes);

  // A recorder's failure (counted, the first one kept).
  void Failed(const std::exception& e) {
    if (errors_++ == 0) first_error_ = e.what();
  }
  // Counts the wall time of a recorder's work (encoding and writing) while alive.
  class Timer {
   public:
    explicit Timer(LogChannels& log) : log_(log), t0_(std::chrono::steady_clock::now()) {}
    ~Timer() { log_.wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
    Timer(const Timer&) = delete;
    Timer& operator=(const Timer&) = delete;

   private:
    LogChannels& log_;
    std::chrono::steady_clock::time_point t0_;
  };
  // {wall_time_s, errors[, first_error]}: results.json's recording.stack.
  nlohmann::json Summary() const;

 private:
  mcap::Bus* bus_;
  double wall_s_ = 0.0;
  std::uint64_t errors_ = 0;
  std::string first_error_;
  std::map<std::string, std::uint16_t> schemas_;   // by name
};

}  // namespace waco::runner
