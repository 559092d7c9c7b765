#include "waco/drivers/arm_bridge/arm_bridge_driver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "waco/drivers/health_text.hpp"

namespace waco::drivers::arm_bridge {

namespace {

constexpr double kReadSliceS = 0.05;                  // longest single wait: Stop is noticed within this
constexpr std::size_t kReceiveCapacity = 2 * kFrameSize;   // a longer datagram still reports its size
constexpr double kUsPerS = 1e6;
// A sequence number that goes back with the arm's time going back this far is
// an arm restart, not a late datagram (a datagram is never that late).
constexpr std::uint64_t kRestartBackstepUs = 1000000;

void CheckEndpoint(const common::Endpoint& e, const std::string& field) {
  if (e.host.empty()) throw std::invalid_argument("arm bridge driver: " + field + ".host is empty");
  if (e.port < 0 || e.port > 65535)
    throw std::invalid_argument("arm bridge driver: " + field + ".port = " + std::to_string(e.port) +
                                ": must be in 0..65535");
  (void)common::Endpoint::Parse(e.ToString(), "arm bridge driver: " + field);   // an IPv4 address or localhost
}

std::string FlagNames(std::uint8_t flags, std::uint8_t mask) {
  static constexpr std::pair<std::uint8_t, const char*> kNames[] = {
      {kStateHolding, "holding"}, {kStateEmergencyStop, "emergency stop"}, {kStateJointLimit, "joint limit"},
      {kStateTorqueLimit, "torque limit"}, {kStateFault, "fault"}};
  std::string s;
  for (const auto& [bit, name] : kNames)
    if (flags & mask & bit) s += (s.empty() ? "" : ", ") + std::string(name);
  return s;
}

}  // namespace

void ArmBridgeDriver::Params::Validate() const {
  CheckEndpoint(state, "state");
  CheckEndpoint(command, "command");
  if (!(stale_after_s > 0 && std::isfinite(stale_after_s)))
    throw std::invalid_argument("arm bridge driver: stale_after_s = " + std::to_string(stale_after_s) +
                                ": must be finite and > 0");
  if (!(clock_window_s > 0 && std::isfinite(clock_window_s)))
    throw std::invalid_argument("arm bridge driver: clock_window_s = " + std::to_string(clock_window_s) +
                                ": must be finite and > 0");
}

ArmBridgeDriver::ArmBridgeDriver(const Params& params, const RobotClock& clock)
    : params_(params), clock_(clock), mapper_(ClockMapper::Params{0.0, params.clock_window_s}) {
  params_.Validate();
  command_endpoint_ = params_.command;
}

ArmBridgeDriver::~ArmBridgeDriver() { Stop(); }

void ArmBridgeDriver::Start() {
  if (io_.running()) return;
  common::Endpoint local = params_.state;
  if (local.port == 0 && state_port_ > 0) local.port = state_port_;   // a restart keeps the port it reported
  state_socket_ = common::UdpSocket::Bind(local);   // throws naming the endpoint
  {
    std::lock_guard<std::mutex> lock(send_mu_);
    if (!command_socket_.valid()) command_socket_ = common::UdpSocket::Unbound();
  }
  state_port_ = state_socket_.port();
  mapper_ = ClockMapper(ClockMapper::Params{0.0, params_.clock_window_s});
  have_sequence_ = false;
  std::lock_guard<std::mutex> lock(mu_);   // Health sees the new session and the cleared link failure at once
  latest_.reset();
  fresh_ = false;
  flags_ = 0;
  start_s_ = clock_.Now();
  last_arrival_s_ = -1.0;
  started_ = true;
  io_.Start([this] { return Loop(); });
}

void ArmBridgeDriver::Stop() {
  if (!io_.running()) return;
  io_.Stop();
  state_socket_ = common::UdpSocket();
  std::lock_guard<std::mutex> lock(mu_);
  started_ = false;
}

void ArmBridgeDriver::SetCommandEndpoint(const common::Endpoint& command) {
  CheckEndpoint(command, "command");
  std::lock_guard<std::mutex> lock(send_mu_);
  command_endpoint_ = command;
}

void ArmBridgeDriver::SetCommand(const hal::ArmCommand& command) {
  CommandFrame f;
  f.mode = command.mode == hal::ArmMode::kTorque ? kModeTorque : kModeJointPosition;
  f.flags = 0;
  f.position_rad = command.position_rad;
  f.velocity_radps = command.velocity_radps;
  f.torque_Nm = command.torque_Nm;
  std::string error;
  {
    std::lock_guard<std::mutex> lock(send_mu_);
    f.sequence = ++sequence_;
    f.time_us = static_cast<std::uint64_t>(std::llround(std::max(0.0, clock_.Now()) * kUsPerS));
    const auto bytes = EncodeCommand(f);
    if (command_endpoint_.port == 0)
      error = "no command endpoint (port 0)";
    else if (!command_socket_.valid())
      error = "not started";
    else if (!command_socket_.SendTo(command_endpoint_, bytes.data(), bytes.size()))
      error = command_socket_.error();
  }
  if (error.empty())
    ++counters_.sent;
  else
    ++counters_.dropped;
  std::lock_guard<std::mutex> lock(mu_);
  send_error_ = error;
}

// Receives state frames until Stop (returns "") or until the socket is gone
// (returns why).
std::string ArmBridgeDriver::Loop() {
  std::uint8_t buf[kReceiveCapacity];
  while (!io_.stop_requested()) {
    const long n = state_socket_.Receive(buf, sizeof(buf), kReadSliceS);
    if (n == 0) continue;
    if (n < 0) return state_socket_.error();
    const double t_arrival_s = clock_.Now();
    counters_.bytes += static_cast<std::uint64_t>(n);
    StateFrame frame;
    const DecodeStatus status = DecodeState(buf, static_cast<std::size_t>(n), frame);
    if (status == DecodeStatus::kCrc) {
      ++counters_.checksum_failures;
    } else if (status != DecodeStatus::kOk || frame.mode > kModeTorque) {
      ++counters_.malformed;
    } else {
      Take(frame, t_arrival_s);
    }
  }
  return "";
}

void ArmBridgeDriver::Take(const StateFrame& frame, double t_arrival_s) {
  if (have_sequence_) {
    const auto ahead = static_cast<std::int32_t>(frame.sequence - last_sequence_);   // modulo 2^32
    const bool restart = ahead <= 0 && frame.arm_time_us + kRestartBackstepUs < last_arm_time_us_;
    if (restart) {
      mapper_ = ClockMapper(ClockMapper::Params{0.0, params_.clock_window_s});
    } else if (ahead <= 0) {
      ++counters_.dropped;   // old or repeated
      return;
    } else if (ahead > 1) {
      counters_.gaps += static_cast<std::uint64_t>(ahead - 1);
    }
  }
  have_sequence_ = true;
  last_sequence_ = frame.sequence;
  last_arm_time_us_ = frame.arm_time_us;
  ++counters_.frames;
  hal::ArmJointState s;
  s.t_s = mapper_.ToRobot(static_cast<double>(frame.arm_time_us) / kUsPerS, t_arrival_s);
  s.t_arrival_s = t_arrival_s;
  s.position_rad = frame.position_rad;
  s.velocity_radps = frame.velocity_radps;
  s.torque_Nm = frame.torque_Nm;
  s.position_mode = frame.mode == kModeJointPosition;
  std::lock_guard<std::mutex> lock(mu_);
  latest_ = s;
  fresh_ = true;
  flags_ = frame.flags;
  last_arrival_s_ = t_arrival_s;
}

std::optional<hal::ArmJointState> ArmBridgeDriver::Latest() const {
  std::lock_guard<std::mutex> lock(mu_);
  return latest_;
}

void ArmBridgeDriver::Drain(std::optional<hal::ArmJointState>& out) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!fresh_) return;
  out = latest_;
  fresh_ = false;
}

LinkCountersSnapshot ArmBridgeDriver::Counters() const { return Snapshot(counters_); }

hal::DeviceStatus ArmBridgeDriver::Health(double now_s) const {
  using H = hal::DeviceHealth;
  std::lock_guard<std::mutex> lock(mu_);
  if (!started_) return {H::kFault, "arm bridge " + params_.state.ToString() + ": not started"};
  const std::string link_error = io_.failure();
  if (!link_error.empty()) return {H::kFault, "link lost: " + link_error};
  if (!send_error_.empty()) return {H::kFault, "command not sent: " + send_error_};
  if (auto stale = StaleDetail("no state frame", now_s, start_s_, last_arrival_s_, params_.stale_after_s))
    return {H::kStale, *stale};
  const std::uint8_t all = kStateHolding | kStateEmergencyStop | kStateJointLimit | kStateTorqueLimit | kStateFault;
  if (flags_ & kStateEmergencyStop) return {H::kEmergencyStop, FlagNames(flags_, all)};
  if (flags_ & (kStateJointLimit | kStateTorqueLimit | kStateFault)) return {H::kFault, FlagNames(flags_, all)};
  if (flags_ & kStateHolding) return {H::kHolding, "holding: no fresh command"};
  return {H::kOk, ""};
}

}  // namespace waco::drivers::arm_bridge
