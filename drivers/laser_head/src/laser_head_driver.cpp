#include "waco/drivers/laser_head/laser_head_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "waco/drivers/health_text.hpp"

namespace waco::drivers::laser_head {

namespace {

constexpr double kReadSliceS = 0.05;   // longest single read or idle wait: Stop is noticed within this
constexpr std::size_t kReadChunk = 256;
constexpr int kNumSensors = hal::kNumLaserSensors;

std::string SensorName(int i) { return "lds_" + std::to_string(i); }

}  // namespace

void LaserHeadDriver::Params::Validate() const {
  if (device_path.empty()) throw std::invalid_argument("laser head driver: device_path is empty");
  if (baud <= 0) throw std::invalid_argument("laser head driver: baud = " + std::to_string(baud) + ": must be > 0");
  if (!(answer_timeout_s > 0 && answer_timeout_s <= 10))
    throw std::invalid_argument("laser head driver: answer_timeout_s = " + std::to_string(answer_timeout_s) +
                                ": must be in (0, 10]");
  if (max_queued_triggers == 0) throw std::invalid_argument("laser head driver: max_queued_triggers = 0: must be > 0");
}

LaserHeadDriver::LaserHeadDriver(const Params& params, const RobotClock& clock)
    : params_(params), clock_(clock), link_(clock, counters_, LineSplitter(), kReadChunk) {
  params_.Validate();
}

LaserHeadDriver::~LaserHeadDriver() { Stop(); }

void LaserHeadDriver::Start() {
  if (io_.running()) return;
  link_.Open(params_.device_path, params_.baud);   // throws naming the path; drops a previous session's answers
  std::lock_guard<std::mutex> lock(mu_);   // Health sees the new session and the cleared link failure at once
  stale_.clear();
  fault_.clear();
  started_ = true;
  io_.Start([this] {
    Loop();
    return link_.error();
  });
}

void LaserHeadDriver::Stop() {
  if (!io_.running()) return;
  io_.Stop(mu_, cv_);
  link_.Close();
  std::lock_guard<std::mutex> lock(mu_);
  queue_.clear();
  started_ = false;
}

void LaserHeadDriver::Trigger(std::uint32_t trigger_id) {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.push_back(trigger_id);
  if (queue_.size() > params_.max_queued_triggers) {
    queue_.pop_front();
    ++counters_.dropped;
  }
  cv_.notify_all();
}

void LaserHeadDriver::Drain(std::vector<hal::LaserDistanceReading>& out) {
  std::lock_guard<std::mutex> lock(mu_);
  out.insert(out.end(), readings_.begin(), readings_.end());
  readings_.clear();
}

LinkCountersSnapshot LaserHeadDriver::Counters() const { return Snapshot(counters_); }

hal::DeviceStatus LaserHeadDriver::Health(double /*now_s*/) const {
  using H = hal::DeviceHealth;
  std::lock_guard<std::mutex> lock(mu_);
  if (!started_) return {H::kFault, params_.device_path + ": not started"};
  const std::string link_error = io_.failure();
  if (!link_error.empty()) return {H::kFault, "link lost: " + link_error};
  if (!fault_.empty()) return {H::kFault, fault_};
  if (!stale_.empty()) return {H::kStale, stale_};
  return {H::kOk, ""};
}

// Reads what the line holds now and drops it: no trigger is in flight, so any
// answer is late (a `gN?` to our stop / clear is expected and only counted).
bool LaserHeadDriver::DiscardLines() {
  if (!link_.ReadSome(0.0)) return false;
  for (auto& lines = link_.lines(); !lines.empty(); lines.pop_front()) {
    const Answer a = ParseAnswer(lines.front().text);
    if (a.kind == Answer::Kind::kMalformed) {
      ++counters_.malformed;
      continue;
    }
    ++counters_.frames;
    if (a.kind != Answer::Kind::kStopped) ++counters_.dropped;
  }
  return true;
}

void LaserHeadDriver::TakeAnswers(InFlight& f) {
  for (auto& lines = link_.lines(); !lines.empty(); lines.pop_front()) {
    const LineLink::Line& line = lines.front();
    const Answer a = ParseAnswer(line.text);
    if (a.kind == Answer::Kind::kMalformed) {
      ++counters_.malformed;
      continue;
    }
    ++counters_.frames;
    if (a.kind == Answer::Kind::kStopped) continue;   // to an earlier stop / clear
    const int i = a.device_id;
    if (i >= kNumSensors || f.answered[i]) {
      ++counters_.dropped;
      continue;
    }
    f.answered[i] = true;
    ++f.count;
    f.reading.t_arrival_s = line.t_arrival_s;
    if (a.kind == Answer::Kind::kDistance)
      f.reading.range_m[i] = a.distance_m;
    else
      f.error_code[i] = a.error_code;   // range stays nullopt
  }
}

bool LaserHeadDriver::Serve(std::uint32_t trigger_id) {
  if (!DiscardLines()) return false;
  InFlight f;
  f.reading.trigger_id = trigger_id;
  std::string requests;
  for (int i = 0; i < kNumSensors; ++i) requests += FormatMeasure(i);
  f.reading.t_s = clock_.Now();
  if (!link_.Write(requests)) return false;
  counters_.sent += kNumSensors;
  const double deadline_s = f.reading.t_s + params_.answer_timeout_s;
  while (true) {
    TakeAnswers(f);
    if (f.count == kNumSensors) break;
    if (io_.stop_requested()) return true;   // abandoned
    const double left_s = deadline_s - clock_.Now();
    if (left_s <= 0) {
      f.reading.t_arrival_s = clock_.Now();
      if (!ClearSilent(f)) return false;
      break;
    }
    if (!link_.ReadSome(std::min(left_s, kReadSliceS))) return false;
  }
  Publish(f);
  return true;
}

bool LaserHeadDriver::ClearSilent(const InFlight& f) {
  std::string requests;
  for (int i = 0; i < kNumSensors; ++i)
    if (!f.answered[i]) requests += FormatStop(i);
  if (!link_.Write(requests)) return false;
  counters_.sent += static_cast<std::uint64_t>(kNumSensors - f.count);
  return true;
}

void LaserHeadDriver::Publish(const InFlight& f) {
  const std::string trigger = "trigger " + std::to_string(f.reading.trigger_id);
  std::string silent, errors;
  for (int i = 0; i < kNumSensors; ++i) {
    if (!f.answered[i]) silent += (silent.empty() ? "" : ", ") + SensorName(i);
    const int code = f.error_code[i];
    if (code != 0 && !IsMeasurementOutcome(code)) {
      char buf[16];
      std::snprintf(buf, sizeof(buf), " (E%03d)", code);
      errors += (errors.empty() ? "" : ", ") + SensorName(i) + ": " + ErrorName(code) + buf;
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  readings_.push_back(f.reading);
  if (!silent.empty()) {
    stale_ = "no answer from " + silent + " to " + trigger + " within " + FormatSeconds(params_.answer_timeout_s);
  } else {
    stale_.clear();
    fault_ = errors.empty() ? "" : errors + " at " + trigger;
  }
}

void LaserHeadDriver::Loop() {
  while (!io_.stop_requested()) {
    bool have = false;
    std::uint32_t id = 0;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait_for(lock, std::chrono::duration<double>(kReadSliceS),
                   [&] { return io_.stop_requested() || !queue_.empty(); });
      if (io_.stop_requested()) return;
      if (!queue_.empty()) {
        have = true;
        id = queue_.front();
        queue_.pop_front();
      }
    }
    // Idle, the line is still read: late answers are dropped and a lost link is seen.
    if (!(have ? Serve(id) : DiscardLines())) return;
  }
}

}  // namespace waco::drivers::laser_head
