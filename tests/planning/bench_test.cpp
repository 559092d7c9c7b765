// BenchPlanning on the shipped hall with simulated sweeps of a drive: the keys
// `waco bench planning --json` reports, every query solved. Speed is printed,
// not asserted (docs/testing.md). The sweeps are the CLI's own
// (tests/support: waco::test::PlanningBenchSweeps).

#include "waco/planning/bench.hpp"

#include <gtest/gtest.h>

#include "planning/planning_fixtures.hpp"

namespace waco::planning {
namespace {

std::vector<BenchSweep> SimulatedDriveSweeps(double v_mps) {
  return waco::test::PlanningBenchSweeps(waco::test::HallSite(), v_mps);
}

TEST(BenchPlanning, ReportsTheKeysAndSolvesEveryQuery) {
  // A short version of the benchmark (the CLI runs 20 queries over the whole drive).
  const std::vector<BenchSweep> sweeps = SimulatedDriveSweeps(2.0);   // every 0.2 m instead of 0.05 m
  BenchPlanningOptions opt;
  opt.queries = 6;
  opt.update_every_n = {1, 2};
  opt.peer_sweeps = 1;
  const nlohmann::json r = BenchPlanning(waco::test::HallSite().model, sweeps, opt);
  std::printf("%s\n", r.dump(2).c_str());
  for (const char* key : {"rrtstar_first_solution_ms_median", "rrtstar_first_solution_ms_max", "map_update_ms_mean",
                          "map_update_ms_max", "map_seed_ms", "solved", "queries", "sweeps"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_EQ(r["solved"].get<int>(), 6);
  EXPECT_EQ(r["sweeps"].get<std::size_t>(), sweeps.size());
  EXPECT_GT(r["rrtstar_first_solution_ms_median"].get<double>(), 0.0);
  EXPECT_LE(r["rrtstar_first_solution_ms_median"].get<double>(), r["rrtstar_first_solution_ms_max"].get<double>());
  EXPECT_GT(r["map_update_ms_mean"].get<double>(), 0.0);
  // The peer sees the same obstacles (both hit every return; they differ in
  // which free voxels get misses, and OctoMap erodes the floor).
  EXPECT_GT(r["peer_grid_agreement"].get<double>(), 0.9);
  // Speed (peer_speedup, map_update_ms_per_sweep_every_n) is a benchmark figure:
  // `waco bench planning --json` prints it; it is not asserted here.
  EXPECT_TRUE(r.contains("peer_speedup"));
  EXPECT_TRUE(r["map_update_ms_per_sweep_every_n"].contains("2"));
}

// The full benchmark, as `waco bench planning` will run it, with the map's
// ray density and the update policy varied. Minutes of wall time: run by hand,
//   test_planning --gtest_also_run_disabled_tests --gtest_filter=BenchPlanning.DISABLED_Full
TEST(BenchPlanning, DISABLED_Full) {
  const std::vector<BenchSweep> sweeps = SimulatedDriveSweeps(0.5);
  for (double ray_voxel : {0.2, 0.1, 0.3}) {
    BenchPlanningOptions opt;
    opt.map.ray_voxel_m = ray_voxel;
    opt.queries = ray_voxel == 0.2 ? 20 : 0;
    const nlohmann::json r = BenchPlanning(waco::test::HallSite().model, sweeps, opt);
    std::printf("ray_voxel_m %.1f:\n%s\n", ray_voxel, r.dump(2).c_str());
    EXPECT_EQ(r["solved"].get<int>(), opt.queries);
  }
}

}  // namespace
}  // namespace waco::planning
