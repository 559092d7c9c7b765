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

// Localization: ICP per VLP-16 sweep (de-skew, filters, alignment) on one core
// over sweeps taken across the hall, the estimator's update time in a drive, and,
// when the build found Open3D, Open3D's point-to-plane ICP on the same sweeps
// with the same map, downsampling and initial guesses (time and error ratios).
nlohmann::json BenchLocalization(const BenchOptions& options);

// HAL: one solve of the paper's 6 poses x 3 sensors (18 beams) at wall A from a
// 3 cm error, on one core; and the head calibration solve.
nlohmann::json BenchHal(const BenchOptions& options);

}  // namespace waco::runner
