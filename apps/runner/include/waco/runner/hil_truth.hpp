#pragma once
// HilTruth: the runner's view of the device emulator's ground truth
// (sim/emulator truth_stream.hpp), for scoring a hardware-in-the-loop run as a
// lockstep run is scored. A reader thread takes the emulator's JSON lines off
// the TCP stream; Pump(), on the executor's thread, applies what arrived: the
// latest truth, dots, contacts, clearances, and every truth sample (one per
// physics step) to the observers (the strict limit count).
//
// Time: the emulator stamps in simulated seconds; the view maps them onto the
// run's robot clock with the smallest (arrival - simulated time) over a
// sliding window (drivers::ClockMapper), as the drivers map device clocks.

#include <atomic>
#include <functional>
#include <mutex>
#include <thread>

#include "waco/common/posix_io.hpp"
#include "waco/drivers/clock.hpp"
#include "waco/emulator/truth_stream.hpp"
#include "waco/hal_iface/robot_interface.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

class HilTruth final : public TruthView {
 public:
  // Connects to the emulator's truth channel (throws naming the endpoint).
  // `world` is the run's own copy of the as-built world (the same scenario and
  // seed as the emulator's); `clock` gives the run's robot clock.
  HilTruth(const common::Endpoint& truth, std::shared_ptr<const sim::AsBuiltWorld> world,
           const hal::RobotInterface& clock, double physics_timestep_s);
  ~HilTruth() override;

  // Applies everything received since the last call (executor thread).
  void Pump();
  void AddObserver(std::function<void(const sim::GroundTruth&)> f) { observers_.push_back(std::move(f)); }
  // The emulator said it stopped (its reason), or the stream broke.
  bool ended() const { return ended_; }
  const std::string& end_reason() const { return end_reason_; }
  std::uint64_t samples() const { return samples_; }
  // Robot clock minus simulated time (the mapping in use).
  double offset_s() const { return mapper_.offset_s(); }
  std::uint64_t bad_lines() const { return bad_lines_.load(); }

  double Now() const override { return clock_.Now(); }
  sim::GroundTruth Truth() const override { return latest_; }
  const std::vector<sim::DotEvent>& dots() const override { return dots_; }
  const std::vector<sim::ContactEvent>& contacts() const override { return contacts_; }
  const std::map<std::string, double>& min_clearance_m() const override { return clearance_; }
  const sim::AsBuiltWorld& world() const override { return *world_; }
  int mujoco_warnings() const override { return warnings_; }
  double timestep_s() const override { return timestep_s_; }
  const sim::Physics* physics() const override { return nullptr; }

 private:
  struct Line {
    std::string text;
    double arrival_s;
  };
  void ReadLoop();
  void Apply(const emulator::TruthRecord& rec, double arrival_s);

  common::Stream stream_;
  std::shared_ptr<const sim::AsBuiltWorld> world_;
  const hal::RobotInterface& clock_;
  double timestep_s_;
  drivers::ClockMapper mapper_{drivers::ClockMapper::Params{0.0, 2.0}};
  std::vector<std::function<void(const sim::GroundTruth&)>> observers_;
  std::mutex mu_;
  std::vector<Line> inbox_;
  std::atomic<bool> stop_{false}, broken_{false};
  std::atomic<std::uint64_t> bad_lines_{0};
  std::thread reader_;
  sim::GroundTruth latest_;
  std::vector<sim::DotEvent> dots_;
  std::vector<sim::ContactEvent> contacts_;
  std::map<std::string, double> clearance_;
  int warnings_ = 0;
  bool ended_ = false;
  std::string end_reason_;
  std::uint64_t samples_ = 0;
};

}  // namespace waco::runner
