#include "waco/hal_iface/mock_robot.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace waco::hal {
namespace {

TEST(MockRobot, LifecycleIsEnforced) {
  MockRobot r;
  Readings rd;
  EXPECT_EQ(r.Read(rd), Status::kNotActive);
  EXPECT_EQ(r.Activate(), Status::kNotConfigured);
  EXPECT_EQ(r.Configure(), Status::kOk);
  EXPECT_EQ(r.State(), LifecycleState::kInactive);
  EXPECT_EQ(r.Activate(), Status::kOk);
  EXPECT_EQ(r.Read(rd), Status::kOk);
  EXPECT_EQ(r.Deactivate(), Status::kOk);
  EXPECT_EQ(r.Write(Commands{}), Status::kNotActive);
}

TEST(MockRobot, MirrorsCommandsIntoStates) {
  MockRobot r;
  r.Configure();
  r.Activate();
  Commands c;
  c.wheels = WheelVelocityCommand{{2 * M_PI, 2 * M_PI, -2 * M_PI, 0.0}};
  ArmCommand arm;
  arm.position_rad = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  c.arm = arm;
  r.SetLaserRanges({1.5, std::nullopt, 0.9});
  ASSERT_EQ(r.Write(c), Status::kOk);
  std::uint32_t id = 0;
  ASSERT_EQ(r.TriggerLaserDistance(id), Status::kOk);
  EXPECT_EQ(id, 1u);
  for (int i = 0; i < 100; ++i) r.Advance(0.01);
  Readings rd;
  ASSERT_EQ(r.Read(rd), Status::kOk);
  EXPECT_NEAR(rd.t_s, 1.0, 1e-9);
  ASSERT_FALSE(rd.wheel_encoders.empty());
  EXPECT_NEAR(rd.wheel_encoders.back().ticks[0], 4096, 1);   // one revolution
  EXPECT_NEAR(rd.wheel_encoders.back().ticks[2], -4096, 1);
  ASSERT_TRUE(rd.arm);
  EXPECT_EQ(rd.arm->position_rad, arm.position_rad);
  ASSERT_EQ(rd.laser_distances.size(), 1u);
  EXPECT_EQ(rd.laser_distances[0].trigger_id, id);
  EXPECT_EQ(rd.laser_distances[0].range_m[0], 1.5);
  EXPECT_FALSE(rd.laser_distances[0].range_m[1]);
  EXPECT_EQ(rd.imu.size(), 251u);   // samples at t = 0, 4 ms, ..., 1 s
  EXPECT_DOUBLE_EQ(rd.imu.back().specific_force_mps2[2], 9.81);
}

TEST(MockRobot, RejectsNonFiniteCommandsAndKeepsThePreviousOne) {
  MockRobot r;
  r.Configure();
  r.Activate();
  Commands good;
  good.wheels = WheelVelocityCommand{{1, 1, 1, 1}};
  ASSERT_EQ(r.Write(good), Status::kOk);
  Commands bad;
  ArmCommand arm;
  arm.torque_Nm[3] = std::numeric_limits<double>::infinity();
  bad.arm = arm;
  EXPECT_EQ(r.Write(bad), Status::kInvalidCommand);
  EXPECT_NE(r.LastError().find("arm.torque_Nm[3]"), std::string::npos);
  EXPECT_EQ(r.LastWheelCommand().velocity_radps[0], 1.0);
}

TEST(ValidateCommand, RejectsValuesBeyondTheHardwareLimitsNamingFieldAndLimit) {
  HardwareInfo info;
  info.wheel_velocity_limit_radps = 6.0;
  info.arm_position_lower_rad = HardwareInfo::Filled(-2.0);
  info.arm_position_upper_rad = HardwareInfo::Filled(2.0);
  info.arm_velocity_limit_radps = HardwareInfo::Filled(0.8);
  info.arm_torque_limit_Nm = HardwareInfo::Filled(30.0);
  Commands c;
  c.wheels = WheelVelocityCommand{{6.0, -6.0, 0.0, 0.0}};
  EXPECT_EQ(ValidateCommand(c, info), "") << "the limit itself is allowed";
  c.wheels->velocity_radps[1] = -6.01;
  EXPECT_NE(ValidateCommand(c, info).find("wheels.velocity_radps[1] = -6.01 is outside [-6, 6]"), std::string::npos);
  c.wheels.reset();
  ArmCommand a;
  a.position_rad[2] = 2.5;
  c.arm = a;
  EXPECT_NE(ValidateCommand(c, info).find("arm.position_rad[2] = 2.5"), std::string::npos);
  a.position_rad[2] = 0.0;
  a.velocity_radps[5] = 0.9;
  c.arm = a;
  EXPECT_NE(ValidateCommand(c, info).find("arm.velocity_radps[5]"), std::string::npos);
  a.velocity_radps[5] = 0.0;
  a.mode = ArmMode::kTorque;
  a.position_rad[0] = 99.0;   // ignored in torque mode
  a.torque_Nm[4] = 31.0;
  c.arm = a;
  EXPECT_NE(ValidateCommand(c, info).find("arm.torque_Nm[4] = 31"), std::string::npos);
  a.torque_Nm[4] = -30.0;
  c.arm = a;
  EXPECT_EQ(ValidateCommand(c, info), "");
}

TEST(DeviceHealth, WorstDeviceRanksEmergencyStopAboveFaultAboveStale) {
  DeviceStatuses d{};
  EXPECT_EQ(d[static_cast<int>(WorstDevice(d))].health, DeviceHealth::kOk);
  d[static_cast<int>(Device::kArm)].health = DeviceHealth::kHolding;
  d[static_cast<int>(Device::kLidar)].health = DeviceHealth::kStale;
  EXPECT_EQ(WorstDevice(d), Device::kLidar);
  d[static_cast<int>(Device::kImu)].health = DeviceHealth::kFault;
  EXPECT_EQ(WorstDevice(d), Device::kImu);
  d[static_cast<int>(Device::kLaserHead)].health = DeviceHealth::kEmergencyStop;
  EXPECT_EQ(WorstDevice(d), Device::kLaserHead);
  EXPECT_STREQ(ToString(DeviceHealth::kEmergencyStop), "emergency_stop");
}

}  // namespace
}  // namespace waco::hal

#include "waco/hal_iface/multiplexer.hpp"

namespace waco::hal {
namespace {

TEST(Multiplexer, EveryClientSeesEveryReadingOnce) {
  MockRobot robot;
  Multiplexer mux(robot);
  RobotInterface& a = mux.NewClient("a");
  RobotInterface& b = mux.NewClient("b");
  ASSERT_EQ(a.Configure(), Status::kOk);
  ASSERT_EQ(b.Configure(), Status::kOk);
  ASSERT_EQ(a.Activate(), Status::kOk);
  ASSERT_EQ(b.Activate(), Status::kOk);
  robot.Advance(0.1);
  Readings ra, rb;
  a.Read(ra);
  robot.Advance(0.1);
  a.Read(ra);   // a drains again; b has not read yet
  b.Read(rb);
  EXPECT_EQ(rb.imu.size(), 51u);       // all of 0..0.2 s at 250 Hz
  EXPECT_EQ(ra.imu.size(), 25u);       // only the second interval
  Readings rb2;
  b.Read(rb2);
  EXPECT_TRUE(rb2.imu.empty()) << "nothing twice";
  Commands c;
  c.wheels = WheelVelocityCommand{{1, 2, 3, 4}};
  ASSERT_EQ(b.Write(c), Status::kOk);
  EXPECT_EQ(robot.LastWheelCommand().velocity_radps[3], 4.0);
}

TEST(Multiplexer, EveryClientSeesTheLatestDeviceHealthAndItsOwnTriggers) {
  MockRobot robot;
  Multiplexer mux(robot);
  RobotInterface& a = mux.NewClient("a");
  RobotInterface& b = mux.NewClient("b");
  a.Configure();
  a.Activate();
  robot.SetHealth(Device::kLidar, {DeviceHealth::kStale, "nothing for 0.3 s"});
  Readings ra, rb;
  a.Read(ra);
  b.Read(rb);
  EXPECT_EQ(ra.device(Device::kLidar).health, DeviceHealth::kStale);
  EXPECT_EQ(rb.device(Device::kLidar).health, DeviceHealth::kStale);
  robot.SetHealth(Device::kLidar, {});
  b.Read(rb);   // pulls: both buffers now hold kOk
  a.Read(ra);
  EXPECT_EQ(ra.device(Device::kLidar).health, DeviceHealth::kOk);
  std::uint32_t id = 0;
  ASSERT_EQ(b.TriggerLaserDistance(id), Status::kOk);
  b.Read(rb);
  ASSERT_EQ(rb.laser_distances.size(), 1u);
  EXPECT_EQ(rb.laser_distances[0].trigger_id, id);
}

TEST(Multiplexer, AClientGetsOnlyTheStreamsItNamesAndTheOthersLoseNothing) {
  MockRobot robot;
  Multiplexer mux(robot);
  RobotInterface& all = mux.NewClient("all");
  RobotInterface& station = mux.NewClient("station", Streams::kArm | Streams::kLaserDistance);   // last: takes by move
  ASSERT_EQ(all.Configure(), Status::kOk);
  ASSERT_EQ(all.Activate(), Status::kOk);
  robot.Advance(0.1);
  std::uint32_t id = 0;
  ASSERT_EQ(station.TriggerLaserDistance(id), Status::kOk);
  robot.Advance(0.1);
  Readings ra, rs;
  all.Read(ra);
  station.Read(rs);
  EXPECT_EQ(ra.imu.size(), 51u);
  EXPECT_FALSE(ra.wheel_encoders.empty());
  EXPECT_TRUE(ra.arm.has_value());
  ASSERT_EQ(ra.laser_distances.size(), 1u);
  EXPECT_TRUE(rs.imu.empty()) << "not named";
  EXPECT_TRUE(rs.wheel_encoders.empty()) << "not named";
  EXPECT_TRUE(rs.arm.has_value());
  ASSERT_EQ(rs.laser_distances.size(), 1u);
  EXPECT_EQ(rs.laser_distances[0].trigger_id, id);
  EXPECT_EQ(rs.t_s, ra.t_s);
}

}  // namespace
}  // namespace waco::hal
