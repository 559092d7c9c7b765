// The whole-body motion controller: the base's differential-drive feed-forward
// and slip integral (unit behaviour, then in the simulator: the integral removes
// most of the heading error of a turn that feed-forward alone leaves), the arm's
// inverse-dynamics torque control (in the simulator, against feedback alone), the
// torque limits, the position-mode pass-through and the YAML configuration.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <cstdio>

#include "support/fixtures.hpp"
#include "waco/common/base_geometry.hpp"
#include "waco/control/whole_body_controller.hpp"
#include "waco/sim/sim_robot.hpp"

namespace waco::control {
namespace {

common::BaseGeometry Geometry() { return common::BaseGeometryFromModel(test::Robot()); }

TEST(BaseController, FeedForwardIsTheDifferentialDriveModel) {
  const auto g = Geometry();
  BaseVelocityController c(g, {});
  const BaseVelocity d{0.3, 0.5};
  const auto ff = c.FeedForward(d);
  const auto expected = g.WheelVelocities(0.3, 0.5);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(ff.velocity_radps[i], expected[i]);
  // With the measurement equal to the desired velocity there is nothing to integrate.
  for (int k = 0; k < 100; ++k) {
    const auto cmd = c.Step(d, d, 0.01);
    for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(cmd.velocity_radps[i], expected[i]);
  }
  EXPECT_EQ(c.integral_v_mps(), 0.0);
  EXPECT_EQ(c.integral_omega_radps(), 0.0);
  // Left wheels turn backwards and right wheels forwards when turning left in place.
  const auto turn = c.FeedForward({0.0, 1.0});
  EXPECT_LT(turn.velocity_radps[0], 0.0);
  EXPECT_GT(turn.velocity_radps[1], 0.0);
  EXPECT_DOUBLE_EQ(turn.velocity_radps[0], turn.velocity_radps[2]);
}

TEST(BaseController, IntegratesTheVelocityErrorWithAntiWindup) {
  const auto g = Geometry();
  BaseControllerParams p;
  BaseVelocityController c(g, p);
  // The base turns at half the commanded rate: the integral grows at ki * error.
  const auto cmd = c.Step({0.0, 0.4}, {0.0, 0.2}, 0.01);
  EXPECT_NEAR(c.integral_omega_radps(), p.ki_omega_per_s * 0.2 * 0.01, 1e-15);
  const auto ff = c.FeedForward({0.0, 0.4 + p.ki_omega_per_s * 0.2 * 0.01});
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(cmd.velocity_radps[i], ff.velocity_radps[i], 1e-12);
  // A base that does not turn at all: the integral stops at its bound.
  for (int k = 0; k < 10000; ++k) c.Step({0.0, 0.4}, {0.0, 0.0}, 0.01);
  EXPECT_NEAR(c.integral_omega_radps(), p.max_integral_omega_radps, 1e-12);
  // Saturating the wheels freezes the integral instead of winding it up.
  BaseVelocityController s(g, p);
  for (int k = 0; k < 10000; ++k) {
    const auto w = s.Step({0.9, 0.0}, {0.0, 0.0}, 0.01);
    for (double x : w.velocity_radps) EXPECT_LE(std::abs(x), p.max_wheel_velocity_radps + 1e-12);
  }
  EXPECT_LE(0.9 + s.integral_v_mps(), p.max_wheel_velocity_radps * g.wheel_radius_m + 0.02);
  // Standing still clears the integrals.
  c.Step({0.0, 0.0}, {0.0, 0.1}, 0.01);
  EXPECT_EQ(c.integral_omega_radps(), 0.0);
}

std::unique_ptr<sim::SimRobot> MakeSim(double x, double y, double yaw) {
  sim::SimParams p;
  p.sensors.lidar_enabled = false;
  sim::StartPose start;
  start.x_m = x;
  start.y_m = y;
  start.yaw_rad = yaw;
  auto r = std::make_unique<sim::SimRobot>(test::Robot(), test::Drives(), test::HallWorld(), p, start, 5);
  EXPECT_EQ(r->Configure(), hal::Status::kOk);
  EXPECT_EQ(r->Activate(), hal::Status::kOk);
  return r;
}

struct TurnResult {
  double heading_error_rad = 0.0;   // desired minus actual heading at the end
  double mean_rate_ratio = 0.0;     // actual / desired yaw rate over the last second
  double speed_error_mps = 0.0;     // desired minus actual forward speed at the end
  double path_m = 0.0;              // length of the base's path
};

// Drives (v, w) for `seconds` with the base controller at 100 Hz, measured base
// velocities from ground truth (a stand-in for the estimator).
TurnResult RunManoeuvre(bool with_integral, double v, double w, double seconds) {
  auto r = MakeSim(12.0, 8.5, 0.0);
  BaseControllerParams p;
  if (!with_integral) p.ki_v_per_s = p.ki_omega_per_s = 0.0;
  BaseVelocityController c(Geometry(), p);
  const double yaw0 = common::YawOf(r->Truth().T_building_base.linear());
  double yaw_prev = yaw0, yaw_unwrapped = yaw0, yaw_at_last_second = yaw0;
  const int steps_per_tick = static_cast<int>(std::lround(0.01 / r->timestep_s()));
  const int ticks = static_cast<int>(std::lround(seconds / 0.01));
  BaseVelocity measured;
  double path = 0.0;
  Eigen::Vector3d p_prev = r->Truth().T_building_base.translation();
  for (int t = 0; t < ticks; ++t) {
    hal::Commands cmd;
    cmd.wheels = c.Step({v, w}, measured, 0.01);
    EXPECT_EQ(r->Write(cmd), hal::Status::kOk);
    for (int s = 0; s < steps_per_tick; ++s) r->Step();
    const auto g = r->Truth();
    measured = MeasuredBaseVelocity(g.T_building_base.linear(), g.v_building_base_mps, g.omega_building_base_radps);
    path += (g.T_building_base.translation() - p_prev).head<2>().norm();
    p_prev = g.T_building_base.translation();
    const double yaw = common::YawOf(g.T_building_base.linear());
    yaw_unwrapped += common::WrapAngle(yaw - yaw_prev);
    yaw_prev = yaw;
    if (t == ticks - 101) yaw_at_last_second = yaw_unwrapped;
  }
  TurnResult res;
  res.heading_error_rad = (yaw0 + w * seconds) - yaw_unwrapped;
  res.mean_rate_ratio = (yaw_unwrapped - yaw_at_last_second) / 1.0 / w;
  res.speed_error_mps = v - measured.v_mps;
  res.path_m = path;
  EXPECT_EQ(r->mujoco_warnings(), 0);
  return res;
}

TEST(BaseController, SlipIntegralReducesTheHeadingErrorOfATurnInSimulation) {
  const double w = 0.4, T = 5.0;
  const TurnResult ff = RunManoeuvre(false, 0.0, w, T);
  const TurnResult fi = RunManoeuvre(true, 0.0, w, T);
  std::printf("turn in place at %.2f rad/s for %.0f s: heading error feed-forward only %.3f rad (yaw rate %.0f%% of "
              "desired), with slip integral %.3f rad (%.0f%%)\n",
              w, T, ff.heading_error_rad, 100 * ff.mean_rate_ratio, fi.heading_error_rad, 100 * fi.mean_rate_ratio);
  EXPECT_GT(ff.heading_error_rad, 0.5) << "skid-steer slip: the two-wheel model overestimates the turn";
  EXPECT_LT(std::abs(fi.heading_error_rad), 0.25 * ff.heading_error_rad);
  EXPECT_NEAR(fi.mean_rate_ratio, 1.0, 0.05) << "the integral brings the yaw rate to the desired one";
}

TEST(BaseController, SlipIntegralOnAnArcInSimulation) {
  const double v = 0.2, w = 0.4, T = 5.0;
  const TurnResult ff = RunManoeuvre(false, v, w, T);
  const TurnResult fi = RunManoeuvre(true, v, w, T);
  std::printf("arc v %.2f m/s w %.2f rad/s for %.0f s: heading error feed-forward only %.3f rad, with slip integral "
              "%.3f rad; speed error %.3f / %.3f m/s; path %.2f / %.2f m\n",
              v, w, T, ff.heading_error_rad, fi.heading_error_rad, ff.speed_error_mps, fi.speed_error_mps, ff.path_m,
              fi.path_m);
  EXPECT_NEAR(fi.path_m, v * T, 0.1 * v * T);
  EXPECT_LT(std::abs(fi.heading_error_rad), 0.3 * std::abs(ff.heading_error_rad));
  EXPECT_LT(std::abs(fi.speed_error_mps), 0.02);
}

// The arm in torque mode follows a joint-velocity profile like the MPC's (integrated,
// differentiated, tracked by inverse dynamics + feedback) at 100 Hz from the hal's
// arm readings; feedback alone (no model) sags and lags under gravity.
struct ArmRun {
  double max_error_rad = 0.0;
  double rms_error_rad = 0.0;
  double max_torque_ratio = 0.0;     // |tau| / limit over the run
  double max_velocity_ratio = 0.0;   // true |dq| / velocity limit, every physics step
  int max_velocity_joint = -1;
  double max_velocity_t_s = 0.0;
};

// The sinusoidal joint rates of the tracking test (rad/s, within 36/48 deg/s).
hal::ArmVector Sines(double time) {
  const double amp[6] = {0.4, 0.3, 0.35, 0.5, 0.5, 0.6};
  hal::ArmVector dq{};
  for (int j = 0; j < 6; ++j) dq[j] = amp[j] * std::sin(2 * M_PI * 0.25 * time + j);
  return dq;
}

ArmRun RunArm(bool with_model, const std::function<hal::ArmVector(double)>& rates = Sines) {
  auto r = MakeSim(12.0, 8.5, 0.0);
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  ArmTorqueController c(dyn, {});
  hal::Readings rd;
  const int steps_per_tick = static_cast<int>(std::lround(0.01 / r->timestep_s()));
  for (int s = 0; s < steps_per_tick; ++s) r->Step();   // one arm-state period (100 Hz)
  r->Read(rd);
  EXPECT_TRUE(rd.arm.has_value());
  hal::ArmJointState state = *rd.arm;
  ArmRun out;
  double sum2 = 0.0;
  int n = 0;
  const int ticks = 400;
  for (int t = 0; t < ticks; ++t) {
    hal::ArmCommand cmd = c.Step(state, rates(t * 0.01), 0.01);
    if (!with_model)
      for (int j = 0; j < 6; ++j)
        cmd.torque_Nm[j] = std::clamp(c.tau_feedback()[j], -dyn.effort_limit()[j], dyn.effort_limit()[j]);
    for (int j = 0; j < 6; ++j) out.max_torque_ratio = std::max(out.max_torque_ratio, std::abs(cmd.torque_Nm[j]) / dyn.effort_limit()[j]);
    hal::Commands cc;
    cc.arm = cmd;
    EXPECT_EQ(r->Write(cc), hal::Status::kOk);
    for (int s = 0; s < steps_per_tick; ++s) {
      r->Step();
      const auto g = r->Truth();
      for (int j = 0; j < 6; ++j) {
        const double ratio = std::abs(g.arm_dq_radps[j]) / dyn.velocity_limit()[j];
        if (ratio <= out.max_velocity_ratio) continue;
        out.max_velocity_ratio = ratio;
        out.max_velocity_joint = j + 1;
        out.max_velocity_t_s = g.t_s;
      }
    }
    r->Read(rd);
    if (rd.arm) state = *rd.arm;
    const auto g = r->Truth();
    EXPECT_FALSE(g.arm_position_mode);
    for (int j = 0; j < 6; ++j) {
      const double e = c.q_ref()[j] - g.arm_q_rad[j];
      if (t > 20) {
        out.max_error_rad = std::max(out.max_error_rad, std::abs(e));
        sum2 += e * e;
        ++n;
      }
    }
  }
  out.rms_error_rad = std::sqrt(sum2 / n);
  EXPECT_EQ(r->mujoco_warnings(), 0);
  return out;
}

TEST(ArmController, InverseDynamicsTorqueControlTracksInSimulation) {
  const ArmRun id = RunArm(true);
  const ArmRun fb = RunArm(false);
  std::printf("arm torque tracking at 100 Hz: ID + feedback max %.4f rad rms %.4f rad (max |tau|/limit %.2f); "
              "feedback only max %.4f rad rms %.4f rad\n",
              id.max_error_rad, id.rms_error_rad, id.max_torque_ratio, fb.max_error_rad, fb.rms_error_rad);
  EXPECT_LT(id.max_error_rad, 0.01);
  EXPECT_LT(id.rms_error_rad, 0.004);
  EXPECT_LT(id.rms_error_rad, 0.3 * fb.rms_error_rad);
  EXPECT_LE(id.max_torque_ratio, 1.0 + 1e-12);
}

// The continuous joints (j1, j4, j5, j6) commanded at their velocity limits, both
// ways (the slew limit ramps them; j2 and j3 hold, away from their position
// limits and the base): the feedback that closes the friction lag would push a joint past the
// limit; the velocity guard keeps the true rate within the limit plus one physics
// step at the slew acceleration (the tolerance the mission's limit count uses).
TEST(ArmController, JointsCommandedAtTheirVelocityLimitsStayWithinThem) {
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  const auto at_limit = [&](double time) {
    hal::ArmVector dq{};
    const double sign = time < 2.0 ? 1.0 : -1.0;
    for (int j : {0, 3, 4, 5}) dq[j] = sign * dyn.velocity_limit()[j];
    return dq;
  };
  const ArmRun run = RunArm(true, at_limit);
  const double tolerance_radps = ArmControllerParams{}.max_accel_radps2 * 0.002;
  std::printf("joints at their velocity limits: true |dq| / limit at most %.4f (j%d at %.3f s)\n",
              run.max_velocity_ratio, run.max_velocity_joint, run.max_velocity_t_s);
  EXPECT_LE(run.max_velocity_ratio, 1.0 + tolerance_radps / dyn.velocity_limit().maxCoeff());
  EXPECT_GT(run.max_velocity_ratio, 0.9);   // it did drive at the limit
}

TEST(ArmController, ClampsToTheTorqueLimits) {
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  ArmControllerParams p;
  p.torque_limit_scale = 0.5;
  ArmTorqueController c(dyn, p);
  hal::ArmJointState s;
  s.position_rad = {1.8, 2.8, 0.75, 4.6, 4.5, 5.0};
  c.Reset(s.position_rad);
  // A violent velocity step: huge acceleration reference and feedback.
  hal::ArmVector dq;
  dq.fill(10.0);
  s.velocity_radps.fill(-5.0);
  const hal::ArmCommand cmd = c.Step(s, dq, 0.01);
  EXPECT_EQ(cmd.mode, hal::ArmMode::kTorque);
  EXPECT_TRUE(c.saturated());
  for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(cmd.torque_Nm[j]), 0.5 * dyn.effort_limit()[j] + 1e-12);
  // The position reference does not run away from the measured position.
  for (int k = 0; k < 100; ++k) c.Step(s, dq, 0.01);
  for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(c.q_ref()[j] - s.position_rad[j]), p.max_tracking_error_rad + 1e-12);
}

TEST(ArmController, AVelocityStepIsSlewedAtTheAccelerationLimit) {
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  ArmControllerParams p;
  p.max_accel_radps2 = 2.0;
  ArmTorqueController c(dyn, p);
  hal::ArmJointState s;
  s.position_rad = {1.8, 2.8, 0.75, 4.6, 4.5, 5.0};
  c.Reset(s.position_rad);
  hal::ArmVector dq;
  dq.fill(0.5);   // a step the MPC may ask for; the joints would overshoot it
  for (int k = 1; k <= 40; ++k) {
    s.position_rad = ToArray(c.q_ref());
    c.Step(s, dq, 0.01);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(c.dq_ref()[j], std::min(0.5, 2.0 * 0.01 * k), 1e-12) << "step " << k;
  }
}

TEST(ArmController, IntegratesAndDifferentiatesTheVelocityReference) {
  const ArmDynamics dyn(test::Robot(), test::Drives().arm.reflected_inertia_kgm2);
  ArmTorqueController c(dyn, {});
  hal::ArmJointState s;
  s.position_rad = {1.8, 2.8, 0.75, 4.6, 4.5, 5.0};
  c.Reset(s.position_rad);
  // A constant acceleration of 0.2 rad/s^2: the filtered acceleration settles to it.
  double v = 0.0;
  for (int k = 0; k < 200; ++k) {
    v += 0.2 * 0.01;
    hal::ArmVector dq;
    dq.fill(v);
    s.position_rad = ToArray(c.q_ref());   // perfect tracking
    c.Step(s, dq, 0.01);
  }
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(c.ddq_ref()[j], 0.2, 1e-6);
    EXPECT_NEAR(c.dq_ref()[j], v, 1e-12);
  }
}

TEST(WholeBodyController, PositionModePassesJointPositionsThrough) {
  auto params = LoadControlParamsFile(DefaultControlConfigPath());
  params.arm_mode = ArmMode::kPosition;
  params.arm.max_accel_radps2 = 1e6;   // no slew limit: the reference passes through in one step
  WholeBodyController c(test::Robot(), params);
  WholeBodyMeasurement m;
  m.arm.position_rad = {1.8, 2.8, 0.75, 4.6, 4.5, 5.0};
  WholeBodyReference ref;
  ref.base = {0.2, 0.1};
  m.base = ref.base;   // no velocity error: the wheels get the feed-forward alone
  ref.dq_radps = {0.1, -0.1, 0.2, 0.0, 0.3, -0.2};
  const hal::Commands cmd = c.Step(ref, m, 0.01);
  ASSERT_TRUE(cmd.arm && cmd.wheels);
  EXPECT_EQ(cmd.arm->mode, hal::ArmMode::kJointPosition);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(cmd.arm->position_rad[j], m.arm.position_rad[j] + 0.01 * ref.dq_radps[j], 1e-12);
    EXPECT_DOUBLE_EQ(cmd.arm->velocity_radps[j], ref.dq_radps[j]);
  }
  const auto ff = common::BaseGeometryFromModel(test::Robot()).WheelVelocities(0.2, 0.1);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(cmd.wheels->velocity_radps[i], ff[i], 1e-12);
  const hal::Commands hold = c.HoldPosition(m.arm.position_rad);
  EXPECT_EQ(hold.arm->mode, hal::ArmMode::kJointPosition);
  EXPECT_EQ(hold.arm->position_rad, m.arm.position_rad);
  for (double w : hold.wheels->velocity_radps) EXPECT_EQ(w, 0.0);
}

TEST(WholeBodyController, ConfigurationLoadsAndRejectsUnknownKeys) {
  const auto p = LoadControlParamsFile(DefaultControlConfigPath());
  EXPECT_EQ(p.arm_mode, ArmMode::kTorque);
  EXPECT_DOUBLE_EQ(p.base.ki_omega_per_s, BaseControllerParams{}.ki_omega_per_s);
  EXPECT_EQ(p.arm.kp_Nm_per_rad, ArmControllerParams{}.kp_Nm_per_rad);
  const YAML::Node bad = YAML::Load("base: {ki_omega_per_s: 1.0, ki_yaw: 2.0}");
  try {
    LoadControlParams(bad, {"inline.yaml", ""});
    FAIL() << "unknown key accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("base.ki_yaw"), std::string::npos) << e.what();
  }
  const YAML::Node neg = YAML::Load("arm: {accel_filter_cutoff_hz: -1}");
  EXPECT_THROW(LoadControlParams(neg, {"inline.yaml", ""}), common::ConfigError);
  const YAML::Node mode = YAML::Load("arm_mode: velocity");
  EXPECT_THROW(LoadControlParams(mode, {"inline.yaml", ""}), common::ConfigError);
}

}  // namespace
}  // namespace waco::control
