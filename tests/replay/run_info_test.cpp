#include "waco/replay/run_info.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "waco/foxglove/json_schema.hpp"

namespace waco::replay {
namespace {

TEST(RunInfo, RoundTripsExactly) {
  RunInfo a;
  a.scenario_file = "/work/scenarios/e2e_short.yaml";
  a.overrides = {"stack.mpc.ee_tracking.weight=3.5", "seed=7"};
  a.seed = std::numeric_limits<std::uint64_t>::max();
  a.robot = "hil";
  a.timestep_s = 0.001;
  a.estimator_period_s = 0.01;
  a.build = "ce9393e";
  const RunInfo b = DecodeRunInfo(EncodeRunInfo(a));
  EXPECT_EQ(b.scenario_file, a.scenario_file);
  EXPECT_EQ(b.overrides, a.overrides);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.robot, a.robot);
  EXPECT_EQ(b.timestep_s, a.timestep_s);
  EXPECT_EQ(b.estimator_period_s, a.estimator_period_s);
  EXPECT_EQ(b.build, a.build);
}

TEST(RunInfo, RefusesBadFieldsNamingThem) {
  const std::string good = EncodeRunInfo(RunInfo{"/s.yaml", {}, 1, "sim", 0.001, 0.01, "x"});
  std::string bad = good;
  bad.replace(bad.find("\"sim\""), 5, "\"boat\"");
  try {
    DecodeRunInfo(bad);
    FAIL() << "a robot named boat was accepted";
  } catch (const foxglove::DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("robot"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("boat"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DecodeRunInfo("{\"scenario_file\": 3}"), foxglove::DecodeError);
  EXPECT_THROW(DecodeRunInfo("not json"), foxglove::DecodeError);
}

TEST(HardwareInfo, RoundTripsWithInfiniteLimits) {
  hal::HardwareInfo a;
  a.implementation = "sim";
  a.wheel_encoder_ticks_per_rev = 4096.0;
  a.imu_rate_hz = 250.0;
  a.wheel_joint_names = {"fl", "fr", "rl", "rr"};
  a.arm_joint_names = {"j1", "j2", "j3", "j4", "j5", "j6"};
  a.command_timeout_s = 0.2;
  a.arm_position_lower_rad[2] = -2.5;
  a.arm_torque_limit_Nm[5] = 6.5;
  const hal::HardwareInfo b = DecodeHardwareInfo(EncodeHardwareInfo(a));
  EXPECT_EQ(b.implementation, "sim");
  EXPECT_EQ(b.wheel_encoder_ticks_per_rev, 4096.0);
  EXPECT_EQ(b.wheel_joint_names, a.wheel_joint_names);
  EXPECT_EQ(b.arm_joint_names, a.arm_joint_names);
  EXPECT_TRUE(std::isinf(b.wheel_velocity_limit_radps));
  EXPECT_EQ(b.arm_position_lower_rad, a.arm_position_lower_rad);
  EXPECT_EQ(b.arm_torque_limit_Nm, a.arm_torque_limit_Nm);
  EXPECT_EQ(b.command_timeout_s, 0.2);
}

TEST(HardwareInfo, RefusesZeroTicks) {
  hal::HardwareInfo a;
  EXPECT_THROW(DecodeHardwareInfo(EncodeHardwareInfo(a)), foxglove::DecodeError);
}

}  // namespace
}  // namespace waco::replay
