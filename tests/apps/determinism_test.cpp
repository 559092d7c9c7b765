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
  return r;
}

Scenario Short(std::uint64_t seed) {
  Scenario s = LoadScenario(test::SourcePath("scenarios/smoke.yaml"));
  s.seed = seed;
  s.duration_s = 3.0;
  s.render.enabled = false;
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
  EXPECT_NE(Slurp(a + "/log/imu.csv"), Slurp(c + "/log/imu.csv")) << "the seed does not reach the IMU noise";
  // results.json on disk is what RunScenario returned.
  EXPECT_EQ(nlohmann::json::parse(Slurp(a + "/results.json")), ra);
  for (const char* k : {"scenario", "seed", "sim_time_s", "wall_time_s", "real_time_factor"}) EXPECT_TRUE(ra.contains(k)) << k;
}

}  // namespace
}  // namespace waco::runner
