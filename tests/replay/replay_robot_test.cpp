#include "waco/replay/replay_robot.hpp"

#include <gtest/gtest.h>

#include "waco/mcap/sink.hpp"

namespace waco::replay {
namespace {

RecordedRead ReadAt(double t_s, double imu_t_s) {
  RecordedRead r;
  r.t_ns = mcap::ToNanoseconds(t_s);
  r.readings.t_s = t_s;
  hal::ImuSample s;
  s.t_s = imu_t_s;
  s.t_arrival_s = t_s;
  s.angular_velocity_radps = {imu_t_s, -imu_t_s, 0.5};
  r.readings.imu.push_back(s);
  return r;
}

hal::HardwareInfo Info() {
  hal::HardwareInfo info;
  info.implementation = "sim";
  info.wheel_velocity_limit_radps = 10.0;
  return info;
}


TEST(ReplayRobot, DeliversEachReadAtItsTimeAndMergesWhatWasMissed) {
  ReplayRobot robot(Info());
  robot.Configure();
  robot.Activate();
  robot.Push(ReadAt(0.01, 0.008));
  robot.Push(ReadAt(0.02, 0.016));
  robot.Push(ReadAt(0.03, 0.028));
  hal::Readings out;
  robot.AdvanceTo(0.005);
  ASSERT_EQ(robot.Read(out), hal::Status::kOk);
  EXPECT_TRUE(out.imu.empty());
  robot.AdvanceTo(0.02);   // the reads at 0.01 and 0.02, in recorded order
  ASSERT_EQ(robot.Read(out), hal::Status::kOk);
  ASSERT_EQ(out.imu.size(), 2u);
  EXPECT_EQ(out.imu[0].t_s, 0.008);
  EXPECT_EQ(out.imu[1].t_s, 0.016);
  EXPECT_EQ(out.t_s, 0.02);
  EXPECT_EQ(robot.Pending(), 1u);
  robot.AdvanceTo(0.01);   // never backwards
  EXPECT_EQ(robot.Now(), 0.02);
  robot.AdvanceTo(1.0);
  ASSERT_EQ(robot.Read(out), hal::Status::kOk);
  ASSERT_EQ(out.imu.size(), 1u);
  EXPECT_EQ(out.imu[0].angular_velocity_radps[1], -0.028);
  EXPECT_EQ(robot.reads_delivered(), 3u);
}

TEST(ReplayRobot, KeepsTheNewestArmStateAndTheLastHealth) {
  ReplayRobot robot(Info());
  robot.Configure();
  robot.Activate();
  RecordedRead a = ReadAt(0.01, 0.01), b = ReadAt(0.02, 0.02);
  a.readings.arm = hal::ArmJointState{};
  a.readings.arm->t_s = 0.01;
  b.readings.devices[static_cast<int>(hal::Device::kLidar)] = {hal::DeviceHealth::kStale, "no sweep for 0.5 s"};
  robot.Push(a);
  robot.Push(b);
  robot.AdvanceTo(0.02);
  hal::Readings out;
  robot.Read(out);
  ASSERT_TRUE(out.arm.has_value());
  EXPECT_EQ(out.arm->t_s, 0.01);
  EXPECT_EQ(out.device(hal::Device::kLidar).health, hal::DeviceHealth::kStale);
  robot.AdvanceTo(0.03);   // nothing new: the health stays as last recorded
  robot.Read(out);
  EXPECT_FALSE(out.arm.has_value());
  EXPECT_EQ(out.device(hal::Device::kLidar).detail, "no sweep for 0.5 s");
}

TEST(ReplayRobot, RefusesReadsOutOfOrder) {
  ReplayRobot robot(Info());
  robot.Push(ReadAt(0.02, 0.02));
  EXPECT_THROW(robot.Push(ReadAt(0.01, 0.01)), std::invalid_argument);
}

TEST(ReplayRobot, LifecycleAndCommands) {
  ReplayRobot robot(Info());
  hal::Readings out;
  EXPECT_EQ(robot.Read(out), hal::Status::kNotConfigured);
  robot.Configure();
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{{1, 1, 1, 1}};
  EXPECT_EQ(robot.Write(c), hal::Status::kNotActive);
  robot.Activate();
  robot.AdvanceTo(0.5);
  EXPECT_EQ(robot.Write(c), hal::Status::kOk);
  c.wheels->velocity_radps[2] = 11.0;   // past the recorded limit
  EXPECT_EQ(robot.Write(c), hal::Status::kInvalidCommand);
  EXPECT_FALSE(robot.LastError().empty());
  ASSERT_EQ(robot.commands().size(), 3u);
  EXPECT_EQ(robot.commands()[1].t_s, 0.5);
  EXPECT_EQ(robot.commands()[2].status, hal::Status::kInvalidCommand);
}

TEST(ReplayRobot, LaserTriggersReturnTheRecordedIds) {
  ReplayRobot robot(Info());
  robot.Configure();
  robot.Activate();
  robot.PushTriggerId(7);
  robot.PushTriggerId(9);
  std::uint32_t id = 0;
  robot.TriggerLaserDistance(id);
  EXPECT_EQ(id, 7u);
  robot.TriggerLaserDistance(id);
  EXPECT_EQ(id, 9u);
  robot.TriggerLaserDistance(id);   // past the recording
  EXPECT_EQ(id, 10u);
}

}  // namespace
}  // namespace waco::replay
