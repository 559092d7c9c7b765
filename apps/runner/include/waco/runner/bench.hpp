#pragma once
// Benchmarks printed by `waco bench <what>`: measured on this machine, single
// thread, back to back in one process so that the figures are comparable.

#include <nlohmann/json.hpp>

namespace waco::runner {

struct BenchOptions {
  double sim_seconds = 20.0;    // simulated time of the real-time-factor run
  int revolutions = 30;         // VLP-16 revolutions timed
  int planning_queries = 20;    // RRT* queries timed
  int mpc_ipopt_samples = 5;    // MPC problems also solved by IPOPT (0: none)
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

// Navigation: RRT* first-solution and total planning time for site-scale
// queries (random free start/goal pairs at least 6 m apart) in the seeded hall
// map, and the map update per VLP-16 sweep of a 0.5 m/s drive past clutter and
// a person the model lacks, with OctoMap's own insertPointCloud as the peer.
nlohmann::json BenchPlanning(const BenchOptions& options);

// Whole-body MPC: solve time per cycle over a closed-loop approach, the motion
// controller's step, and (when built with IPOPT) the cost ratio against an
// IPOPT solve of the same problems.
nlohmann::json BenchMpc(const BenchOptions& options);

// Hardware-in-the-loop (bench_hil.cpp): decode time per VLP-16 data packet and
// per MTData2 message, and a live run of the device emulator read back over
// loopback for `sim_seconds`: its CPU per simulated second, the packet latency
// (median, p99) from due time to arrival, and the packets lost.
nlohmann::json BenchHil(const BenchOptions& options);

}  // namespace waco::runner
