// HAL (the paper's Algorithm 1) and the head's self-calibration, on synthetic
// beams against the shipped hall and an analytic room.

#include "waco/fine_localization/hal.hpp"

#include <ceres/jet.h>
#include <algorithm>
#include <gtest/gtest.h>

#include "support/fixtures.hpp"
#include "waco/arm_motion/ik.hpp"
#include "waco/fine_localization/calibration.hpp"
#include "waco/fine_localization/hal_poses.hpp"
#include "waco/sim/sensors/laser_distance_model.hpp"

namespace waco::fine_localization {
namespace {

// The robot at a hall reference point, the head at its HAL poses, beams
// measured by the simulator's laser model against the as-built world.
struct HallStation {
  const sim::Site& site = test::HallSite();
  const common::RobotModel& robot = test::Robot();
  std::array<Eigen::Matrix3d, 3> R_flange_lds;
  common::Rigidd T_base_flange_guess;
  TaskGeometry task;
  common::Rigidd T_building_base;   // truth
  HallStation() {
    for (int i = 0; i < 3; ++i) R_flange_lds[i] = robot.FixedTransform("flange", "lds_" + std::to_string(i)).R;
    task.point_m = {1.7, 0.0, 1.0};
    task.wall_normal = {0, 1, 0};
    task.lateral_direction = {-1, 0, 0};
    T_building_base.R = common::RotZ(-M_PI / 2);
    T_building_base.p = {1.7, 0.9, 0.0};
  }
  // Beams from flange poses (building frame), measured with `lds` in `world`.
  std::vector<LaserMeasurement> Measure(const std::vector<common::Rigidd>& flange_poses, const sim::AsBuiltWorld& world,
                                        const sim::LaserDistanceModel& lds, common::Rng* rng,
                                        int skip_sensor = -1) const {
    std::vector<LaserMeasurement> out;
    for (std::size_t k = 0; k < flange_poses.size(); ++k) {
      const common::Rigidd T_base_flange = T_building_base.Inverse() * flange_poses[k];
      for (int s = 0; s < 3; ++s) {
        const common::Rigidd T_flange_lds = robot.FixedTransform("flange", "lds_" + std::to_string(s));
        LaserMeasurement m;
        m.T_base_lds = T_base_flange * T_flange_lds;
        m.sensor = s;
        m.pose_index = static_cast<int>(k);
        m.range_m = lds.Measure(s, common::ToIsometry(T_building_base * m.T_base_lds), 0.0, world, rng);
        if (s == skip_sensor) m.range_m.reset();
        out.push_back(m);
      }
    }
    return out;
  }
};

common::Rigidd Perturbed(const common::Rigidd& T, const Eigen::Vector3d& dp) {
  common::Rigidd out = T;
  out.p += dp;
  return out;
}

TEST(Hal, ResidualJacobianMatchesFiniteDifferences) {
  common::Rng rng(1);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Matrix3d R = common::RotZ(rng.Uniform(-3, 3));
    common::Rigidd T_base_lds;
    T_base_lds.R = common::ExpSO3<double>(Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()));
    T_base_lds.p = {rng.Uniform(0, 1), rng.Uniform(-0.5, 0.5), rng.Uniform(0.5, 1.2)};
    const Eigen::Vector3d n = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    const Eigen::Vector3d t_p(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(0, 3));
    const double p[3] = {rng.Uniform(0, 10), rng.Uniform(0, 10), 0.0};
    if (std::abs((R * T_base_lds.R.col(2)).dot(n)) < 0.2) continue;
    using J = ceres::Jet<double, 3>;
    const J pj[3] = {J(p[0], 0), J(p[1], 1), J(p[2], 2)};
    const J r = HighAccuracyLocalizer::Residual(pj, R, T_base_lds, 3.0, t_p, n);
    for (int a = 0; a < 3; ++a) {
      double pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
      pp[a] += 1e-6;
      pm[a] -= 1e-6;
      const double fd = (HighAccuracyLocalizer::Residual(pp, R, T_base_lds, 3.0, t_p, n) -
                         HighAccuracyLocalizer::Residual(pm, R, T_base_lds, 3.0, t_p, n)) / 2e-6;
      EXPECT_NEAR(r.v[a], fd, 1e-6);
    }
  }
}

// The acceptance: a 3 cm error recovered to under 1 mm with noiseless sensors.
TEST(Hal, RecoversThreeCentimetresToUnderAMillimetreWithNoiselessSensors) {
  HallStation s;
  const sim::AsBuiltWorld world(s.site, {}, 1);
  sim::LaserDistanceParams lp;
  lp.noise_sigma_m = 0.0;
  const sim::LaserDistanceModel lds(lp);
  // Concrete's 0.4 mm texture stays: it is the as-built surface.
  const auto beams = s.Measure(HalFlangePoses(s.task, HalPoseParams{}, s.R_flange_lds), world, lds, nullptr);
  HighAccuracyLocalizer hal(s.site.model, HalParams{});
  const HalResult r = hal.Localize(Perturbed(s.T_building_base, {0.02, -0.015, 0.015}), beams);
  ASSERT_EQ(r.status, HalStatus::kConverged) << r.message;
  EXPECT_LT((r.T_building_base.p - s.T_building_base.p).norm(), 0.001);
  EXPECT_EQ(r.beams.size(), 18u);
  EXPECT_GE(r.min_information, 1.5);
  EXPECT_LT(r.covariance.trace(), 1e-6);
}

TEST(Hal, RefusesWhenNoBeamConstrainsAnAxis) {
  HallStation s;
  const sim::AsBuiltWorld world(s.site, {}, 1);
  const sim::LaserDistanceModel lds(sim::LaserDistanceParams{});
  common::Rng rng(2);
  // The lateral sensor gives nothing (no reference wall in reach): x is free.
  const auto beams = s.Measure(HalFlangePoses(s.task, HalPoseParams{}, s.R_flange_lds), world, lds, &rng, 1);
  HighAccuracyLocalizer hal(s.site.model, HalParams{});
  const common::Rigidd guess = Perturbed(s.T_building_base, {0.03, 0.02, 0.0});
  const HalResult r = hal.Localize(guess, beams);
  EXPECT_EQ(r.status, HalStatus::kUnconstrained) << r.message;
  EXPECT_GT(std::abs(r.weakest_direction.x()), 0.99);
  EXPECT_LT((r.T_building_base.p - guess.p).norm(), 1e-12) << "no guess returned";
}

// One of the three beams hits an unmodelled pipe in front of the lateral wall.
TEST(Hal, ABeamOnAnUnmodelledPipeDoesNotSpoilTheResult) {
  HallStation s;
  sim::AsBuiltSpec spec;
  sim::StaticObject pipe;
  pipe.name = "pipe";
  pipe.shape = "cylinder";
  pipe.radius_m = 0.05;
  pipe.length_m = 3.0;
  pipe.position_m = {0.6, 0.35, 0.85};   // vertical, between the head and wall_west
  pipe.material = "metal";
  spec.objects.push_back(pipe);
  const sim::AsBuiltWorld world(s.site, spec, 1);
  const sim::LaserDistanceModel lds(sim::LaserDistanceParams{});
  common::Rng rng(3);
  const auto beams = s.Measure(HalFlangePoses(s.task, HalPoseParams{}, s.R_flange_lds), world, lds, &rng);
  HighAccuracyLocalizer hal(s.site.model, HalParams{});
  const HalResult r = hal.Localize(Perturbed(s.T_building_base, {0.03, -0.02, 0.01}), beams);
  ASSERT_EQ(r.status, HalStatus::kConverged) << r.message;
  int outliers = 0;
  for (const auto& b : r.beams) outliers += b.outlier;
  EXPECT_GE(outliers, 1) << "the pipe hit should be flagged";
  EXPECT_LT((r.T_building_base.p - s.T_building_base.p).norm(), 0.0015);
}

// Rough brick and a rotated side sensor leave residuals of several millimetres
// that no position explains. For the same beams the answer must not depend on
// where the search started (measured: 0.01 mm over 12 starts within 3 cm). What
// does move HAL's answer between runs is where the beams land: the poses are
// commanded from the estimated base, so its error shifts the spots on the brick.
TEST(Hal, TheAnswerOnRoughBrickDoesNotDependOnTheStart) {
  HallStation s;
  sim::AsBuiltSpec spec;
  sim::ComponentDeviation brick;
  brick.component = "wall_west";
  brick.material = "brick";
  spec.components.push_back(brick);
  const sim::AsBuiltWorld world(s.site, spec, 1);
  sim::LaserDistanceParams lp;
  lp.calibration_error[1].rotation_rad = {0.0, 0.4 * M_PI / 180.0, 0.0};
  const sim::LaserDistanceModel lds(lp);
  HalPoseParams pp;
  pp.yaw_offset_rad = 20.0 * M_PI / 180.0;
  common::Rng rng(11);
  const auto beams = s.Measure(HalFlangePoses(s.task, pp, s.R_flange_lds), world, lds, &rng);
  HighAccuracyLocalizer hal(s.site.model, HalParams{});
  common::Rng starts(12);
  std::vector<Eigen::Vector3d> results;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Vector3d dp(starts.Uniform(-0.03, 0.03), starts.Uniform(-0.03, 0.03), starts.Uniform(-0.01, 0.01));
    const HalResult r = hal.Localize(Perturbed(s.T_building_base, dp), beams);
    ASSERT_EQ(r.status, HalStatus::kConverged) << r.message;
    results.push_back(r.T_building_base.p);
  }
  double spread = 0.0;
  for (const auto& a : results)
    for (const auto& b : results) spread = std::max(spread, (a - b).norm());
  EXPECT_LT(spread, 2e-4) << "results from 12 starts within 3 cm differ by " << 1000 * spread << " mm";
  // The rotated sensor's bias stays (it is what self-calibration removes), but
  // no more than d tan(i) a (1.7 m, 20 deg, 0.4 deg: 4.3 mm) plus the brick's few mm.
  EXPECT_LT((results[0] - s.T_building_base.p).norm(), 0.009);   // measured 7.1 mm
}

// With the estimator's position as a prior, a floor that sits 8 mm above the
// model (a slab the model gets wrong, like the paper's inclined floor at C)
// moves HAL's base by only the slab's share: sigma_slab^-2 / (sigma_slab^-2 +
// sigma_prior^-2) of the 8 mm, the rest is reported as the floor's offset.
TEST(Hal, APriorSplitsARaisedFloorBetweenTheEstimateAndTheSlab) {
  HallStation s;
  sim::AsBuiltSpec spec;
  sim::ComponentDeviation raised;
  raised.component = "floor_main";
  raised.offset_m = {0.0, 0.0, 0.008};
  spec.components.push_back(raised);
  const sim::AsBuiltWorld world(s.site, spec, 1);
  sim::LaserDistanceParams lp;
  lp.noise_sigma_m = 0.0;
  const sim::LaserDistanceModel lds(lp);
  const auto beams = s.Measure(HalFlangePoses(s.task, HalPoseParams{}, s.R_flange_lds), world, lds, nullptr);
  const HalParams params;
  HighAccuracyLocalizer hal(s.site.model, params);
  const common::Rigidd guess = Perturbed(s.T_building_base, {0.002, -0.002, 0.001});

  const HalResult alone = hal.Localize(guess, beams);
  ASSERT_EQ(alone.status, HalStatus::kConverged) << alone.message;
  EXPECT_FALSE(alone.used_prior);
  EXPECT_NEAR(alone.T_building_base.p.z() - s.T_building_base.p.z(), -0.008, 0.0005) << "HAL alone takes the floor as modelled";
  ASSERT_EQ(alone.surfaces.size(), 3u);
  for (const auto& sf : alone.surfaces) {
    EXPECT_EQ(sf.beams, 6) << sf.component;
    EXPECT_EQ(sf.offset_m, 0.0) << sf.component;
  }

  const double sp = 0.003;   // the prior's sigma (= the floor HAL applies)
  const PositionPrior prior{s.T_building_base.p, sp * sp * Eigen::Matrix3d::Identity()};
  const HalResult fused = hal.Localize(guess, beams, prior);
  ASSERT_EQ(fused.status, HalStatus::kConverged) << fused.message;
  EXPECT_TRUE(fused.used_prior);
  EXPECT_FALSE(fused.prior_rejected);
  const double ws = 1.0 / std::pow(params.slab_tolerance_m, 2), wp = 1.0 / (sp * sp);
  const double expected_z = -0.008 * ws / (ws + wp);   // -2.1 mm
  const Eigen::Vector3d err = fused.T_building_base.p - s.T_building_base.p;
  EXPECT_NEAR(err.z(), expected_z, 0.0004);
  EXPECT_LT(err.head<2>().norm(), 0.0007) << "the walls are as modelled and agree with the prior";
  const auto floor = std::find_if(fused.surfaces.begin(), fused.surfaces.end(),
                                  [](const SurfaceOffset& sf) { return sf.component == "floor_main"; });
  ASSERT_NE(floor, fused.surfaces.end());
  EXPECT_NEAR(floor->offset_m, 0.008 + expected_z, 0.0005);
  EXPECT_DOUBLE_EQ(floor->tolerance_m, params.slab_tolerance_m);
  EXPECT_LT(fused.covariance(2, 2), alone.covariance(2, 2) + sp * sp) << "posterior no wider than the inputs";
}

// An estimate within the surfaces' tolerances is fused (the walls are trusted
// as much as their tolerance says, so an estimate 3 mm off moves HAL by half of
// it); one beyond them is rejected and HAL keeps the beams alone.
TEST(Hal, APriorBeyondTheTolerancesIsRejected) {
  HallStation s;
  const sim::AsBuiltWorld world(s.site, {}, 1);
  const sim::LaserDistanceModel lds(sim::LaserDistanceParams{});
  common::Rng rng(5);
  const auto beams = s.Measure(HalFlangePoses(s.task, HalPoseParams{}, s.R_flange_lds), world, lds, &rng);
  const HalParams params;
  HighAccuracyLocalizer hal(s.site.model, params);
  const common::Rigidd guess = Perturbed(s.T_building_base, {0.01, 0.01, 0.01});
  const HalResult alone = hal.Localize(guess, beams);
  ASSERT_EQ(alone.status, HalStatus::kConverged) << alone.message;
  const Eigen::Matrix3d cov = 1e-8 * Eigen::Matrix3d::Identity();   // over-confident: floored to prior_min_sigma_m

  const HalResult near = hal.Localize(guess, beams, PositionPrior{alone.T_building_base.p + Eigen::Vector3d(0.003, 0, 0), cov});
  ASSERT_EQ(near.status, HalStatus::kConverged) << near.message;
  EXPECT_TRUE(near.used_prior);
  const double ww = 1.0 / std::pow(params.wall_tolerance_m, 2), wp = 1.0 / std::pow(params.prior_min_sigma_m, 2);
  EXPECT_NEAR(near.T_building_base.p.x() - alone.T_building_base.p.x(), 0.003 * wp / (ww + wp), 0.0003);
  EXPECT_NEAR(near.T_building_base.p.y(), alone.T_building_base.p.y(), 0.0003);
  EXPECT_NEAR(near.T_building_base.p.z(), alone.T_building_base.p.z(), 0.0003);

  const HalResult far = hal.Localize(guess, beams, PositionPrior{alone.T_building_base.p + Eigen::Vector3d(0.02, 0, 0), cov});
  ASSERT_EQ(far.status, HalStatus::kConverged) << far.message;
  EXPECT_TRUE(far.prior_rejected);
  EXPECT_FALSE(far.used_prior);
  EXPECT_NE(far.message.find("prior rejected"), std::string::npos) << far.message;
  EXPECT_LT((far.T_building_base.p - alone.T_building_base.p).norm(), 1e-12);

  EXPECT_THROW(hal.Localize(guess, beams, PositionPrior{Eigen::Vector3d(NAN, 0, 0), cov}), std::invalid_argument);
}

TEST(Calibration, RecoversAnInjectedTiltAndOffset) {
  HallStation s;
  const sim::AsBuiltWorld world(s.site, {}, 1);
  sim::LaserDistanceParams lp;
  lp.calibration_error[1].rotation_rad = {0.0, 0.2 * M_PI / 180, 0.0};
  lp.calibration_error[2].rotation_rad = {-0.15 * M_PI / 180, 0.0, 0.0};
  lp.calibration_error[0].offset_m = {0.0, 0.0, 0.002};
  const sim::LaserDistanceModel lds(lp);
  common::Rng rng(4);
  HalPoseParams pp;
  pp.spread_m = 0.08;
  HeadCalibrator cal(s.site.model, CalibrationParams{});
  std::array<common::Rigidd, 3> T_flange_lds;
  for (int i = 0; i < 3; ++i) T_flange_lds[i] = s.robot.FixedTransform("flange", "lds_" + std::to_string(i));
  const auto candidates = CalibrationFlangePoses(s.task, pp, 1000, 1.0, s.R_flange_lds, rng);
  std::vector<common::Rigidd> poses;
  for (std::size_t k : cal.SelectInformativePoses(s.T_building_base, candidates, T_flange_lds, 60))
    poses.push_back(candidates[k]);
  ASSERT_EQ(poses.size(), 60u);
  const auto beams = s.Measure(poses, world, lds, &rng);
  const CalibrationResult r = cal.Calibrate(Perturbed(s.T_building_base, {0.01, -0.01, 0.0}), beams);
  ASSERT_TRUE(r.ok) << r.message;
  const auto& c1 = r.calibration.sensors[1];
  const auto& c2 = r.calibration.sensors[2];
  const auto& c0 = r.calibration.sensors[0];
  EXPECT_NEAR(c1.rotation_rad.y(), 0.2 * M_PI / 180, 3 * c1.rotation_sigma_rad.y() + 2e-4);
  EXPECT_NEAR(c2.rotation_rad.x(), -0.15 * M_PI / 180, 3 * c2.rotation_sigma_rad.x() + 2e-4);
  EXPECT_NEAR(c0.offset_m.z(), 0.002, 3 * c0.offset_sigma_m.z() + 3e-4);
  EXPECT_LT(c1.rotation_sigma_rad.y(), 1e-3);
  EXPECT_LT((r.T_building_base.p - s.T_building_base.p).norm(), 0.003);
  // Saved and loaded unchanged.
  const std::string path = testing::TempDir() + "/head_calibration.yaml";
  SaveHeadCalibration(r.calibration, path);
  const HeadCalibration back = LoadHeadCalibration(path);
  EXPECT_NEAR(back.sensors[1].rotation_rad.y(), c1.rotation_rad.y(), 1e-12);
  EXPECT_NEAR(back.sensors[0].offset_m.z(), c0.offset_m.z(), 1e-12);
}

TEST(HalPoses, HeadOrientationPointsTheBeamsAtWallSideAndFloor) {
  HallStation s;
  for (const auto& lateral : {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 0)}) {
    TaskGeometry t = s.task;
    t.lateral_direction = lateral;
    const Eigen::Matrix3d R = HeadOrientation(t, s.R_flange_lds);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    const Eigen::Vector3d b0 = R * s.R_flange_lds[0].col(2), b1 = R * s.R_flange_lds[1].col(2),
                          b2 = R * s.R_flange_lds[2].col(2);
    EXPECT_NEAR(b0.dot(-t.wall_normal), 1.0, 1e-12);
    // One side beam at the lateral reference, the other at the floor.
    EXPECT_NEAR(std::max(b1.dot(lateral), b2.dot(lateral)), 1.0, 1e-12);
    EXPECT_NEAR(std::max(-b1.z(), -b2.z()), 1.0, 1e-12);
  }
}

// Beams of `poses` (building frame) along the task's lateral direction that
// return in `world` (noiseless), and the mean turn of those beams toward the
// task wall (rad).
std::pair<int, double> LateralReturns(const HallStation& s, const std::vector<common::Rigidd>& poses,
                                      const sim::AsBuiltWorld& world, const sim::LaserDistanceModel& lds) {
  int returns = 0;
  double toward_sum = 0.0;
  for (const auto& m : s.Measure(poses, world, lds, nullptr)) {
    const Eigen::Vector3d d = (s.T_building_base * m.T_base_lds).R.col(2);
    if (d.dot(s.task.lateral_direction) < 0.9) continue;
    toward_sum += std::asin(std::clamp(d.dot(-s.task.wall_normal), -1.0, 1.0));
    returns += m.range_m.has_value();
  }
  return {returns, toward_sum / static_cast<double>(poses.size())};
}

TEST(HalPoses, AFarLateralReferenceKeepsEveryLateralBeamWithSymmetricPoses) {
  // Location B: the lateral reference (wall_east) 11.5 m away along wall B. The
  // default 0.1 rad of yaw turns half the lateral beams into wall B at grazing
  // incidence (no return); the checked poses scale that yaw down until the
  // model expects every beam back, and the simulator agrees.
  HallStation s;
  s.task.point_m = {12.5, 16.0, 1.0};
  s.task.wall_normal = {0, -1, 0};
  s.task.lateral_direction = {1, 0, 0};
  s.T_building_base.R = common::RotZ(M_PI / 2);
  s.T_building_base.p = {12.5, 15.1, 0.0};
  const auto world = test::HallWorld();
  const sim::LaserDistanceModel lds(sim::LaserDistanceParams{});
  const HighAccuracyLocalizer hal(s.site.model, HalParams{});
  const HalPoseParams pp;
  std::array<common::Rigidd, 3> T_flange_lds;
  for (int i = 0; i < 3; ++i) T_flange_lds[i] = s.robot.FixedTransform("flange", "lds_" + std::to_string(i));
  const auto usable = [&](const common::Rigidd& T_building_flange) {
    return hal.ExpectHeadUsable(T_building_flange, T_flange_lds, pp.max_beam_range_m, pp.incidence_margin_rad);
  };
  const auto plain = LateralReturns(s, HalFlangePoses(s.task, pp, s.R_flange_lds), *world, lds);
  EXPECT_LE(plain.first, pp.num_poses - 2) << "the unchecked scan loses lateral beams at B";

  const CheckedHalPoses checked = HalFlangePosesChecked(s.task, pp, s.R_flange_lds, usable);
  ASSERT_TRUE(checked.all_usable);
  RecordProperty("unchecked_lateral_returns", plain.first);
  RecordProperty("yaw_scale", std::to_string(checked.yaw_scale));
  EXPECT_LT(checked.yaw_scale, 1.0);
  EXPECT_GE(checked.yaw_scale, 0.1) << "still some yaw, so the beams meet different bricks";
  const auto kept = LateralReturns(s, checked.poses, *world, lds);
  EXPECT_EQ(kept.first, pp.num_poses);
  EXPECT_NEAR(kept.second, 0.0, 1e-9) << "symmetric about the nominal";
  // Their hit points still spread along wall_east.
  double y_min = 1e9, y_max = -1e9;
  for (const auto& m : s.Measure(checked.poses, *world, lds, nullptr)) {
    const common::Rigidd T = s.T_building_base * m.T_base_lds;
    if (T.R.col(2).dot(s.task.lateral_direction) < 0.9 || !m.range_m) continue;
    const double y = (T.p + *m.range_m * T.R.col(2)).y();
    y_min = std::min(y_min, y);
    y_max = std::max(y_max, y);
  }
  EXPECT_GT(y_max - y_min, 0.1);

  // At A (1.7 m) nothing needs scaling.
  HallStation a;
  EXPECT_EQ(HalFlangePosesChecked(a.task, pp, a.R_flange_lds, usable).yaw_scale, 1.0);
}

}  // namespace
}  // namespace waco::fine_localization
