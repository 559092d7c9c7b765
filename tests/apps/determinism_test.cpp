// Deterministic lockstep: the same scenario with the same seed on the same build
// gives identical results and byte-identical logs; another seed does not.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/fixtures.hpp"
#include "waco/runner/run.hpp"

namespace waco::runner {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json WithoutWallClock(nlohmann::json r) {
  r.erase("wall_time_s");
  r.erase("real_time_factor");
  r.erase("render_wall_time_s");
  r.erase("profile");   // wall and CPU times
  // The recording's own wall times (recording.mcap, recording.hal, ...).
  if (r.contains("recording"))
    for (auto& [part, fields] : r["recording"].items())
      for (const char* k : {"wall_time_s", "writer_wall_time_s", "close_wall_time_s", "mcap_wall_time_s", "csv_wall_time_s"})
        fields.erase(k);
  return r;
}

Scenario Short(std::uint64_t seed) {
  Scenario s = LoadScenario(test::SourcePath("scenarios/smoke.yaml"));
  s.seed = seed;
  s.duration_s = 3.0;
  s.render.enabled = false;
  s.record.csv = true;   // the CSV logs too (off by default)
  return s;
}

TEST(Determinism, SameSeedSameResultsAndLogs) {
  const std::string a = testing::TempDir() + "/det_a", b = testing::TempDir() + "/det_b",
                    c = testing::TempDir() + "/det_c";
  RunOptions opt;
  opt.progress = false;
  opt.out_dir = a;
  const auto ra = RunScenario(Short(42), opt);
  opt.out_dir = b;
  const auto rb = RunScenario(Short(42), opt);
  opt.out_dir = c;
  const auto rc = RunScenario(Short(43), opt);
  EXPECT_EQ(WithoutWallClock(ra).dump(), WithoutWallClock(rb).dump());
  for (const char* f : {"imu.csv", "wheel_encoders.csv", "arm_state.csv", "ground_truth.csv", "lidar_scans.csv",
                        "lidar/scan_000000.ply"})
    EXPECT_EQ(Slurp(a + "/log/" + f), Slurp(b + "/log/" + f)) << f;
  EXPECT_EQ(Slurp(a + "/run.mcap"), Slurp(b + "/run.mcap")) << "run.mcap";
  EXPECT_NE(Slurp(a + "/run.mcap"), Slurp(c + "/run.mcap"));
  EXPECT_NE(Slurp(a + "/log/imu.csv"), Slurp(c + "/log/imu.csv")) << "the seed does not reach the IMU noise";
  // results.json on disk is what RunScenario returned.
  EXPECT_EQ(nlohmann::json::parse(Slurp(a + "/results.json")), ra);
  for (const char* k : {"scenario", "seed", "sim_time_s", "wall_time_s", "real_time_factor"}) EXPECT_TRUE(ra.contains(k)) << k;
}

// A mission with the estimator, LiDAR map updates on the navigator's worker
// thread (pipelined), re-plans around a worker stepping in: the same logs and
// events however fast the worker thread is (its results join at fixed robot
// times). Timing statistics (ms) are wall clock and are not compared.
TEST(Determinism, AMissionWithPipelinedMapUpdatesIsBitIdentical) {
  auto mission = [] {
    Scenario s = LoadScenario(test::SourcePath("scenarios/navigation_dynamic_obstacle.yaml"));
    s.duration_s = 15.0;
    s.render.enabled = false;
    s.record.csv = true;   // commands.csv is compared below
    return s;
  };
  ASSERT_TRUE(mission().stack.manager.navigation.pipeline_map_updates);
  const std::string a = testing::TempDir() + "/det_mission_a", b = testing::TempDir() + "/det_mission_b";
  RunOptions opt;
  opt.progress = false;
  opt.out_dir = a;
  const auto ra = RunScenario(mission(), opt);
  opt.out_dir = b;
  const auto rb = RunScenario(mission(), opt);
  ASSERT_GT(ra["navigation"].value("map_updates", 0), 100);
  EXPECT_EQ(ra["events"].dump(), rb["events"].dump());
  EXPECT_EQ(ra["navigation"]["replans"], rb["navigation"]["replans"]);
  for (const char* f : {"ground_truth.csv", "estimate.csv", "commands.csv"})
    EXPECT_EQ(Slurp(a + "/log/" + f), Slurp(b + "/log/" + f)) << f;
  // The log with the stack's outputs too (ICP results, map snapshots, MPC plans: docs/logs.md).
  EXPECT_EQ(Slurp(a + "/run.mcap"), Slurp(b + "/run.mcap")) << "run.mcap";
}

// ICP on the estimator's worker thread, joined when its modelled latency ends,
// gives the results of ICP run inline, bit for bit.
TEST(Determinism, PipelinedIcpIsBitIdenticalToInlineIcp) {
  auto mission = [](bool pipelined) {
    Scenario s = LoadScenario(test::SourcePath("scenarios/navigation_dynamic_obstacle.yaml"));
    s.duration_s = 8.0;
    s.render.enabled = false;
    s.record.csv = true;   // commands.csv is compared below
    EXPECT_TRUE(s.stack.estimator);
    s.stack.estimator_params.pipeline_icp = pipelined;
    return s;
  };
  const std::string a = testing::TempDir() + "/det_icp_a", b = testing::TempDir() + "/det_icp_b";
  RunOptions opt;
  opt.progress = false;
  opt.out_dir = a;
  const auto ra = RunScenario(mission(true), opt);
  opt.out_dir = b;
  const auto rb = RunScenario(mission(false), opt);
  ASSERT_GT(ra["estimator"].value("keyframes", 0), 50);
  EXPECT_EQ(ra["events"].dump(), rb["events"].dump());
  for (const char* f : {"ground_truth.csv", "estimate.csv", "commands.csv"})
    EXPECT_EQ(Slurp(a + "/log/" + f), Slurp(b + "/log/" + f)) << f;
}

}  // namespace
}  // namespace waco::runner
