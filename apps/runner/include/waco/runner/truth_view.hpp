#pragma once
// What the runner's scoring sees of the simulated world: ground truth, the dots
// and contacts, clearances, the as-built world. Never the stack's input.
//
//   SimTruth   the in-process simulator (lockstep runs): reads sim::SimRobot.
//   HilTruth   (hil_truth.hpp) the device emulator's ground-truth channel,
//              mapped onto the run's robot clock.
//
// Times are on the run's robot clock (hal RobotInterface::Now()). One thread
// (the executor's) reads a view.

#include <map>
#include <string>
#include <vector>

#include "waco/sim/sim_robot.hpp"

namespace waco::runner {

class TruthView {
 public:
  virtual ~TruthView() = default;
  virtual double Now() const = 0;                    // the run's robot clock
  virtual sim::GroundTruth Truth() const = 0;        // the latest (t_s on the robot clock)
  virtual const std::vector<sim::DotEvent>& dots() const = 0;
  virtual const std::vector<sim::ContactEvent>& contacts() const = 0;
  virtual const std::map<std::string, double>& min_clearance_m() const = 0;
  virtual const sim::AsBuiltWorld& world() const = 0;
  virtual int mujoco_warnings() const = 0;
  virtual double timestep_s() const = 0;             // of the simulated physics
  // The physics to render from (posed as the truth), or null when there is none.
  virtual const sim::Physics* physics() const = 0;
};

class SimTruth final : public TruthView {
 public:
  explicit SimTruth(const sim::SimRobot& sim) : sim_(sim) {}
  double Now() const override { return sim_.Now(); }
  sim::GroundTruth Truth() const override { return sim_.Truth(); }
  const std::vector<sim::DotEvent>& dots() const override { return sim_.dots(); }
  const std::vector<sim::ContactEvent>& contacts() const override { return sim_.contacts(); }
  const std::map<std::string, double>& min_clearance_m() const override { return sim_.min_clearance_m(); }
  const sim::AsBuiltWorld& world() const override { return sim_.world(); }
  int mujoco_warnings() const override { return sim_.mujoco_warnings(); }
  double timestep_s() const override { return sim_.timestep_s(); }
  const sim::Physics* physics() const override { return &sim_.physics(); }

 private:
  const sim::SimRobot& sim_;
};

}  // namespace waco::runner
