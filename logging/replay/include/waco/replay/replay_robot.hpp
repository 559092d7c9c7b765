#pragma once
// A recorded robot behind hal_iface: plays back the readings a run's robot
// delivered, at the robot times they were delivered, so the stack above it runs
// unchanged on a log (waco replay, docs/logs.md "Replay").
//
// Time: the replay owns no clock. Its driver (the replay executor) feeds the
// recorded reads in order with Push() as it streams the log, and sets the robot
// time with AdvanceTo(t_s) before it ticks the components; Read() then hands
// over every pushed batch whose read time (the MCAP publish time) is at or
// before that time, merged in recorded order, with the device health as last
// recorded. The driver must push every batch of a time before it advances past
// it. The recording convention it relies on is in docs/logs.md: each reading's
// publish time is the robot time of the Read() that delivered it.
//
// Commands are accepted (validated against the recorded HardwareInfo) and kept,
// so a replay of the full stack can be compared with what the run commanded;
// they move nothing. Laser triggers return the recorded trigger ids in order.
//
// Threads: one thread at a time, as every RobotInterface.
#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "waco/hal_iface/robot_interface.hpp"

namespace waco::replay {

// One recorded Read(): its robot time and what it delivered.
struct RecordedRead {
  std::uint64_t t_ns = 0;   // the Read()'s robot time (MCAP publish time)
  hal::Readings readings;   // t_s is the Read()'s own time
};

struct WrittenCommand {
  double t_s = 0.0;
  hal::Commands commands;
  hal::Status status = hal::Status::kOk;
};

class ReplayRobot final : public hal::RobotInterface {
 public:
  explicit ReplayRobot(hal::HardwareInfo info) : info_(std::move(info)) {}

  // The next recorded read (non-decreasing t_ns; an earlier one is refused).
  void Push(RecordedRead read);
  // The id the next recorded laser trigger returned.
  void PushTriggerId(std::uint32_t id) { trigger_ids_.push_back(id); }

  hal::Status Configure() override;
  hal::Status Activate() override;
  hal::Status Deactivate() override;
  hal::Status Read(hal::Readings& out) noexcept override;
  hal::Status Write(const hal::Commands& commands) noexcept override;
  hal::Status TriggerLaserDistance(std::uint32_t& id) noexcept override;
  double Now() const noexcept override { return now_s_; }
  hal::HardwareInfo Info() const override { return info_; }
  hal::LifecycleState State() const noexcept override { return state_; }
  std::string LastError() const override { return last_error_; }

  // Sets the robot clock (never backwards).
  void AdvanceTo(double t_s) noexcept;
  // Reads pushed and not yet delivered.
  std::size_t Pending() const noexcept { return reads_.size(); }
  std::uint64_t reads_delivered() const noexcept { return delivered_; }
  const std::vector<WrittenCommand>& commands() const { return written_; }

 private:
  hal::HardwareInfo info_;
  std::deque<RecordedRead> reads_;
  std::uint64_t last_pushed_ns_ = 0;
  std::uint64_t delivered_ = 0;
  std::deque<std::uint32_t> trigger_ids_;
  std::uint32_t last_trigger_id_ = 0;
  hal::DeviceStatuses devices_{};
  double now_s_ = 0.0;
  hal::LifecycleState state_ = hal::LifecycleState::kUnconfigured;
  std::string last_error_;
  std::vector<WrittenCommand> written_;
};

}  // namespace waco::replay
