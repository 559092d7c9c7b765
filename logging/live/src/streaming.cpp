// Server::Impl's streaming (see server_impl.hpp): the producer's schemas,
// channels and messages, and what the network thread sends from them.

#include <algorithm>

#include "server_impl.hpp"

namespace waco::live {

// ---- owner side: copies handed to the network thread, never a wait on it

void Server::Impl::AddSchema(const mcap::Schema& schema) {
  if (stopped_) return;
  Queued item;
  item.kind = Queued::Kind::kSchema;
  item.schema = std::make_shared<const mcap::Schema>(schema);
  Enqueue(std::move(item), false);
}

void Server::Impl::AddChannel(const mcap::Channel& channel) {
  if (stopped_) return;
  latch_state_[channel.id] = LatchState{};   // a new channel (or one re-registered) latches afresh
  Queued item;
  item.kind = Queued::Kind::kChannel;
  item.channel = std::make_shared<const mcap::Channel>(channel);
  Enqueue(std::move(item), false);
}

void Server::Impl::RemoveChannel(std::uint16_t channel_id) {
  if (stopped_) return;
  Queued item;
  item.kind = Queued::Kind::kRemoveChannel;
  item.channel_id = channel_id;
  Enqueue(std::move(item), false);
}

// Messages that latch (kKeep) are queued whatever the subscriptions, as is
// the one marker that ends a channel's latch (kDrop); both bypass the
// queue's limits (latch_max_* bound them).
Server::Impl::Latch Server::Impl::NextLatch(std::uint16_t channel_id, std::uint64_t log_time_ns, std::size_t bytes) {
  LatchState& st = latch_state_[channel_id];
  if (st.phase == LatchState::Phase::kDone) return Latch::kNone;
  if (st.phase == LatchState::Phase::kNew) {
    st.phase = LatchState::Phase::kLatching;
    st.first_log_time_ns = log_time_ns;
  }
  const bool within = log_time_ns == st.first_log_time_ns && st.messages < params_.latch_max_messages &&
                      st.bytes + bytes <= params_.latch_max_bytes;
  if (!within) {
    st.phase = LatchState::Phase::kDone;
    return Latch::kDrop;
  }
  ++st.messages;
  st.bytes += bytes;
  return Latch::kKeep;
}

void Server::Impl::Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data) {
  if (stopped_) return;
  const WriteTimer timer(write_ns_);
  const Latch latch = NextLatch(channel_id, log_time_ns, data.size());
  const bool subscribed = subscribers_[channel_id].load(std::memory_order_relaxed) > 0;
  if (!subscribed) ++messages_unsubscribed_;
  if (!subscribed && latch == Latch::kNone) return;
  Queued item;
  item.channel_id = channel_id;
  item.log_time_ns = log_time_ns;
  if (subscribed || latch == Latch::kKeep) item.data.assign(data.data(), data.size());   // before the lock
  item.latch = latch;
  item.deliver = subscribed;
  Enqueue(std::move(item), latch == Latch::kNone);
}

void Server::Impl::Enqueue(Queued item, bool bounded) {
  {
    std::lock_guard<std::mutex> lock(queue_mu_);
    if (bounded &&
        (queue_.size() >= params_.queue_messages || queued_bytes_ + item.data.size() > params_.queue_bytes)) {
      ++dropped_queue_full_;
      return;
    }
    queued_bytes_ += item.data.size();
    queue_.push_back(std::move(item));
  }
  // No wake-up: the network thread drains every drain_period_s (ScheduleDrain).
}

ServerStats Server::Impl::Stats() const {
  ServerStats s;
  s.clients = clients_;
  s.clients_peak = clients_peak_;
  s.connections = connections_;
  s.refused_handshakes = refused_handshakes_;
  s.messages_sent = messages_sent_;
  s.bytes_sent = bytes_sent_;
  s.messages_unsubscribed = messages_unsubscribed_;
  s.dropped_queue_full = dropped_queue_full_;
  s.dropped_slow_client = dropped_slow_client_;
  s.client_errors = client_errors_;
  s.internal_errors = internal_errors_;
  s.write_wall_time_s = static_cast<double>(write_ns_.load()) * 1e-9;
  return s;
}

// ---- network thread

void Server::Impl::OnChannel(const mcap::Channel& channel) {
  const auto old = channels_.find(channel.id);
  if (old != channels_.end()) {
    const mcap::Channel& c = old->second;
    if (c.schema_id == channel.schema_id && c.topic == channel.topic &&
        c.message_encoding == channel.message_encoding && c.metadata == channel.metadata)
      return;   // the same channel again (a sink attached late is told it once more)
    OnRemoveChannel(channel.id);   // ids may be reused only for identical channels (the specification)
  }
  const auto schema = schemas_.find(channel.schema_id);
  const mcap::Schema* s = schema == schemas_.end() ? nullptr : &schema->second;
  if (s && !protocol::IsTextSchemaEncoding(s->encoding)) {
    ++internal_errors_;   // a binary schema would need base64, which this server does not write
    return;
  }
  channels_[channel.id] = channel;
  const std::string advertise = protocol::AdvertiseMessage({protocol::ChannelEntry(channel, s)});
  for (const auto& [hdl, session] : sessions_) SendText(hdl, advertise);
}

void Server::Impl::OnRemoveChannel(std::uint16_t channel_id) {
  latched_.erase(channel_id);
  if (!channels_.erase(channel_id)) return;
  const std::string unadvertise = protocol::UnadvertiseMessage({channel_id});
  for (auto& [hdl, session] : sessions_) {
    const auto sub = session.subscription_of.find(channel_id);
    if (sub != session.subscription_of.end()) EndSubscription(session, sub->second);
    SendText(hdl, unadvertise);
  }
}

std::string Server::Impl::AdvertiseAll() const {
  std::vector<nlohmann::json> entries;
  for (const auto& [id, channel] : channels_) {
    const auto schema = schemas_.find(channel.schema_id);
    entries.push_back(protocol::ChannelEntry(channel, schema == schemas_.end() ? nullptr : &schema->second));
  }
  return protocol::AdvertiseMessage(entries);
}

void Server::Impl::ScheduleDrain() {
  drain_timer_->expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(params_.drain_period_s)));
  drain_timer_->async_wait([this](const std::error_code& ec) {
    if (ec || stopped_) return;   // cancelled: Shutdown drains once more itself
    try {
      Drain();
    } catch (...) {
      ++internal_errors_;
    }
    ScheduleDrain();
  });
}

void Server::Impl::Drain() {
  std::deque<Queued> batch;
  {
    std::lock_guard<std::mutex> lock(queue_mu_);
    batch.swap(queue_);
    queued_bytes_ = 0;
  }
  std::uint64_t newest_ns = 0;
  bool any_message = false;
  for (Queued& item : batch) {
    if (item.kind == Queued::Kind::kMessage) {
      any_message = true;
      newest_ns = std::max(newest_ns, item.log_time_ns);
    }
    Apply(item);
  }
  if (any_message && params_.send_time && (!time_sent_ || newest_ns > last_time_ns_)) SendTime(newest_ns);
}

void Server::Impl::Apply(Queued& item) {
  switch (item.kind) {
    case Queued::Kind::kSchema: schemas_[item.schema->id] = *item.schema; return;
    case Queued::Kind::kChannel: OnChannel(*item.channel); return;
    case Queued::Kind::kRemoveChannel: OnRemoveChannel(item.channel_id); return;
    case Queued::Kind::kMessage: break;
  }
  if (item.deliver) SendToSubscribers(item);
  if (item.latch == Latch::kDrop) latched_.erase(item.channel_id);
  if (item.latch == Latch::kKeep && channels_.count(item.channel_id))
    latched_[item.channel_id].push_back(std::move(item));
}

void Server::Impl::SendToSubscribers(const Queued& message) {
  if (!channels_.count(message.channel_id)) return;   // unadvertised since
  std::string frame;   // built for the first subscriber, its id patched for the others
  for (const auto& [hdl, session] : sessions_) {
    const auto sub = session.subscription_of.find(message.channel_id);
    if (sub == session.subscription_of.end()) continue;
    std::error_code ec;
    auto con = ws_.get_con_from_hdl(hdl, ec);
    if (ec) continue;
    if (con->get_buffered_amount() > params_.max_send_buffer_bytes) {
      ++dropped_slow_client_;
      continue;
    }
    if (frame.empty()) frame = protocol::MessageDataFrame(sub->second, message.log_time_ns, message.data);
    else protocol::WriteSubscriptionId(frame, sub->second);
    ec = con->send(frame.data(), frame.size(), websocketpp::frame::opcode::binary);
    if (ec) continue;
    ++messages_sent_;
    bytes_sent_ += frame.size();
  }
}

void Server::Impl::SendLatched(Hdl hdl, std::uint16_t channel_id, std::uint32_t subscription_id) {
  const auto it = latched_.find(channel_id);
  if (it == latched_.end()) return;
  for (const Queued& message : it->second) {
    const std::string frame = protocol::MessageDataFrame(subscription_id, message.log_time_ns, message.data);
    std::error_code ec;
    ws_.send(hdl, frame, websocketpp::frame::opcode::binary, ec);
    if (ec) return;
    ++messages_sent_;
    bytes_sent_ += frame.size();
  }
}

void Server::Impl::SendTime(std::uint64_t t_ns) {
  const std::string frame = protocol::TimeFrame(t_ns);
  for (const auto& [hdl, session] : sessions_) {
    std::error_code ec;
    ws_.send(hdl, frame, websocketpp::frame::opcode::binary, ec);
  }
  last_time_ns_ = t_ns;
  time_sent_ = true;
}

}  // namespace waco::live
