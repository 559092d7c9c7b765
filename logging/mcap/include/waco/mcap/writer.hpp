#pragma once
// An MCAP file writer (mcap.dev/spec): a MessageSink that writes one file.
//
// Layout: magic, Header, then chunks (Schema, Channel and Message records,
// compressed with zstd, lz4 or not at all), each followed by one MessageIndex
// per channel in it; DataEnd with the CRC-32 of every byte before it; the
// summary (every Schema, every Channel, one Statistics, a ChunkIndex per chunk),
// a SummaryOffset per summary group, the Footer with the summary's CRC-32, the
// magic. Schema and Channel records go into the chunk that is open when they
// are added, so every chunk can be decoded with the chunks before it: a run
// that is killed leaves a file whose complete chunks a reader still reads
// (reader.hpp), losing at most the open chunk (at most `chunk_size_bytes`, or
// `max_chunk_span_s` of log time) and the chunks queued for compression.
//
// Order: records reach the file in call order (file order is call order, also
// across chunks); log times may go backwards (chunk and file start/end times
// are minima and maxima).
// Units: times are nanoseconds (sink.hpp), sizes bytes.
// Threads: AddSchema/AddChannel/Write/Close from one thread at a time (the producer's,
// or the Bus's recording thread; Close after Bus::Drain).
// Write() only appends the record to the open chunk and, when the chunk is
// full, hands it to the writer's own thread, which compresses and writes it;
// the hand-over blocks only while `queue_chunks` chunks are already waiting.
// Errors: the path cannot be opened -> the constructor throws. A failure of the
// writer's thread (disk full, an I/O error) is raised, naming the file and the
// system's reason, by the next Write or by Close; the destructor closes the
// file too and never throws (it prints such an error to stderr instead).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "waco/mcap/records.hpp"
#include "waco/mcap/sink.hpp"

namespace waco::mcap {

// The zstd levels a Writer takes: zstd's fast levels (--fast=7 is -7) to its slowest.
inline constexpr int kZstdMinLevel = -7;
inline constexpr int kZstdMaxLevel = 22;

class Writer : public MessageSink {
 public:
  struct Params {
    Compression compression = Compression::kZstd;
    int zstd_level = 1;                             // -7..22 (zstd's levels; negative: its fast ones)
    // A chunk is handed over once its records reach this size, or before a
    // message that would take it past this size (a larger message gets a chunk of its own).
    std::uint64_t chunk_size_bytes = 4ull << 20;
    double max_chunk_span_s = 1.0;                  // ... or once its messages span this much log time (0: off)
    // Full chunks waiting for the writer's thread, at most (8 x 4 MiB: about 1 s
    // of a run's data at 10x real time, so a thread starved for CPU by other
    // processes for that long does not stall the run).
    std::size_t queue_chunks = 8;
    int thread_nice = 0;                            // the compressing thread's nice value (0..19; 0: the process's)
    std::string profile;                            // Header.profile ("" or e.g. "x-waco")
    std::string library = "waco-twin";              // Header.library
    // Throws std::invalid_argument naming the field and its value.
    void Validate() const;
  };

  // Creates (or truncates) `path`; throws std::runtime_error naming it when it cannot.
  explicit Writer(std::string path);
  Writer(std::string path, Params params);
  ~Writer() override;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Ids must be non-zero; adding an id twice is allowed only with the same content.
  void AddSchema(const Schema& schema) override;
  // Its schema must have been added (or be 0: none).
  void AddChannel(const Channel& channel) override;
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::string_view data) override;
  // Writes the open chunk, the summary and the footer, and closes the file.
  // Idempotent; throws std::runtime_error (naming the file) if writing failed.
  void Close();

  const std::string& path() const;
  std::uint64_t message_count() const;  // messages written so far
  std::uint64_t chunks_handed_over() const;
  // Wall time the producer spent waiting for room in the queue (Write, Close):
  // 0 while the writer's thread keeps up.
  double queue_wait_s() const;
  // Wall time the writer's own thread spent compressing and writing chunks;
  // known once Close() has joined it (before: throws std::logic_error).
  double thread_busy_s() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace waco::mcap
