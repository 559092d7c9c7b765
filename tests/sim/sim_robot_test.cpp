// The simulated robot behind hal::RobotInterface: standing, driving, turning with
// skid-steer slip, the arm firmware modes and limits, ground-truth contacts,
// injected dropouts and faults (a laser head without returns, an arm joint
// without torque) and command validation.

#include "waco/sim/sim_robot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/fixtures.hpp"
#include "waco/common/base_geometry.hpp"

namespace waco::sim {
namespace {

// These tests write a command once and step: the drives' command watchdog
// (tested on its own below) is off unless a test turns it on.
SimParams NoWatchdog() {
  SimParams p;
  p.command_timeout_s = 0.0;
  return p;
}

std::unique_ptr<SimRobot> MakeRobot(double x, double y, double yaw, SimParams params = NoWatchdog(),
                                    std::uint64_t seed = 7) {
  StartPose start;
  start.x_m = x;
  start.y_m = y;
  start.yaw_rad = yaw;
  auto r = std::make_unique<SimRobot>(test::Robot(), test::Drives(), test::HallWorld(), params, start, seed);
  EXPECT_EQ(r->Configure(), hal::Status::kOk);
  EXPECT_EQ(r->Activate(), hal::Status::kOk);
  return r;
}

void Drive(SimRobot& r, double v, double w, double seconds, hal::Readings* all = nullptr) {
  const auto base = common::BaseGeometryFromModel(test::Robot());
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{base.WheelVelocities(v, w)};
  EXPECT_EQ(r.Write(c), hal::Status::kOk);
  const int steps = static_cast<int>(std::lround(seconds / r.timestep_s()));
  hal::Readings rd;
  for (int i = 0; i < steps; ++i) {
    r.Step();
    if (all && i % 50 == 49) {
      r.Read(rd);
      all->imu.insert(all->imu.end(), rd.imu.begin(), rd.imu.end());
      all->wheel_encoders.insert(all->wheel_encoders.end(), rd.wheel_encoders.begin(), rd.wheel_encoders.end());
      for (auto& s : rd.lidar_scans) all->lidar_scans.push_back(std::move(s));
      all->laser_distances.insert(all->laser_distances.end(), rd.laser_distances.begin(), rd.laser_distances.end());
      if (rd.arm) all->arm = rd.arm;
    }
  }
}

TEST(SimRobot, StandsStillAndReportsEveryStream) {
  auto r = MakeRobot(5.0, 3.0, 0.0);
  const GroundTruth g0 = r->Truth();
  hal::Readings all;
  Drive(*r, 0, 0, 2.0, &all);
  const GroundTruth g1 = r->Truth();
  EXPECT_LT((g1.T_building_base.translation() - g0.T_building_base.translation()).norm(), 1e-3);
  EXPECT_NEAR(g1.T_building_base.translation().z(), 0.0, 0.01);
  EXPECT_EQ(r->mujoco_warnings(), 0);
  EXPECT_TRUE(r->contacts().empty());
  EXPECT_EQ(all.imu.size(), 500u);            // 250 Hz
  EXPECT_EQ(all.wheel_encoders.size(), 200u); // 100 Hz
  EXPECT_EQ(all.lidar_scans.size(), 20u);     // 10 Hz; the 20th sweep ends 21 us before 2 s
  ASSERT_TRUE(all.arm.has_value());
  for (int i = 0; i < 4; ++i)   // the wheels only settle by a fraction of a tick
    EXPECT_LE(std::abs(all.wheel_encoders.front().ticks[i] - all.wheel_encoders.back().ticks[i]), 1);
}

// At rest and level the IMU reads gravity along +z and no rotation, within its
// noise and turn-on bias.
TEST(SimRobot, ImuAtRestReadsGravity) {
  auto r = MakeRobot(5.0, 3.0, 0.4);
  hal::Readings all;
  Drive(*r, 0, 0, 4.0, &all);
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), f = Eigen::Vector3d::Zero();
  for (const auto& s : all.imu) {
    w += Eigen::Vector3d(s.angular_velocity_radps.data());
    f += Eigen::Vector3d(s.specific_force_mps2.data());
  }
  w /= all.imu.size();
  f /= all.imu.size();
  const ImuParams p;
  EXPECT_LT(w.norm(), 4 * p.gyro_bias_initial_sigma_radps + 1e-4);
  EXPECT_NEAR(f.z(), 9.81, 4 * p.accel_bias_initial_sigma_mps2 + 1e-3);
  EXPECT_LT(f.head<2>().norm(), 4 * p.accel_bias_initial_sigma_mps2 + 1e-3);
}

// Driving straight: the encoder counts are the true wheel rotation, and the
// distance travelled is close to wheel rotation times radius.
TEST(SimRobot, EncodersFollowWheelMotion) {
  auto r = MakeRobot(3.0, 14.5, 0.0);   // a free lane along the north wall
  hal::Readings all;
  Drive(*r, 0.5, 0.0, 4.0, &all);
  Drive(*r, 0.0, 0.0, 1.0, &all);
  const GroundTruth g = r->Truth();
  const auto& last = all.wheel_encoders.back();
  const double ticks = 4096.0;
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(static_cast<double>(last.ticks[i]), g.wheel_angle_rad[i] / (2 * M_PI) * ticks, 1.0);
  const double wheel_dist = 0.25 * (last.ticks[0] + last.ticks[1] + last.ticks[2] + last.ticks[3]) / ticks * 2 * M_PI * 0.165;
  const double true_dist = (g.T_building_base.translation() - Eigen::Vector3d(3.0, 14.5, 0)).head<2>().norm();
  EXPECT_NEAR(true_dist, 1.8, 0.25);   // ~0.5 m/s over 4 s, with acceleration
  EXPECT_NEAR(wheel_dist, true_dist, 0.03 * true_dist);
}

// Skid-steer: turning in place, the wheels slip sideways, so the base turns
// slower than a two-wheel differential-drive model of the wheel speeds predicts.
TEST(SimRobot, SkidSteerSlipsWhenTurning) {
  auto r = MakeRobot(12.0, 8.5, 0.0);
  Drive(*r, 0.0, 0.8, 1.0);   // spin up
  const double yaw0 = common::YawOf(r->Truth().T_building_base.linear());
  // Step by hand to watch the wheel contacts: a skid-steer base that hops while
  // turning (a classic contact-tuning artefact) loses wheel contact.
  const mjModel* m = r->physics().model();
  const mjData* d = r->physics().data();
  int steps_missing_contact = 0;
  const int steps = 1000;
  const int accel = r->physics().SensorAdr("imu_accel");
  double az = 0, az2 = 0;
  for (int i = 0; i < steps; ++i) {
    r->Step();
    az += d->sensordata[accel + 2];
    az2 += d->sensordata[accel + 2] * d->sensordata[accel + 2];
    int wheel_contacts = 0;
    for (int c = 0; c < d->ncon; ++c) {
      const std::string b1 = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[d->contact[c].geom1]) ?: "";
      const std::string b2 = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[d->contact[c].geom2]) ?: "";
      if (b1.rfind("wheel_", 0) == 0 || b2.rfind("wheel_", 0) == 0) ++wheel_contacts;
    }
    if (wheel_contacts < 4) ++steps_missing_contact;
  }
  EXPECT_LT(steps_missing_contact, steps / 100) << "wheels leave the floor while turning";
  const double az_rms = std::sqrt(std::max(0.0, az2 / steps - (az / steps) * (az / steps)));
  EXPECT_LT(az_rms, 0.2) << "the base chatters vertically while turning";
  const GroundTruth g = r->Truth();
  const double yaw1 = common::YawOf(g.T_building_base.linear());
  const double actual = common::WrapAngle(yaw1 - yaw0) / 2.0;
  const auto base = common::BaseGeometryFromModel(test::Robot());
  const double wheel_right = 0.5 * (g.wheel_velocity_radps[1] + g.wheel_velocity_radps[3]);
  const double wheel_left = 0.5 * (g.wheel_velocity_radps[0] + g.wheel_velocity_radps[2]);
  const double kinematic = (wheel_right - wheel_left) * base.wheel_radius_m / base.track_m;
  EXPECT_NEAR(kinematic, 0.8, 0.08) << "the wheels track their set-points";
  EXPECT_GT(actual, 0.2 * kinematic);
  EXPECT_LT(actual, 0.95 * kinematic) << "no slip: skid-steer contact is not modelled";
  EXPECT_LT(g.T_building_base.translation().head<2>().norm() - Eigen::Vector2d(12.0, 8.5).norm(), 0.2);
  EXPECT_EQ(r->mujoco_warnings(), 0);
}

TEST(SimRobot, WheelVelocityIsLimited) {
  auto r = MakeRobot(3.0, 14.5, 0.0);
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{{50.0, 50.0, 50.0, 50.0}};
  r->Write(c);
  for (int i = 0; i < 1000; ++i) r->Step();
  for (double w : r->Truth().wheel_velocity_radps) EXPECT_LE(w, test::Drives().wheels.max_velocity_radps * 1.02);
}

TEST(SimRobot, ArmPositionModeReachesTargetWithinVelocityLimits) {
  auto r = MakeRobot(12.0, 8.5, 0.0);
  const auto q0 = r->Truth().arm_q_rad;
  hal::ArmCommand arm;
  arm.mode = hal::ArmMode::kJointPosition;
  arm.position_rad = {q0[0] + 1.0, q0[1] - 0.5, q0[2] + 0.6, q0[3] - 1.0, q0[4] + 0.8, q0[5] - 1.2};
  hal::Commands c;
  c.arm = arm;
  ASSERT_EQ(r->Write(c), hal::Status::kOk);
  double max_ratio = 0.0;
  const auto& robot = test::Robot();
  for (int i = 0; i < 2500; ++i) {
    r->Step();
    const auto g = r->Truth();
    for (int j = 0; j < 6; ++j) {
      const double lim = robot.joints()[robot.JointIndex("j" + std::to_string(j + 1))].velocity_limit;
      max_ratio = std::max(max_ratio, std::abs(g.arm_dq_radps[j]) / lim);
    }
  }
  const auto g = r->Truth();
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(g.arm_q_rad[j], arm.position_rad[j], 2e-3) << "joint " << j + 1;
  EXPECT_LT(max_ratio, 1.10);
  EXPECT_GT(max_ratio, 0.9) << "a 1.2 rad move in 5 s should run at the velocity limit";
}

// Torque mode up to the Jaco's limits; beyond them the command is refused
// (hal ValidateCommand) and the previous one stays in force.
TEST(SimRobot, ArmTorqueModeTakesTheJacoLimitsAndRefusesMore) {
  auto r = MakeRobot(12.0, 8.5, 0.0);
  const double limits[6] = {40, 80, 40, 20, 20, 20};
  hal::ArmCommand arm;
  arm.mode = hal::ArmMode::kTorque;
  arm.torque_Nm = {40, -80, 40, 20, -20, 20};
  hal::Commands c;
  c.arm = arm;
  ASSERT_EQ(r->Write(c), hal::Status::kOk);
  r->Step();
  auto g = r->Truth();
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(std::abs(g.arm_tau_Nm[j]), limits[j], 1e-9);
  EXPECT_FALSE(g.arm_position_mode);
  c.arm->torque_Nm = {100, -200, 100, 50, -50, 50};
  EXPECT_EQ(r->Write(c), hal::Status::kInvalidCommand);
  EXPECT_NE(r->LastError().find("arm.torque_Nm[0] = 100 is outside [-40, 40]"), std::string::npos) << r->LastError();
  r->Step();
  g = r->Truth();
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(std::abs(g.arm_tau_Nm[j]), limits[j], 1e-9) << "the previous command stays";
}

TEST(SimRobot, RejectsNonFiniteCommands) {
  auto r = MakeRobot(5.0, 3.0, 0.0);
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{{0.0, std::nan(""), 0.0, 0.0}};
  EXPECT_EQ(r->Write(c), hal::Status::kInvalidCommand);
  EXPECT_NE(r->LastError().find("wheels.velocity_radps[1]"), std::string::npos) << r->LastError();
}

TEST(SimRobot, DrivingIntoAWallIsAGroundTruthContact) {
  auto r = MakeRobot(10.0, 1.0, -M_PI / 2);   // facing the south wall, 1 m away
  Drive(*r, 0.4, 0.0, 4.0);
  ASSERT_FALSE(r->contacts().empty());
  EXPECT_EQ(r->contacts().front().world_geom.rfind("w_wall_south", 0), 0u) << r->contacts().front().world_geom;
}

TEST(SimRobot, InjectedLidarDropoutDeliversNoScans) {
  SimParams p = NoWatchdog();
  p.sensors.lidar.dropouts_s = {{0.5, 1.5}};
  auto r = MakeRobot(5.0, 3.0, 0.0, p);
  hal::Readings all;
  Drive(*r, 0.0, 0.0, 2.0, &all);
  for (const auto& s : all.lidar_scans) EXPECT_FALSE(s.t_start_s >= 0.5 && s.t_start_s < 1.5) << s.t_start_s;
  EXPECT_EQ(all.lidar_scans.size(), 10u);   // 20 sweeps, the 10 starting in [0.5, 1.5) dropped
}

TEST(SimRobot, LaserReadingArrivesAfterLatencyWithItsTriggerId) {
  auto r = MakeRobot(5.0, 3.0, 0.0);
  std::uint32_t first = 0, second = 0;
  ASSERT_EQ(r->TriggerLaserDistance(first), hal::Status::kOk);
  const double t_trigger = r->Now();
  r->Step();
  ASSERT_EQ(r->TriggerLaserDistance(second), hal::Status::kOk);
  EXPECT_EQ(second, first + 1);
  hal::Readings rd;
  std::vector<hal::LaserDistanceReading> got;
  double t_arrival = -1;
  for (int i = 0; i < 50 && got.size() < 2; ++i) {
    r->Step();
    r->Read(rd);
    for (const auto& x : rd.laser_distances) {
      if (got.empty()) t_arrival = rd.t_s;
      got.push_back(x);
    }
  }
  EXPECT_NEAR(t_arrival - t_trigger, LaserDistanceParams{}.latency_s, 1e-9);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].trigger_id, first);
  EXPECT_EQ(got[1].trigger_id, second);
  EXPECT_DOUBLE_EQ(got[0].t_arrival_s, t_arrival);
}

// Every triggered reading of `r` over `seconds`, one trigger every 0.1 s.
std::vector<hal::LaserDistanceReading> TriggerFor(SimRobot& r, double seconds) {
  std::vector<hal::LaserDistanceReading> got;
  hal::Readings rd;
  const int steps = static_cast<int>(std::lround(seconds / r.timestep_s()));
  const int every = static_cast<int>(std::lround(0.1 / r.timestep_s()));
  for (int i = 0; i < steps; ++i) {
    std::uint32_t id = 0;
    if (i % every == 0) EXPECT_EQ(r.TriggerLaserDistance(id), hal::Status::kOk);
    r.Step();
    r.Read(rd);
    got.insert(got.end(), rd.laser_distances.begin(), rd.laser_distances.end());
  }
  return got;
}

TEST(SimRobot, InjectedNoReturnWindowAnswersEveryTriggerWithoutAReturn) {
  // Facing the south wall 1 m away: the head's beams return outside the window.
  SimParams p = NoWatchdog();
  p.sensors.laser_distance.no_return_s = {{0.5, 1.0}};
  auto r = MakeRobot(10.0, 1.0, -M_PI / 2, p);
  const auto got = TriggerFor(*r, 1.5);
  ASSERT_EQ(got.size(), 15u) << "the readings still arrive (a status, not a dropout)";
  int returns_outside = 0;
  for (const auto& x : got) {
    const bool inside = x.t_s >= 0.5 && x.t_s < 1.0;
    for (const auto& range : x.range_m) {
      if (inside) EXPECT_FALSE(range.has_value()) << "t " << x.t_s;
      returns_outside += !inside && range.has_value();
    }
  }
  EXPECT_GT(returns_outside, 0) << "outside the window the head measures";
}

TEST(SimRobot, InjectedArmTorqueFaultDeliversNoTorqueFromItsTime) {
  SimParams p = NoWatchdog();
  p.faults.arm_torque = {1, 0.1, 0.0};   // j2 from 0.1 s
  auto r = MakeRobot(12.0, 8.5, 0.0, p);
  hal::Commands c;
  c.arm = hal::ArmCommand{};
  c.arm->mode = hal::ArmMode::kTorque;
  c.arm->torque_Nm = {5, 30, 5, 2, 2, 2};
  ASSERT_EQ(r->Write(c), hal::Status::kOk);
  r->Step();
  EXPECT_NEAR(r->Truth().arm_tau_Nm[1], 30.0, 1e-9) << "before the fault";
  while (r->Now() < 0.1 + 1e-9) r->Step();
  r->Step();
  const GroundTruth g = r->Truth();
  EXPECT_EQ(g.arm_tau_Nm[1], 0.0) << "j2 delivers nothing";
  for (int j : {0, 2, 3, 4, 5}) EXPECT_NEAR(g.arm_tau_Nm[j], c.arm->torque_Nm[j], 1e-9) << "joint " << j + 1;
  // In joint-position mode too (the firmware's own loop drives the same actuator).
  c.arm->mode = hal::ArmMode::kJointPosition;
  c.arm->position_rad = g.arm_q_rad;
  c.arm->position_rad[1] += 0.3;
  ASSERT_EQ(r->Write(c), hal::Status::kOk);
  for (int i = 0; i < 50; ++i) r->Step();
  EXPECT_EQ(r->Truth().arm_tau_Nm[1], 0.0);
}

TEST(SimRobot, FaultParamsAreValidated) {
  SimParams p = NoWatchdog();
  p.faults.arm_torque.joint = 6;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p.faults.arm_torque = {0, 1.0, 1.0};
  EXPECT_THROW(p.Validate(), std::invalid_argument) << "a scale of 1 is no fault";
  p.faults.arm_torque = {0, -1.0, 0.0};
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p.faults.arm_torque = {};
  p.sensors.laser_distance.no_return_s = {{2.0, 1.0}};
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(SimRobot, CommandWatchdogStopsTheWheelsAndSaysSo) {
  SimParams p;   // the default watchdog
  ASSERT_GT(p.command_timeout_s, 0.0);
  auto r = MakeRobot(5.0, 3.0, 0.0, p);
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{{3.0, 3.0, 3.0, 3.0}};
  ASSERT_EQ(r->Write(c), hal::Status::kOk);
  hal::Readings rd;
  for (int i = 0; i < 40; ++i) r->Step();   // 0.08 s: still driving
  r->Read(rd);
  EXPECT_EQ(rd.device(hal::Device::kBase).health, hal::DeviceHealth::kOk);
  EXPECT_GT(r->Truth().wheel_velocity_radps[0], 1.0);
  for (int i = 0; i < 200; ++i) r->Step();   // 0.48 s: the watchdog stopped the wheels
  r->Read(rd);
  EXPECT_EQ(rd.device(hal::Device::kBase).health, hal::DeviceHealth::kHolding);
  EXPECT_NEAR(r->Truth().wheel_velocity_radps[0], 0.0, 0.2);
  ASSERT_EQ(r->Write(c), hal::Status::kOk);   // a fresh command: driving again
  r->Step();
  r->Read(rd);
  EXPECT_EQ(rd.device(hal::Device::kBase).health, hal::DeviceHealth::kOk);
}

TEST(SimRobot, RejectsCommandsBeyondTheUrdfAndDriveLimits) {
  auto r = MakeRobot(5.0, 3.0, 0.0);
  const hal::HardwareInfo info = r->Info();
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{};
  c.wheels->velocity_radps[2] = info.wheel_velocity_limit_radps * 1.01;
  EXPECT_EQ(r->Write(c), hal::Status::kInvalidCommand);
  EXPECT_NE(r->LastError().find("wheels.velocity_radps[2]"), std::string::npos);
  hal::Commands a;
  a.arm = hal::ArmCommand{};
  a.arm->mode = hal::ArmMode::kTorque;
  a.arm->torque_Nm[1] = info.arm_torque_limit_Nm[1] + 1.0;
  EXPECT_EQ(r->Write(a), hal::Status::kInvalidCommand);
  EXPECT_TRUE(std::isfinite(info.arm_torque_limit_Nm[1]));
}

TEST(SimRobot, LidarDropoutShowsAsStaleThenRecovers) {
  SimParams p = NoWatchdog();
  p.sensors.lidar.dropouts_s = {{0.5, 1.5}};
  auto r = MakeRobot(5.0, 3.0, 0.0, p);
  hal::Readings rd;
  bool stale_seen = false, ok_after = false;
  for (int i = 0; i < 1000; ++i) {   // 2 s
    r->Step();
    r->Read(rd);
    const auto h = rd.device(hal::Device::kLidar).health;
    if (r->Now() < 0.5) {
      EXPECT_EQ(h, hal::DeviceHealth::kOk) << r->Now();
    }
    if (h == hal::DeviceHealth::kStale) stale_seen = true;
    if (stale_seen && h == hal::DeviceHealth::kOk) ok_after = true;
  }
  EXPECT_TRUE(stale_seen);
  EXPECT_TRUE(ok_after);
}

TEST(SimRobot, SameSeedSameReadings) {
  auto a = MakeRobot(5.0, 3.0, 0.0, {}, 11);
  auto b = MakeRobot(5.0, 3.0, 0.0, {}, 11);
  hal::Readings ra, rb;
  Drive(*a, 0.3, 0.2, 1.0, &ra);
  Drive(*b, 0.3, 0.2, 1.0, &rb);
  ASSERT_EQ(ra.imu.size(), rb.imu.size());
  for (std::size_t i = 0; i < ra.imu.size(); ++i) EXPECT_EQ(ra.imu[i].specific_force_mps2, rb.imu[i].specific_force_mps2);
  ASSERT_EQ(ra.lidar_scans.size(), rb.lidar_scans.size());
  for (std::size_t i = 0; i < ra.lidar_scans.size(); ++i) {
    ASSERT_EQ(ra.lidar_scans[i].points.size(), rb.lidar_scans[i].points.size());
    for (std::size_t k = 0; k < ra.lidar_scans[i].points.size(); ++k)
      EXPECT_EQ(ra.lidar_scans[i].points[k].x_m, rb.lidar_scans[i].points[k].x_m);
  }
}

}  // namespace
}  // namespace waco::sim
