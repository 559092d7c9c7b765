#include "waco/replay/replay_robot.hpp"

#include <cmath>

#include "waco/mcap/sink.hpp"
#include <stdexcept>
#include <string>
#include <utility>

namespace waco::replay {

void ReplayRobot::Push(RecordedRead read) {
  if (read.t_ns < last_pushed_ns_)
    throw std::invalid_argument("replay: a read at " + std::to_string(read.t_ns) + " ns after one at " +
                                std::to_string(last_pushed_ns_) + " ns (the log's reads are out of order)");
  last_pushed_ns_ = read.t_ns;
  reads_.push_back(std::move(read));
}

hal::Status ReplayRobot::Configure() {
  state_ = hal::LifecycleState::kInactive;
  return hal::Status::kOk;
}

hal::Status ReplayRobot::Activate() {
  if (state_ == hal::LifecycleState::kUnconfigured) return hal::Status::kNotConfigured;
  state_ = hal::LifecycleState::kActive;
  return hal::Status::kOk;
}

hal::Status ReplayRobot::Deactivate() {
  if (state_ == hal::LifecycleState::kActive) state_ = hal::LifecycleState::kInactive;
  return hal::Status::kOk;
}

void ReplayRobot::AdvanceTo(double t_s) noexcept {
  if (t_s > now_s_) now_s_ = t_s;   // NaN is not > anything: ignored
}

namespace {
template <class T>
void Append(std::vector<T>& to, std::vector<T>& from) {
  for (auto& x : from) to.push_back(std::move(x));
}
}  // namespace

hal::Status ReplayRobot::Read(hal::Readings& out) noexcept {
  out.Clear();
  out.t_s = now_s_;
  if (state_ != hal::LifecycleState::kActive) {
    out.devices = devices_;
    return state_ == hal::LifecycleState::kUnconfigured ? hal::Status::kNotConfigured : hal::Status::kNotActive;
  }
  try {
    const std::uint64_t now_ns = mcap::ToNanoseconds(now_s_);   // the recorder's rounding of read times
    while (!reads_.empty() && reads_.front().t_ns <= now_ns) {
      hal::Readings& r = reads_.front().readings;
      Append(out.imu, r.imu);
      Append(out.wheel_encoders, r.wheel_encoders);
      Append(out.lidar_scans, r.lidar_scans);
      Append(out.laser_distances, r.laser_distances);
      if (r.arm) out.arm = std::move(r.arm);
      devices_ = r.devices;
      reads_.pop_front();
      ++delivered_;
    }
  } catch (const std::exception& e) {
    last_error_ = std::string("replay: ") + e.what();
    return hal::Status::kDeviceError;
  }
  out.devices = devices_;
  return hal::Status::kOk;
}

hal::Status ReplayRobot::Write(const hal::Commands& commands) noexcept {
  hal::Status status = hal::Status::kOk;
  if (state_ != hal::LifecycleState::kActive) {
    status = hal::Status::kNotActive;
  } else if (std::string why = hal::ValidateCommand(commands, info_); !why.empty()) {
    last_error_ = std::move(why);
    status = hal::Status::kInvalidCommand;
  }
  try {
    written_.push_back({now_s_, commands, status});
  } catch (...) {
    last_error_ = "replay: out of memory keeping the commands";
    return hal::Status::kDeviceError;
  }
  return status;
}

hal::Status ReplayRobot::TriggerLaserDistance(std::uint32_t& id) noexcept {
  if (state_ != hal::LifecycleState::kActive) return hal::Status::kNotActive;
  if (trigger_ids_.empty()) {
    id = ++last_trigger_id_;  // past the recording: ids keep growing, no reading
                              // will carry them
    return hal::Status::kOk;
  }
  id = last_trigger_id_ = trigger_ids_.front();
  trigger_ids_.pop_front();
  return hal::Status::kOk;
}

}  // namespace waco::replay
