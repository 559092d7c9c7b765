#pragma once
// Benchmarks printed by `waco bench <what>`: measured on this machine, single
// thread, back to back in one process so that the figures are comparable.

#include <nlohmann/json.hpp>

namespace waco::runner {

struct BenchOptions {
  double sim_seconds = 20.0;    // simulated time of the real-time-factor run
  int revolutions = 30;         // VLP-16 revolutions timed
};

// Simulator: real-time factor with every sensor at its rate (driving, turning,
// moving the arm, triggering the laser head), physics-only step rate, and the
// time of one VLP-16 revolution in the shipped hall.
nlohmann::json BenchSim(const BenchOptions& options);

}  // namespace waco::runner
