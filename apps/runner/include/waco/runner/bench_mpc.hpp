#pragma once
// MpcSolveBench: the whole-body MPC and the motion controller timed on this machine,
// single thread, in a closed-loop-like sequence on the MPC's own kinematic plant
// at 100 Hz (the paper's MPC rate): a base plan at 0.3 m/s, a smooth switch to a
// far end-effector goal, a moving goal (a 0.1 m circle), then a 0.15 m jump of
// the goal. Each cycle is warm-started from the previous one. Reported:
//
//   solve_ms_{median,p99,max,mean}     per MPC cycle at the configured horizon (wall)
//   solve_cpu_ms_{median,p99,max}      the same in thread CPU time (robust to
//                                      preemption on a shared machine)
//   controller_step_us_{median,p99}    WholeBodyController::Step (base + arm ID)
//   alt.*                              the same at dt 0.1 s x 10 stages (trade-off)
//   ipopt.*                            when the build has IPOPT: at sampled cycles
//                                      the real-time cost over IPOPT's converged
//                                      optimum of the same problem (ratio >= 1),
//                                      IPOPT solved from zero inputs; separately the
//                                      three cycles after the goal jump
//
// For `waco bench mpc --json`.

#include <nlohmann/json.hpp>
#include <string>

namespace waco::runner {

struct MpcBenchOptions {
  double seconds = 20.0;        // simulated closed-loop time per configuration
  double cycle_s = 0.01;        // MPC period (100 Hz)
  int ipopt_samples = 12;       // cycles compared with IPOPT (0: skip)
  std::string config_path;      // MPC YAML ("" = stack/mpc/config/mpc.yaml)
};

nlohmann::json MpcSolveBench(const MpcBenchOptions& options = {});

}  // namespace waco::runner
