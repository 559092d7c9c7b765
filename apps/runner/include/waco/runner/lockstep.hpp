#pragma once
// Deterministic lockstep execution: one executor owns simulated time. Each physics
// step it advances the simulator, then ticks every component whose period has
// elapsed, in the order they were added. No threads, and nothing it computes
// reads the wall clock (the profile times each step as "sim.step" and each
// tick as "tick.<name>", common/profile.hpp, and only reports): the same seed
// on the same build gives bit-identical runs.
//
// A component is anything with a period and Tick(t): the scripted driver, the
// recorder, and later the stack's estimator, MPC, controller and manager. A
// real-time executor drives the same components from the wall clock instead.

#include <functional>
#include <string>
#include <vector>

#include "waco/common/profile.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::runner {

class Component {
 public:
  virtual ~Component() = default;
  virtual void Tick(double t_s) = 0;
};

// What runs the components: lockstep with the simulator (below) or against the
// wall clock (realtime.hpp). Components are ticked in the order they were added.
class Executor {
 public:
  virtual ~Executor() = default;
  virtual void Add(const std::string& name, Component* component, double period_s) = 0;
  // Runs until the robot clock reaches t_end_s or `stop()` returns true.
  virtual void RunUntil(double t_end_s, const std::function<bool()>& stop = {}) = 0;
};

class LockstepExecutor final : public Executor {
 public:
  explicit LockstepExecutor(sim::SimRobot& sim) : sim_(sim) {}
  // `period_s` must be a whole number of physics steps (throws otherwise).
  void Add(const std::string& name, Component* component, double period_s) override;
  // Steps until Now() >= t_end_s or `stop()` returns true (checked every step).
  void RunUntil(double t_end_s, const std::function<bool()>& stop = {}) override;

 private:
  struct Entry {
    std::string name;
    Component* component;
    std::uint64_t every_steps;
    const common::profile::Section* section;   // "tick.<name>" in the run's profile
  };
  sim::SimRobot& sim_;
  std::vector<Entry> entries_;
};

}  // namespace waco::runner
