#pragma once
// results.json `profile` (docs/performance.md): the run's always-on profile
// (common/profile.hpp) per simulated second, and the lockstep loop's critical
// path: what the thread that owns simulated time spent its wall time on.

#include <nlohmann/json.hpp>

#include "waco/common/profile.hpp"

namespace waco::runner {

// `sim_time_s` and `wall_time_s` are the run's (results.json's); a run of no
// simulated time gives figures per wall second instead (sim_time_s taken as 1).
nlohmann::json ProfileResults(const common::profile::Snapshot& snapshot, double sim_time_s, double wall_time_s);

}  // namespace waco::runner
