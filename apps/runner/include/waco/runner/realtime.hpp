#pragma once
// Real-time execution: the same components as the lockstep executor, driven by
// the wall clock through the robot's clock (hal RobotInterface::Now(), which a
// hardware implementation takes from the host's monotonic clock). Each
// component has a period; its k-th cycle is due at k * period. The loop sleeps
// until the earliest due cycle, ticks every component that is due (in the order
// they were added), and measures each cycle:
//
//   cycle time   wall time of the Tick itself
//   lateness     start of the Tick minus its due time
//   a miss       the Tick ended after its deadline (due + period); a cycle
//                more than one period late is skipped and counted as missed
//
// It never runs ahead of the wall clock and never bursts to catch up. One
// thread: RunUntil's caller. Stats() after the run.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "waco/hal_iface/robot_interface.hpp"
#include "waco/runner/lockstep.hpp"

namespace waco::runner {

class RealtimeExecutor final : public Executor {
 public:
  // `clock`: the robot whose Now() is the time base (must outlive this).
  explicit RealtimeExecutor(const hal::RobotInterface& clock) : clock_(clock) {}
  void Add(const std::string& name, Component* component, double period_s) override;
  void RunUntil(double t_end_s, const std::function<bool()>& stop = {}) override;

  // Per component: cycles, missed, deadline_miss_ratio, cycle_ms {p50, p90,
  // p99, max}, lateness_ms {p50, p99, max}, the longest cycles with their
  // robot times; and how often the loop slept.
  nlohmann::json Stats() const;
  // The named component's deadline-miss ratio (0 when it never ran).
  double MissRatio(const std::string& name) const;

 private:
  struct Entry {
    std::string name;
    Component* component;
    double period_s;
    const common::profile::Section* section = nullptr;   // "tick.<name>" in the profile
    std::uint64_t next_cycle = 0;
    std::uint64_t cycles = 0, missed = 0, skipped = 0;
    std::vector<double> cycle_ms, lateness_ms;
    std::vector<std::pair<double, double>> longest;   // (cycle ms, due time s), the kLongest longest
  };
  static constexpr std::size_t kLongest = 5;
  const hal::RobotInterface& clock_;
  std::vector<Entry> entries_;
  std::uint64_t sleeps_ = 0;
};

}  // namespace waco::runner
