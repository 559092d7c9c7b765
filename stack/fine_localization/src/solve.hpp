#pragma once
// The one way this module runs Ceres: its problems are small and dense (3 to
// ~20 parameters), so dense QR on one thread, silent.
#include <ceres/ceres.h>

namespace waco::fine_localization::detail {

inline ceres::Solver::Summary SolveSmallDense(ceres::Problem& problem, int max_iterations) {
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = max_iterations;
  opt.logging_type = ceres::SILENT;
  opt.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  return summary;
}

}  // namespace waco::fine_localization::detail
