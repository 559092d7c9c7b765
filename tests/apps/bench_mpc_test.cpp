// MpcSolveBench runs and reports what `waco bench mpc --json` needs (a short run; the
// figures themselves are measured with the full run, not asserted here).

#include "waco/runner/bench_mpc.hpp"

#include <gtest/gtest.h>

#include "waco/mpc/ipopt_reference.hpp"

namespace waco::runner {
namespace {

TEST(MpcBench, ReportsSolveAndControllerTimesAndTheIpoptRatio) {
  MpcBenchOptions opt;
  opt.seconds = 1.5;
  opt.ipopt_samples = 2;
  const nlohmann::json j = MpcSolveBench(opt);
  for (const char* key : {"solve_ms_median", "solve_ms_p99", "solve_cpu_ms_p99", "controller_step_us_median"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_GT(j[key].get<double>(), 0.0) << key;
  }
  EXPECT_EQ(j["stages"].get<int>(), 20);
  EXPECT_DOUBLE_EQ(j["horizon_s"].get<double>(), 1.0);
  EXPECT_EQ(j["cycles"].get<int>(), 150);
  EXPECT_LE(j["solve_ms_median"].get<double>(), j["solve_ms_p99"].get<double>());
  EXPECT_EQ(j["alt"]["stages"].get<int>(), 10);
  ASSERT_TRUE(j.contains("ipopt"));
  EXPECT_EQ(j["ipopt"]["available"].get<bool>(), mpc::IpoptAvailable());
  if (mpc::IpoptAvailable()) {
    EXPECT_EQ(j["ipopt"]["samples"].get<int>(), 2);
    EXPECT_GE(j["ipopt"]["cost_ratio_realtime_over_optimum_median"].get<double>(), 1.0 - 1e-6);
    EXPECT_LT(j["ipopt"]["cost_ratio_realtime_over_optimum_median"].get<double>(), 1.05);
  }
}

}  // namespace
}  // namespace waco::runner
