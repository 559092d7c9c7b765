#include "waco/drivers/vlp16/vlp16_driver.hpp"

#include <stdexcept>
#include <utility>

#include "waco/common/config.hpp"
#include "waco/drivers/health_text.hpp"

namespace waco::drivers::vlp16 {

namespace {

// Room for the largest datagram we read (1206) and more: a longer one still
// reports its full size (MSG_TRUNC) and is refused as malformed.
constexpr std::size_t kReceiveCapacity = 2048;
constexpr int kMaxPort = 65535;

void ValidateEndpoint(const common::Endpoint& e, const std::string& field) {
  if (e.port < 0 || e.port > kMaxPort)
    throw std::invalid_argument(field + ".port = " + std::to_string(e.port) + ": must be in [0, 65535]");
  (void)common::Endpoint::Parse(e.ToString(), field);   // throws naming the field when the host is not IPv4
}

}  // namespace

void Vlp16Driver::Params::Validate() const {
  ValidateEndpoint(data, "data");
  if (position) {
    ValidateEndpoint(*position, "position");
    if (position->port != 0 && position->port == data.port)
      throw std::invalid_argument("position.port = " + std::to_string(position->port) +
                                  ": must differ from data.port");
  }
  if (!source_host.empty()) (void)common::Endpoint::Parse(source_host + ":0", "source_host");
  common::RequirePositive(stale_after_s, "stale_after_s");
  common::RequireInRange(poll_timeout_s, 1e-3, 0.1, "poll_timeout_s");
  if (max_queued_scans < 1) throw std::invalid_argument("max_queued_scans = 0: must be at least 1");
  assembler.Validate();
}

Vlp16Driver::Vlp16Driver(const Params& params, const RobotClock& clock)
    : params_(params), clock_(clock), assembler_(params.assembler) {
  params_.Validate();
}

Vlp16Driver::~Vlp16Driver() { Stop(); }

void Vlp16Driver::Start() {
  if (running_.load()) throw std::logic_error("Vlp16Driver::Start: already running");
  if (!clock_.started()) throw std::logic_error("Vlp16Driver::Start: the robot clock has not been started");
  try {
    data_socket_ = common::UdpSocket::Bind(params_.data);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("VLP-16 data packets: ") + e.what());
  }
  if (params_.position) {
    try {
      position_socket_ = common::UdpSocket::Bind(*params_.position);
    } catch (const std::exception& e) {
      data_socket_ = common::UdpSocket();
      throw std::runtime_error(std::string("VLP-16 position packets: ") + e.what());
    }
  }
  data_port_.store(data_socket_.port());
  position_port_.store(position_socket_.valid() ? position_socket_.port() : 0);
  assembler_ = ScanAssembler(params_.assembler);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_.clear();
    last_reject_.clear();
    assembler_counters_ = {};
  }
  t_last_valid_s_.store(-1.0);
  t_started_s_.store(clock_.Now());
  stop_.store(false);
  running_.store(true);
  thread_ = std::thread([this] { Run(); });
}

void Vlp16Driver::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  data_socket_ = common::UdpSocket();
  position_socket_ = common::UdpSocket();
  data_port_.store(0);
  position_port_.store(0);
  running_.store(false);
}

void Vlp16Driver::Run() {
  std::vector<std::uint8_t> buf(kReceiveCapacity);
  std::vector<hal::LidarScan> completed;
  try {
    while (!stop_.load()) {
      if (!ReceiveData(buf, completed)) return;
      if (position_socket_.valid() && !ReceivePositions(buf)) return;
    }
  } catch (const std::exception& e) {
    Fail(std::string("VLP-16 I/O thread: ") + e.what());
  } catch (...) {
    Fail("VLP-16 I/O thread: unknown exception");
  }
}

bool Vlp16Driver::ReceiveData(std::vector<std::uint8_t>& buf, std::vector<hal::LidarScan>& completed) {
  common::Endpoint from;
  const long n = data_socket_.Receive(buf.data(), buf.size(), params_.poll_timeout_s, &from);
  if (n == 0) return true;
  if (n < 0) {
    Fail("VLP-16 data packets on UDP " + params_.data.ToString() + ": " + data_socket_.error());
    return false;
  }
  const double t_arrival_s = clock_.Now();
  counters_.bytes.fetch_add(static_cast<std::uint64_t>(n));
  if (!FromAcceptedSender(from)) {
    counters_.dropped.store(++own_dropped_ + assembler_.counters().out_of_order);
    return true;
  }
  DataPacket packet;
  const std::size_t size = static_cast<std::size_t>(n);
  const DecodeStatus status =
      size > buf.size() ? DecodeStatus::kWrongSize : DecodeDataPacket(buf.data(), size, &packet);
  if (status != DecodeStatus::kOk) {
    Refuse(status, n);
    return true;
  }
  t_last_valid_s_.store(t_arrival_s);
  assembler_.Feed(packet, t_arrival_s, completed);
  Publish(completed);
  counters_.frames.fetch_add(1);   // after Publish: a frame counted is a frame assembled
  return true;
}

void Vlp16Driver::Publish(std::vector<hal::LidarScan>& completed) {
  const ScanAssembler::Counters& a = assembler_.counters();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& scan : completed) {
      if (queue_.size() >= params_.max_queued_scans) {
        queue_.pop_front();
        ++own_dropped_;
      }
      queue_.push_back(std::move(scan));
    }
    assembler_counters_ = a;
    last_reject_.clear();
  }
  completed.clear();
  counters_.gaps.store(a.missing_packets);
  counters_.dropped.store(own_dropped_ + a.out_of_order);
}

void Vlp16Driver::Refuse(DecodeStatus status, long size) {
  if (IsMalformed(status)) {
    counters_.malformed.fetch_add(1);
  } else {
    counters_.dropped.store(++own_dropped_ + assembler_.counters().out_of_order);
  }
  std::string why = ToString(status);
  if (status == DecodeStatus::kWrongSize)
    why = "a datagram of " + std::to_string(size) + " bytes (not " + std::to_string(kDataPacketBytes) + ")";
  std::lock_guard<std::mutex> lock(mutex_);
  last_reject_ = std::move(why);
}

bool Vlp16Driver::ReceivePositions(std::vector<std::uint8_t>& buf) {
  for (;;) {   // what is waiting, without waiting
    common::Endpoint from;
    const long n = position_socket_.Receive(buf.data(), buf.size(), 0.0, &from);
    if (n == 0) return true;
    if (n < 0) {
      Fail("VLP-16 position packets on UDP " + params_.position->ToString() + ": " + position_socket_.error());
      return false;
    }
    const double t_arrival_s = clock_.Now();
    position_counters_.bytes.fetch_add(static_cast<std::uint64_t>(n));
    if (!FromAcceptedSender(from)) {
      position_counters_.dropped.fetch_add(1);
      continue;
    }
    PositionReading reading;
    reading.t_arrival_s = t_arrival_s;
    const std::size_t size = static_cast<std::size_t>(n);
    const DecodeStatus status =
        size > buf.size() ? DecodeStatus::kWrongSize : DecodePositionPacket(buf.data(), size, &reading.packet);
    if (status != DecodeStatus::kOk) {
      position_counters_.malformed.fetch_add(1);
      continue;
    }
    position_counters_.frames.fetch_add(1);
    std::lock_guard<std::mutex> lock(mutex_);
    last_position_ = std::move(reading);
  }
}

bool Vlp16Driver::FromAcceptedSender(const common::Endpoint& from) const {
  if (params_.source_host.empty()) return true;
  const std::string want = params_.source_host == "localhost" ? "127.0.0.1" : params_.source_host;
  return from.host == want;
}

void Vlp16Driver::Fail(const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (fault_.empty()) fault_ = what;
}

hal::DeviceStatus Vlp16Driver::Health(double now_s) const {
  std::string fault, reject;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fault = fault_;
    reject = last_reject_;
  }
  if (!fault.empty()) return {hal::DeviceHealth::kFault, fault};
  if (!running_.load()) return {hal::DeviceHealth::kFault, "VLP-16 driver not running (not started, or stopped)"};
  const double last_s = t_last_valid_s_.load();
  const double since_s = now_s - (last_s >= 0 ? last_s : t_started_s_.load());
  if (since_s <= params_.stale_after_s) return {hal::DeviceHealth::kOk, ""};
  const int port = data_port_.load();
  const std::string endpoint = params_.data.host + ":" + std::to_string(port != 0 ? port : params_.data.port);
  std::string detail = "no valid VLP-16 data packet on UDP " + endpoint + " for " + FormatSeconds(since_s) +
                       (last_s >= 0 ? "" : " (none since Start)");
  if (!reject.empty()) detail += "; last datagram refused: " + reject;
  return {hal::DeviceHealth::kStale, detail};
}

LinkCountersSnapshot Vlp16Driver::Counters() const { return Snapshot(counters_); }
LinkCountersSnapshot Vlp16Driver::PositionCounters() const { return Snapshot(position_counters_); }

ScanAssembler::Counters Vlp16Driver::AssemblerCounters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return assembler_counters_;
}

void Vlp16Driver::Drain(std::vector<hal::LidarScan>& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& scan : queue_) out.push_back(std::move(scan));
  queue_.clear();
}

std::optional<PositionReading> Vlp16Driver::LastPosition() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_position_;
}

}  // namespace waco::drivers::vlp16
