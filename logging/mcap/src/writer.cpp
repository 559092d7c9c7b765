#include "waco/mcap/writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "compression.hpp"
#include "waco/common/thread_priority.hpp"
#include "waco/common/profile.hpp"
#include "wire.hpp"

namespace waco::mcap {
namespace {

constexpr std::uint64_t kMaxChunkSizeBytes = 1ull << 31;  // 2 GiB: far above any useful chunk
constexpr double kNanosecondsPerSecond = 1e9;
constexpr mode_t kFileMode = 0644;

// Records of one chunk, before compression.
struct PendingChunk {
  std::string records;
  std::map<std::uint16_t, std::vector<wire::IndexEntry>> index;  // channel -> (log time, offset)
  bool has_messages = false;
  std::uint64_t start_ns = 0, end_ns = 0;
};

void WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("write failed: ") + std::strerror(errno));
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

}  // namespace

void Writer::Params::Validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("mcap::Writer::Params: " + what); };
  if (compression != Compression::kZstd && compression != Compression::kLz4 && compression != Compression::kNone) {
    fail("compression: unknown value " + std::to_string(static_cast<int>(compression)));
  }
  if (zstd_level < kZstdMinLevel || zstd_level > kZstdMaxLevel) {
    fail("zstd_level: " + std::to_string(zstd_level) + " is outside " + std::to_string(kZstdMinLevel) + ".." + std::to_string(kZstdMaxLevel) + " (negative: zstd's fast levels)");
  }
  if (chunk_size_bytes == 0 || chunk_size_bytes > kMaxChunkSizeBytes) {
    fail("chunk_size_bytes: " + std::to_string(chunk_size_bytes) + " is outside 1..2^31");
  }
  if (!std::isfinite(max_chunk_span_s) || max_chunk_span_s < 0.0) {
    fail("max_chunk_span_s: " + std::to_string(max_chunk_span_s) + " must be finite and >= 0 (0: off)");
  }
  if (queue_chunks == 0) fail("queue_chunks: must be at least 1");
  if (thread_nice < 0 || thread_nice > common::kNiceMax)
    fail("thread_nice: " + std::to_string(thread_nice) + " is outside 0.." + std::to_string(common::kNiceMax));
}

struct Writer::Impl {
  Impl(std::string path_in, Params params_in);
  void Fail(const std::string& what);
  void ThrowIfFailed();
  void HandOver();
  void Finish();
  // The writer's thread.
  void Run();
  void WriteHeader();
  void WriteChunk(PendingChunk& chunk);
  void WriteSummary();
  void Emit(std::string_view bytes, bool data_section);

  const std::string path;
  const Params params;
  int fd = -1;
  // Producer side.
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  Statistics stats;
  PendingChunk open;
  std::uint64_t span_ns = 0;
  bool closed = false;
  std::uint64_t handed_over = 0;
  double wait_s = 0.0;
  // Shared with the writer's thread (under `mutex`).
  std::mutex mutex;
  std::condition_variable work, space;
  std::deque<PendingChunk> queue;
  std::vector<std::string> spare;  // emptied record buffers, reused
  bool closing = false;
  std::string error;
  std::atomic<bool> failed{false};
  // The writer's thread only.
  std::uint64_t offset = 0;
  Crc32 data_crc;
  std::vector<ChunkIndex> chunk_indexes;
  std::unique_ptr<Compressor> compressor;
  double busy_s = 0.0;   // compressing and writing; read by the producer after the join
  std::thread thread;
};

Writer::Impl::Impl(std::string path_in, Params params_in) : path(std::move(path_in)), params(std::move(params_in)) {
  params.Validate();
  fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, kFileMode);
  if (fd < 0) throw std::runtime_error(path + ": cannot create the MCAP file: " + std::strerror(errno));
  span_ns = static_cast<std::uint64_t>(params.max_chunk_span_s * kNanosecondsPerSecond);
  compressor = std::make_unique<Compressor>(params.compression, params.zstd_level);
  open.records.reserve(params.chunk_size_bytes);
  thread = std::thread([this] { Run(); });
}

void Writer::Impl::Fail(const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex);
  if (error.empty()) error = path + ": " + what;
  failed = true;
}

void Writer::Impl::ThrowIfFailed() {
  if (!failed) return;
  std::lock_guard<std::mutex> lock(mutex);
  throw std::runtime_error(error);
}

void Writer::Impl::HandOver() {
  std::unique_lock<std::mutex> lock(mutex);
  auto has_room = [&] { return queue.size() < params.queue_chunks; };
  if (!has_room()) {
    const auto t0 = std::chrono::steady_clock::now();
    space.wait(lock, has_room);
    wait_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  ++handed_over;
  queue.push_back(std::move(open));
  open = PendingChunk{};
  if (!spare.empty()) {
    open.records = std::move(spare.back());
    spare.pop_back();
  } else {
    open.records.reserve(params.chunk_size_bytes);
  }
  lock.unlock();
  work.notify_one();
}

void Writer::Impl::Finish() {
  if (!open.records.empty()) HandOver();
  {
    std::lock_guard<std::mutex> lock(mutex);
    closing = true;
  }
  work.notify_one();
  thread.join();
  if (::close(fd) != 0 && !failed) Fail(std::string("close failed: ") + std::strerror(errno));
  fd = -1;
}

void Writer::Impl::Run() {
  static const common::profile::Section kChunk("mcap.write_chunk");   // compression and the file write
  common::profile::NameThisThread("mcap_writer");
  common::LowerThisThreadPriority(params.thread_nice);   // refused: the thread runs at the process's priority
  try {
    WriteHeader();
  } catch (const std::exception& e) {
    Fail(e.what());
  }
  for (;;) {
    PendingChunk chunk;
    {
      std::unique_lock<std::mutex> lock(mutex);
      work.wait(lock, [&] { return !queue.empty() || closing; });
      if (queue.empty()) break;
      chunk = std::move(queue.front());
      queue.pop_front();
    }
    space.notify_one();
    if (!failed) {
      const auto t0 = std::chrono::steady_clock::now();
      common::profile::Scope scope(kChunk);
      try {
        WriteChunk(chunk);
      } catch (const std::exception& e) {
        Fail(e.what());
      }
      busy_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    chunk.records.clear();
    std::lock_guard<std::mutex> lock(mutex);
    spare.push_back(std::move(chunk.records));
  }
  if (failed) return;
  try {
    WriteSummary();
  } catch (const std::exception& e) {
    Fail(e.what());
  }
}

void Writer::Impl::Emit(std::string_view bytes, bool data_section) {
  WriteAll(fd, bytes);
  if (data_section) data_crc.Update(bytes);
  offset += bytes.size();
}

void Writer::Impl::WriteHeader() {
  std::string bytes(reinterpret_cast<const char*>(kMagic.data()), kMagic.size());
  wire::ByteWriter w(bytes);
  wire::PutHeader(w, params.profile, params.library);
  Emit(bytes, true);
}

void Writer::Impl::WriteChunk(PendingChunk& chunk) {
  const std::string_view compressed = compressor->Compress(chunk.records);
  const std::string_view compression = CompressionName(params.compression);
  ChunkIndex index;
  index.message_start_time = chunk.has_messages ? chunk.start_ns : 0;
  index.message_end_time = chunk.has_messages ? chunk.end_ns : 0;
  index.chunk_start_offset = offset;
  index.compression = std::string(compression);
  index.compressed_size = compressed.size();
  index.uncompressed_size = chunk.records.size();
  // The Chunk record: its fields, then the records field's bytes.
  std::string head;
  wire::ByteWriter w(head);
  w.U8(static_cast<std::uint8_t>(Opcode::kChunk));
  const std::uint64_t fields_bytes = 8 + 8 + 8 + 4 + 4 + compression.size() + 8;
  w.U64(fields_bytes + compressed.size());
  w.U64(index.message_start_time);
  w.U64(index.message_end_time);
  w.U64(index.uncompressed_size);
  w.U32(ComputeCrc32(chunk.records));
  w.String(compression);
  w.U64(compressed.size());
  Emit(head, true);
  Emit(compressed, true);
  index.chunk_length = offset - index.chunk_start_offset;
  // One MessageIndex per channel in the chunk, in channel order.
  std::string indexes;
  wire::ByteWriter iw(indexes);
  for (auto& [channel_id, entries] : chunk.index) {
    std::stable_sort(entries.begin(), entries.end(),
                     [](const wire::IndexEntry& a, const wire::IndexEntry& b) { return a.first < b.first; });
    index.message_index_offsets[channel_id] = offset + indexes.size();
    wire::PutMessageIndex(iw, channel_id, entries);
  }
  index.message_index_length = indexes.size();
  Emit(indexes, true);
  chunk_indexes.push_back(std::move(index));
}

void Writer::Impl::WriteSummary() {
  std::string bytes;
  wire::ByteWriter w(bytes);
  wire::PutDataEnd(w, data_crc.Value());
  Emit(bytes, false);
  bytes.clear();
  const std::uint64_t summary_start = offset;
  struct Group {
    Opcode opcode;
    std::size_t start, end;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, auto&& put) {
    const std::size_t start = bytes.size();
    put();
    if (bytes.size() > start) groups.push_back({op, start, bytes.size()});
  };
  // Written once the queue has drained: the producer no longer touches these.
  stats.chunk_count = static_cast<std::uint32_t>(chunk_indexes.size());
  group(Opcode::kSchema, [&] { for (const auto& [id, s] : schemas) wire::PutSchema(w, s); });
  group(Opcode::kChannel, [&] { for (const auto& [id, c] : channels) wire::PutChannel(w, c); });
  group(Opcode::kStatistics, [&] { wire::PutStatistics(w, stats); });
  group(Opcode::kChunkIndex, [&] { for (const auto& c : chunk_indexes) wire::PutChunkIndex(w, c); });
  const std::uint64_t summary_offset_start = summary_start + bytes.size();
  for (const Group& g : groups) wire::PutSummaryOffset(w, g.opcode, summary_start + g.start, g.end - g.start);
  wire::PutFooterUpToCrc(w, summary_start, summary_offset_start);
  w.U32(ComputeCrc32(bytes));
  w.Bytes(std::string_view(reinterpret_cast<const char*>(kMagic.data()), kMagic.size()));
  Emit(bytes, false);
}

Writer::Writer(std::string path) : Writer(std::move(path), Params{}) {}

Writer::Writer(std::string path, Params params) : impl_(std::make_unique<Impl>(std::move(path), std::move(params))) {}

Writer::~Writer() {
  if (impl_->closed) return;  // Close() has raised whatever went wrong
  try {
    Close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "waco::mcap::Writer: %s\n", e.what());
  }
}

const std::string& Writer::path() const { return impl_->path; }
std::uint64_t Writer::message_count() const { return impl_->stats.message_count; }
std::uint64_t Writer::chunks_handed_over() const { return impl_->handed_over; }
double Writer::queue_wait_s() const { return impl_->wait_s; }
double Writer::thread_busy_s() const {
  if (!impl_->closed) throw std::logic_error(impl_->path + ": thread_busy_s() before Close()");
  return impl_->busy_s;
}

void Writer::AddSchema(const Schema& schema) {
  Impl& m = *impl_;
  m.ThrowIfFailed();
  if (m.closed) throw std::logic_error(m.path + ": AddSchema after Close");
  if (schema.id == 0) throw std::invalid_argument(m.path + ": schema '" + schema.name + "': id 0 is reserved");
  const auto [it, added] = m.schemas.emplace(schema.id, schema);
  if (!added) {
    const Schema& old = it->second;
    if (old.name != schema.name || old.encoding != schema.encoding || old.data != schema.data) {
      throw std::invalid_argument(m.path + ": schema id " + std::to_string(schema.id) + " is '" + old.name +
                                  "' already, cannot also be '" + schema.name + "'");
    }
    return;
  }
  m.stats.schema_count = static_cast<std::uint16_t>(m.schemas.size());
  wire::ByteWriter w(m.open.records);
  wire::PutSchema(w, schema);
}

void Writer::AddChannel(const Channel& channel) {
  Impl& m = *impl_;
  m.ThrowIfFailed();
  if (m.closed) throw std::logic_error(m.path + ": AddChannel after Close");
  if (channel.id == 0) throw std::invalid_argument(m.path + ": channel '" + channel.topic + "': id 0 is reserved");
  if (channel.schema_id != 0 && m.schemas.count(channel.schema_id) == 0) {
    throw std::invalid_argument(m.path + ": channel '" + channel.topic + "': schema id " +
                                std::to_string(channel.schema_id) + " was never added");
  }
  const auto [it, added] = m.channels.emplace(channel.id, channel);
  if (!added) {
    const Channel& old = it->second;
    if (old.topic != channel.topic || old.schema_id != channel.schema_id ||
        old.message_encoding != channel.message_encoding || old.metadata != channel.metadata) {
      throw std::invalid_argument(m.path + ": channel id " + std::to_string(channel.id) + " is '" + old.topic +
                                  "' already, cannot also be '" + channel.topic + "'");
    }
    return;
  }
  m.stats.channel_count = static_cast<std::uint32_t>(m.channels.size());
  m.stats.channel_message_counts[channel.id] = 0;
  wire::ByteWriter w(m.open.records);
  wire::PutChannel(w, channel);
}

void Writer::Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, std::string_view data) {
  Impl& m = *impl_;
  m.ThrowIfFailed();
  if (m.closed) throw std::logic_error(m.path + ": Write after Close");
  const auto counted = m.stats.channel_message_counts.find(channel_id);
  if (counted == m.stats.channel_message_counts.end()) {
    throw std::invalid_argument(m.path + ": Write on channel id " + std::to_string(channel_id) +
                                ", which was never added");
  }
  // A message that would overflow the open chunk's buffer starts the next
  // chunk instead (no reallocation: the buffers keep their capacity).
  constexpr std::size_t kMessageRecordBytes = kRecordPrefixBytes + 2 + 4 + 8 + 8;
  if (m.open.has_messages && m.open.records.size() + kMessageRecordBytes + data.size() > m.params.chunk_size_bytes) {
    m.HandOver();
  }
  PendingChunk& c = m.open;
  c.index[channel_id].emplace_back(log_time_ns, c.records.size());
  wire::ByteWriter w(c.records);
  wire::PutMessage(w, channel_id, sequence, log_time_ns, publish_time_ns, data);
  c.start_ns = c.has_messages ? std::min(c.start_ns, log_time_ns) : log_time_ns;
  c.end_ns = c.has_messages ? std::max(c.end_ns, log_time_ns) : log_time_ns;
  c.has_messages = true;
  Statistics& s = m.stats;
  s.message_start_time = s.message_count > 0 ? std::min(s.message_start_time, log_time_ns) : log_time_ns;
  s.message_end_time = s.message_count > 0 ? std::max(s.message_end_time, log_time_ns) : log_time_ns;
  ++s.message_count;
  ++counted->second;
  if (c.records.size() >= m.params.chunk_size_bytes || (m.span_ns > 0 && c.end_ns - c.start_ns >= m.span_ns)) {
    m.HandOver();
  }
}

void Writer::Close() {
  Impl& m = *impl_;
  if (!m.closed) {
    m.closed = true;
    m.Finish();
  }
  m.ThrowIfFailed();
}

}  // namespace waco::mcap
