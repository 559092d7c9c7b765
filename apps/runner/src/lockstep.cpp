#include "waco/runner/lockstep.hpp"

#include <cmath>
#include <stdexcept>

#include "waco/common/profile.hpp"

namespace waco::runner {

void LockstepExecutor::Add(const std::string& name, Component* component, double period_s) {
  const double steps = period_s / sim_.timestep_s();
  if (!(steps >= 1.0 - 1e-9) || std::abs(steps - std::round(steps)) > 1e-6)
    throw std::invalid_argument("component '" + name + "': period " + std::to_string(period_s) +
                                " s is not a whole number of physics steps of " + std::to_string(sim_.timestep_s()) +
                                " s");
  entries_.push_back({name, component, static_cast<std::uint64_t>(std::llround(steps)),
                      &common::profile::Named("tick." + name)});
}

void LockstepExecutor::RunUntil(double t_end_s, const std::function<bool()>& stop) {
  static const common::profile::Section kSimStep("sim.step"), kStopCheck("loop.stop_check");
  common::profile::NameThisThread("lockstep");
  while (sim_.Now() < t_end_s - 1e-9) {
    {
      common::profile::Scope step(kSimStep);
      sim_.Step();
    }
    const std::uint64_t n = sim_.steps();
    const double t = sim_.Now();
    for (auto& e : entries_)
      if (n % e.every_steps == 0) {
        common::profile::Scope tick(*e.section);
        e.component->Tick(t);
      }
    if (stop) {
      common::profile::Scope check(kStopCheck);
      if (stop()) break;
    }
  }
}

}  // namespace waco::runner
