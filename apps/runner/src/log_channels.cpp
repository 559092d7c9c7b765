#include "log_channels.hpp"

#include "waco/foxglove/json_schema.hpp"

namespace waco::runner {

std::uint16_t LogChannels::Add(const std::string& topic, const std::string& schema_name,
                               const std::function<std::string()>& schema_text) {
  if (!bus_) return 0;
  auto it = schemas_.find(schema_name);
  if (it == schemas_.end()) {
    // A schema registered by another recorder of the run is reused too.
    std::uint16_t id = 0;
    for (const mcap::Schema& s : bus_->schemas())
      if (s.name == schema_name) id = s.id;
    if (id == 0) id = bus_->AddSchema(schema_name, foxglove::kSchemaEncoding, schema_text());
    it = schemas_.emplace(schema_name, id).first;
  }
  return bus_->AddChannel(it->second, topic, foxglove::kMessageEncoding);
}

void LogChannels::Write(std::uint16_t channel, double t_s, std::string_view data) {
  if (!bus_ || channel == 0) return;
  const std::uint64_t t_ns = mcap::ToNanoseconds(t_s);
  try {
    bus_->Write(channel, t_ns, t_ns, data);
  } catch (const std::exception& e) {
    Failed(e);
  }
}

void LogChannels::Post(std::uint16_t channel, double t_s, mcap::Bus::Encoder encoder, std::size_t held_bytes) {
  if (!bus_ || channel == 0) return;
  try {
    const std::uint64_t t_ns = mcap::ToNanoseconds(t_s);
    bus_->Post(channel, t_ns, t_ns, std::move(encoder), held_bytes);
  } catch (const std::exception& e) {
    Failed(e);
  }
}

nlohmann::json LogChannels::Summary() const {
  nlohmann::json j = {{"wall_time_s", wall_s_}, {"errors", errors_}};
  if (errors_ > 0) j["first_error"] = first_error_;
  return j;
}

}  // namespace waco::runner
