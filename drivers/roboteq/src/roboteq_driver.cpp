#include "waco/drivers/roboteq/roboteq_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "waco/drivers/health_text.hpp"

namespace waco::drivers::roboteq {

namespace {

constexpr double kReadSliceS = 0.05;        // longest single read: Stop is noticed within this
constexpr std::size_t kReadChunk = 512;

void Require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (ok) return;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", value);
  throw std::invalid_argument("roboteq driver: " + field + " = " + buf + ": " + rule);
}

std::string WithoutLineEnd(std::string s) {
  if (!s.empty() && s.back() == kLineEnd) s.pop_back();
  return s;
}

// Next time a periodic request is due: on its grid, unless that fell behind.
double NextDue(double due_s, double period_s, double now_s) {
  due_s += period_s;
  return due_s <= now_s ? now_s + period_s : due_s;
}

// What the answer means for the request in flight.
enum class Fit { kSkip, kMalformed, kUnexpected, kMatch };

Fit Classify(const Answer& a, bool expect_ack, bool expect_encoders) {
  using K = Answer::Kind;
  switch (a.kind) {
    case K::kEcho: return Fit::kSkip;
    case K::kMalformed: return Fit::kMalformed;
    case K::kNack: return Fit::kMatch;   // a refusal answers any request
    case K::kAck: return expect_ack ? Fit::kMatch : Fit::kUnexpected;
    case K::kEncoders: return expect_encoders && a.count == kNumEncoderInputs ? Fit::kMatch : Fit::kUnexpected;
    case K::kFaults: return !expect_ack && !expect_encoders ? Fit::kMatch : Fit::kUnexpected;
    case K::kSpeeds:
    case K::kFirmware: return Fit::kUnexpected;
  }
  return Fit::kMalformed;
}

}  // namespace

void RoboteqDriver::Params::Validate() const {
  if (device_path.empty()) throw std::invalid_argument("roboteq driver: device_path is empty");
  Require(baud > 0, "baud", baud, "must be > 0");
  Require(max_wheel_speed_radps > 0 && std::isfinite(max_wheel_speed_radps), "max_wheel_speed_radps",
          max_wheel_speed_radps, "must be finite and > 0");
  Require(encoder_rate_hz > 0 && encoder_rate_hz <= 1000, "encoder_rate_hz", encoder_rate_hz, "must be in (0, 1000]");
  Require(fault_poll_hz > 0 && fault_poll_hz <= 1000, "fault_poll_hz", fault_poll_hz, "must be in (0, 1000]");
  Require(watchdog_s >= 0 && watchdog_s <= kMaxWatchdogS, "watchdog_s", watchdog_s, "must be in [0, 65]");
  Require(answer_timeout_s > 0 && answer_timeout_s <= 10, "answer_timeout_s", answer_timeout_s, "must be in (0, 10]");
  Require(handshake_timeout_s > 0 && handshake_timeout_s <= 10, "handshake_timeout_s", handshake_timeout_s,
          "must be in (0, 10]");
  Require(stale_after_s > 0 && std::isfinite(stale_after_s), "stale_after_s", stale_after_s, "must be finite and > 0");
}

RoboteqDriver::RoboteqDriver(const Params& params, const RobotClock& clock)
    : params_(params), clock_(clock), link_(clock, counters_, LineSplitter(), kReadChunk) {
  params_.Validate();
}

RoboteqDriver::~RoboteqDriver() { Stop(); }

void RoboteqDriver::Start() {
  if (io_.running()) return;
  link_.Open(params_.device_path, params_.baud);   // throws naming the path; drops a previous session's answers
  try {
    Handshake(FormatEchoOff());
    Handshake(FormatWatchdog(params_.watchdog_s));
  } catch (...) {
    link_.Close();
    throw;
  }
  std::lock_guard<std::mutex> lock(mu_);   // Health sees the new session and the cleared link failure at once
  start_s_ = clock_.Now();
  last_sample_s_ = -1.0;
  fault_flags_ = 0;
  refused_.clear();
  started_ = true;
  io_.Start([this] {
    Loop();
    return link_.error();
  });
}

void RoboteqDriver::Handshake(const std::string& request) {
  Reply reply;
  const std::string what = "'" + WithoutLineEnd(request) + "'";
  if (!Transact(request, Expect::kAck, params_.handshake_timeout_s, reply))
    throw std::runtime_error(params_.device_path + ": link lost while sending " + what + ": " + link_.error());
  if (!reply.answered)
    throw std::runtime_error(params_.device_path + ": the motor controller did not answer " + what + " within " +
                             FormatSeconds(params_.handshake_timeout_s));
  if (reply.answer.kind == Answer::Kind::kNack)
    throw std::runtime_error(params_.device_path + ": the motor controller refused " + what + " ('-')");
}

void RoboteqDriver::Stop() {
  if (!io_.running()) return;
  io_.Stop(mu_, cv_);
  link_.Close();
  std::lock_guard<std::mutex> lock(mu_);
  started_ = false;
}

// Consumes received lines until one answers the request in flight (true).
bool RoboteqDriver::TakeLine(Expect expect, Reply& reply) {
  auto& lines = link_.lines();
  while (!lines.empty()) {
    LineLink::Line line = std::move(lines.front());
    lines.pop_front();
    Answer a = ParseAnswer(line.text);
    switch (Classify(a, expect == Expect::kAck, expect == Expect::kEncoders)) {
      case Fit::kSkip: break;
      case Fit::kMalformed: ++counters_.malformed; break;
      case Fit::kUnexpected:
        ++counters_.frames;
        ++counters_.dropped;
        break;
      case Fit::kMatch:
        ++counters_.frames;
        reply.answered = true;
        reply.answer = std::move(a);
        reply.t_arrival_s = line.t_arrival_s;
        return true;
    }
  }
  return false;
}

void RoboteqDriver::DiscardLines() {
  for (auto& lines = link_.lines(); !lines.empty(); lines.pop_front()) {
    const Answer a = ParseAnswer(lines.front().text);
    if (a.kind == Answer::Kind::kEcho) continue;
    if (a.kind == Answer::Kind::kMalformed) {
      ++counters_.malformed;
    } else {
      ++counters_.frames;
      ++counters_.dropped;
    }
  }
}

bool RoboteqDriver::Transact(const std::string& request, Expect expect, double timeout_s, Reply& reply) {
  // Whatever arrived before this request is sent answers an earlier one (late).
  if (!link_.ReadSome(0.0)) return false;
  DiscardLines();
  reply = Reply{};
  reply.t_write_s = clock_.Now();
  if (!link_.Write(request)) return false;
  ++counters_.sent;
  const double deadline_s = reply.t_write_s + timeout_s;
  while (!TakeLine(expect, reply)) {
    const double left_s = deadline_s - clock_.Now();
    if (left_s <= 0) {
      ++timeouts_;
      return true;
    }
    if (!link_.ReadSome(std::min(left_s, kReadSliceS))) return false;
  }
  return true;
}

bool RoboteqDriver::SendMotorCommand(const std::array<int, 2>& values) {
  const int channels[2] = {kLeftChannel, kRightChannel};
  std::string refused;
  bool accepted = false;
  for (int i = 0; i < 2; ++i) {
    const std::string request = FormatMotorCommand(channels[i], values[i]);
    Reply reply;
    if (!Transact(request, Expect::kAck, params_.answer_timeout_s, reply)) return false;
    if (!reply.answered) continue;
    if (reply.answer.kind == Answer::Kind::kNack) {
      ++counters_.dropped;
      refused = "'" + WithoutLineEnd(request) + "'";
    } else {
      accepted = true;
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  if (!refused.empty())
    refused_ = refused;
  else if (accepted)
    refused_.clear();
  return true;
}

bool RoboteqDriver::PollEncoders() {
  Reply reply;
  if (!Transact(FormatEncoderQuery(), Expect::kEncoders, params_.answer_timeout_s, reply)) return false;
  if (!reply.answered) return true;
  if (reply.answer.kind != Answer::Kind::kEncoders) {
    ++counters_.dropped;   // '-' to ?C
    return true;
  }
  hal::WheelEncoderSample s;
  s.t_s = 0.5 * (reply.t_write_s + reply.t_arrival_s);
  s.t_arrival_s = reply.t_arrival_s;
  for (int i = 0; i < hal::kNumWheels; ++i) s.ticks[i] = reply.answer.values[i];
  std::lock_guard<std::mutex> lock(mu_);
  samples_.push_back(s);
  last_sample_s_ = s.t_arrival_s;
  if (samples_.size() > kMaxBufferedSamples) {
    const std::size_t excess = samples_.size() - kMaxBufferedSamples;
    samples_.erase(samples_.begin(), samples_.begin() + static_cast<long>(excess));
    counters_.dropped += excess;
  }
  return true;
}

bool RoboteqDriver::PollFaults() {
  Reply reply;
  if (!Transact(FormatFaultQuery(), Expect::kFaults, params_.answer_timeout_s, reply)) return false;
  if (!reply.answered) return true;
  if (reply.answer.kind != Answer::Kind::kFaults) {
    ++counters_.dropped;   // '-' to ?FF
    return true;
  }
  std::lock_guard<std::mutex> lock(mu_);
  fault_flags_ = reply.answer.fault_flags;
  return true;
}

void RoboteqDriver::Loop() {
  const double encoder_period_s = 1.0 / params_.encoder_rate_hz;
  const double fault_period_s = 1.0 / params_.fault_poll_hz;
  double next_encoder_s = clock_.Now(), next_fault_s = next_encoder_s;
  while (true) {
    std::optional<std::array<int, 2>> command;
    {
      std::unique_lock<std::mutex> lock(mu_);
      const double wait_s = std::min(next_encoder_s, next_fault_s) - clock_.Now();
      if (wait_s > 0 && !io_.stop_requested() && !pending_)
        cv_.wait_for(lock, std::chrono::duration<double>(wait_s), [&] { return io_.stop_requested() || pending_; });
      command = pending_;
      pending_.reset();
    }
    if (command && !SendMotorCommand(*command)) return;
    if (io_.stop_requested()) return;
    const double now_s = clock_.Now();
    if (now_s >= next_encoder_s) {
      next_encoder_s = NextDue(next_encoder_s, encoder_period_s, now_s);
      if (!PollEncoders()) return;
    }
    if (now_s >= next_fault_s) {
      next_fault_s = NextDue(next_fault_s, fault_period_s, now_s);
      if (!PollFaults()) return;
    }
  }
}

void RoboteqDriver::SetWheelCommand(const hal::WheelVelocityCommand& command) {
  const auto& w = command.velocity_radps;   // front_left, front_right, rear_left, rear_right
  const double left_radps = 0.5 * (w[0] + w[2]);
  const double right_radps = 0.5 * (w[1] + w[3]);
  const std::array<int, 2> values = {MotorCommandValue(left_radps, params_.max_wheel_speed_radps),
                                     MotorCommandValue(right_radps, params_.max_wheel_speed_radps)};
  std::lock_guard<std::mutex> lock(mu_);
  pending_ = values;
  cv_.notify_all();
}

void RoboteqDriver::Drain(std::vector<hal::WheelEncoderSample>& out) {
  std::lock_guard<std::mutex> lock(mu_);
  out.insert(out.end(), samples_.begin(), samples_.end());
  samples_.clear();
}

LinkCountersSnapshot RoboteqDriver::Counters() const { return Snapshot(counters_); }

hal::DeviceStatus RoboteqDriver::Health(double now_s) const {
  using H = hal::DeviceHealth;
  std::lock_guard<std::mutex> lock(mu_);
  if (!started_) return {H::kFault, params_.device_path + ": not started"};
  const std::string link_error = io_.failure();
  if (!link_error.empty()) return {H::kFault, "link lost: " + link_error};
  if (auto stale = StaleDetail("no encoder answer", now_s, start_s_, last_sample_s_, params_.stale_after_s))
    return {H::kStale, *stale};
  const std::string refused = refused_.empty() ? "" : "; the controller refused " + refused_;
  const std::string flags = "FF=" + std::to_string(fault_flags_) + ": " + FaultNames(fault_flags_);
  if (fault_flags_ & (1u << kEmergencyStop)) return {H::kEmergencyStop, flags + refused};
  if (fault_flags_) return {H::kFault, flags + refused};
  if (!refused_.empty()) return {H::kFault, "the controller refused " + refused_ + " ('-')"};
  return {H::kOk, ""};
}

}  // namespace waco::drivers::roboteq
