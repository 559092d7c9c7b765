// ICP against the building model: recovery of a known offset on the shipped
// site, robustness to clutter, failure on a degenerate corridor, deskewing, the
// YAML pipeline.

#include "waco/localization/icp.hpp"

#include <gtest/gtest.h>


#include "support/fixtures.hpp"
#include "waco/localization/deskew.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"

namespace waco::localization {
namespace {

common::Rigidd Pose(double x, double y, double z, double yaw) {
  common::Rigidd T;
  T.R = common::RotZ(yaw);
  T.p << x, y, z;
  return T;
}

Eigen::Isometry3d Iso(const common::Rigidd& T) { return common::ToIsometry(T); }

const ModelMap& HallMap() {
  static const ModelMap map(test::HallSite().model, ModelMapParams{});
  return map;
}


std::vector<Eigen::Vector3f> Scan(const sim::AsBuiltWorld& world, const common::Rigidd& T, std::uint64_t seed) {
  sim::Vlp16Model lidar(sim::Vlp16Params{});
  common::Rng rng(seed);
  return RawPoints(lidar.Revolution(0.0, Iso(T), world, &rng));
}

double AngleOf(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

TEST(ModelMap, SamplesAreaUniformlyWithNormals) {
  const ModelMap& map = HallMap();
  const double area = test::HallSite().model.TotalArea();
  EXPECT_NEAR(static_cast<double>(map.size()), area * 100.0, 4.0 * std::sqrt(area * 100.0));
  for (std::size_t i = 0; i < map.size(); i += 997) EXPECT_NEAR(map.normals()[i].norm(), 1.0f, 1e-5f);
  std::uint32_t idx;
  float d2;
  ASSERT_TRUE(map.Nearest(Eigen::Vector3f(5.0f, 5.0f, 0.02f), idx, d2));
  EXPECT_LT(d2, 0.15f * 0.15f) << "the floor is sampled densely";
}

// The issue's acceptance: ICP recovers an offset of 0.3 m and 5 deg on the site.
TEST(Icp, RecoversKnownOffsetOnTheShippedSite) {
  const auto world = test::HallWorld();
  Icp icp(HallMap(), IcpParams{});
  for (const auto& truth : {Pose(4.0, 3.0, 1.1, 0.3), Pose(14.0, 12.0, 1.1, -2.0), Pose(20.0, 5.5, 1.1, 1.2)}) {
    const auto pts = icp.Filter(Scan(*world, truth, 5));
    common::Rigidd guess = truth;
    guess.p += Eigen::Vector3d(0.3 * std::cos(0.7), 0.3 * std::sin(0.7), 0.0);
    guess.R = common::RotZ(5.0 * M_PI / 180) * guess.R;
    const IcpResult r = icp.Align(pts, guess);
    ASSERT_TRUE(Usable(r.status)) << ToString(r.status);
    EXPECT_LT((r.T_building_lidar.p - truth.p).norm(), 0.01) << "at " << truth.p.transpose();
    EXPECT_LT(AngleOf(r.T_building_lidar.R.transpose() * truth.R), 0.1 * M_PI / 180);
    EXPECT_GT(r.inliers, 1000);
    // The reported covariance is consistent with the error it made (loosely).
    EXPECT_LT((r.covariance.bottomRightCorner<3, 3>().trace()), 1e-3);
  }
}

TEST(Icp, ClutterAndAPersonDoNotPullTheEstimate) {
  sim::AsBuiltSpec spec;
  for (int i = 0; i < 6; ++i) {
    sim::StaticObject box;
    box.name = "crate_" + std::to_string(i);
    box.size_m = {1.0, 0.8, 1.2};
    box.position_m = {3.0 + 1.5 * i, 5.0 + 0.7 * (i % 2), 0.6};
    spec.objects.push_back(box);
  }
  sim::DynamicObstacle person;
  person.name = "person";
  person.path = {{0.0, 6.0, 2.0, 0.0}};
  spec.dynamic_obstacles.push_back(person);
  const auto world = test::HallWorld(spec);
  Icp icp(HallMap(), IcpParams{});
  const common::Rigidd truth = Pose(5.0, 3.0, 1.1, 0.5);
  common::Rigidd guess = truth;
  guess.p += Eigen::Vector3d(0.1, -0.1, 0.0);
  const IcpResult r = icp.Align(icp.Filter(Scan(*world, truth, 6)), guess);
  ASSERT_TRUE(Usable(r.status)) << ToString(r.status);
  EXPECT_LT((r.T_building_lidar.p - truth.p).norm(), 0.015);
}

// A long featureless corridor leaves the translation along it unconstrained:
// ICP must say so instead of returning a pose.
// At the task stations the robot stands next to a wall. With the nearest
// sample's plane alone, wall points near the floor were matched to floor
// samples (always above them: a one-sided residual) and the height came out
// 1.4-2.2 mm low; with the junction planes (ModelMap, junction_radius_m)
// 0.3-0.6 mm (a voxel filter keeping measured points instead of centroids did
// not change that). Mean over ten noisy sweeps from the true pose, next to walls
// A, B and C.
TEST(Icp, NoHeightBiasNextToAWall) {
  const auto world = test::HallWorld();
  ModelMapParams nearest_only;
  nearest_only.junction_radius_m = 0.0;
  const ModelMap plain(test::HallSite().model, nearest_only);
  EXPECT_EQ(plain.junction_samples(), 0u);
  EXPECT_GT(HallMap().junction_samples(), 0u);
  EXPECT_LT(HallMap().junction_samples(), HallMap().size() / 2) << "only samples near a junction carry other planes";
  auto mean_error = [&](const ModelMap& map, const common::Rigidd& truth) {
    Icp icp(map, IcpParams{});
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int s = 0; s < 10; ++s) {
      const IcpResult r = icp.Align(icp.Filter(Scan(*world, truth, 100 + s)), truth);
      EXPECT_TRUE(Usable(r.status)) << ToString(r.status);
      mean += (r.T_building_lidar.p - truth.p) / 10.0;
    }
    return mean;
  };
  for (const auto& truth : {Pose(1.7, 0.9, 1.1, -M_PI / 2), Pose(12.5, 15.2, 1.1, M_PI / 2), Pose(20.0, 7.1, 1.1, M_PI / 2)}) {
    const Eigen::Vector3d e = mean_error(HallMap(), truth);
    EXPECT_LT(std::abs(e.z()), 0.0008) << "at " << truth.p.transpose() << ": " << 1000 * e.transpose() << " mm";
    EXPECT_LT(e.head<2>().norm(), 0.0008) << "at " << truth.p.transpose() << ": " << 1000 * e.transpose() << " mm";
    EXPECT_LT(mean_error(plain, truth).z(), -0.001) << "the bias this guards against (nearest sample's plane only)";
  }
}

TEST(Icp, ReportsDegenerateCorridor) {
  const sim::Site corridor = test::BoxRoomSite(200.0, 3.0, 3.0);
  const ModelMap map(corridor.model, ModelMapParams{});
  const sim::AsBuiltWorld world(corridor, {}, 1);
  Icp icp(map, IcpParams{});
  const common::Rigidd truth = Pose(100.0, 1.5, 1.2, 0.0);
  common::Rigidd guess = truth;
  guess.p.x() += 0.3;
  const IcpResult r = icp.Align(icp.Filter(Scan(world, truth, 7)), guess);
  EXPECT_EQ(r.status, IcpStatus::kDegenerate) << ToString(r.status) << " constraint " << r.min_translation_constraint;
  // The same corridor with an end wall in range is fine.
  const common::Rigidd near_end = Pose(12.0, 1.5, 1.2, 0.0);
  common::Rigidd guess2 = near_end;
  guess2.p.x() += 0.3;
  const IcpResult ok = icp.Align(icp.Filter(Scan(world, near_end, 8)), guess2);
  EXPECT_TRUE(Usable(ok.status)) << ToString(ok.status) << " constraint " << ok.min_translation_constraint;
  EXPECT_LT((ok.T_building_lidar.p - near_end.p).norm(), 0.02);
}

TEST(Icp, ReportsTooFewPointsAndDivergence) {
  Icp icp(HallMap(), IcpParams{});
  EXPECT_EQ(icp.Align({}, Pose(5, 5, 1, 0)).status, IcpStatus::kTooFewPoints);
  const auto world = test::HallWorld();
  const common::Rigidd truth = Pose(6.0, 4.0, 1.1, 0.0);
  // Three metres off: the scan matches nothing consistent.
  const IcpResult r = icp.Align(icp.Filter(Scan(*world, truth, 9)), Pose(9.0, 7.0, 1.1, 1.0));
  EXPECT_FALSE(Usable(r.status)) << ToString(r.status) << ": a wrong local minimum reported as a pose";
}

// The lookup grid finds the k-d tree's nearest sample: near surfaces (where
// the grid answers) and far from them (where it hands over to the tree).
TEST(ModelMap, GridLookupFindsTheTreesNearestSample) {
  const ModelMap& map = HallMap();
  ASSERT_GT(map.lookup_cell_m(), 0.0);
  common::Rng rng(17);
  int near = 0;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3f q;
    if (i % 2) {
      // Within 0.3 m of a random sample.
      const auto& p = map.points()[static_cast<std::size_t>(rng.Uniform() * (map.size() - 1))];
      q = p + Eigen::Vector3f(rng.Normal(0, 0.1), rng.Normal(0, 0.1), rng.Normal(0, 0.1));
    } else {
      q = Eigen::Vector3f(rng.Uniform(-2, 28), rng.Uniform(-2, 20), rng.Uniform(-1, 5));
    }
    std::uint32_t ig = 0, it = 0;
    float dg = 0.f, dt = 0.f;
    ASSERT_TRUE(map.Nearest(q, ig, dg));
    ASSERT_TRUE(map.NearestByTree(q, it, dt));
    ASSERT_NEAR(dg, dt, 1e-6f * std::max(1.f, dt)) << "query " << q.transpose();
    if (ig != it) {
      EXPECT_NEAR((map.points()[ig] - q).squaredNorm(), dt, 1e-6f) << "a tie, or a wrong sample";
    }
    near += dt < map.lookup_cell_m() * map.lookup_cell_m();
  }
  EXPECT_GT(near, 5000) << "the grid's own case is exercised";
}

TEST(Deskew, UndoesRotationDuringTheSweep) {
  const auto world = test::HallWorld();
  sim::Vlp16Model lidar(sim::Vlp16Params{});
  common::Rng rng(3);
  auto pose_at = [](double t) { return Pose(6.0, 4.0, 1.1, 0.2 + 1.0 * t); };   // 1 rad/s
  std::vector<hal::LidarScan> done;
  for (int k = 0; k < 60 && done.empty(); ++k)
    lidar.Advance(k * 0.002, (k + 1) * 0.002, Iso(pose_at(k * 0.002)), Iso(pose_at((k + 1) * 0.002)), *world, rng, done);
  ASSERT_EQ(done.size(), 1u);
  Icp icp(HallMap(), IcpParams{});
  const double t_ref = done[0].t_start_s;
  const auto raw = icp.Align(icp.Filter(RawPoints(done[0])), pose_at(t_ref));
  const auto fixed = icp.Align(icp.Filter(Deskew(done[0], t_ref, pose_at)), pose_at(t_ref));
  ASSERT_TRUE(Usable(fixed.status));
  const double err_fixed = AngleOf(fixed.T_building_lidar.R.transpose() * pose_at(t_ref).R);
  const double err_raw = Usable(raw.status) ? AngleOf(raw.T_building_lidar.R.transpose() * pose_at(t_ref).R) : 1.0;
  EXPECT_LT(err_fixed, 0.002);
  EXPECT_GT(err_raw, 3 * err_fixed) << "the distortion should have cost accuracy";
  EXPECT_LT(fixed.rms_residual_m, raw.rms_residual_m);
}

// Deskew interpolates the trajectory between knots; against the exact per-point
// transform (the trajectory evaluated at every firing time) it is within a
// micrometre at 30 m, also turning at 2 rad/s while driving at 1.5 m/s and
// rolling, and across a quaternion sign flip between knots.
TEST(Deskew, MatchesThePerPointTransform) {
  auto pose_at = [](double t) {
    common::Rigidd T;
    T.R = common::RotZ(3.0 + 2.0 * t) * Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T.p << 1.0 + 1.5 * t, 2.0 - 0.4 * t, 1.1;
    return T;
  };
  hal::LidarScan scan;
  scan.t_start_s = 0.05;
  scan.t_end_s = 0.15;
  common::Rng rng(5);
  for (int i = 0; i < 3000; ++i) {
    hal::LidarPoint p;
    const double az = rng.Uniform(-M_PI, M_PI), el = rng.Uniform(-0.26, 0.26);
    p.x_m = static_cast<float>(30.0 * std::cos(el) * std::cos(az));
    p.y_m = static_cast<float>(30.0 * std::cos(el) * std::sin(az));
    p.z_m = static_cast<float>(30.0 * std::sin(el));
    p.t_offset_s = static_cast<float>(0.1 * i / 2999.0);
    scan.points.push_back(p);
  }
  const double t_ref = 0.1;
  const auto out = Deskew(scan, t_ref, pose_at);
  ASSERT_EQ(out.size(), scan.points.size());
  const common::Rigidd T_ref_inv = pose_at(t_ref).Inverse();
  double worst_m = 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& p = scan.points[i];
    const common::Rigidd T = T_ref_inv * pose_at(scan.t_start_s + p.t_offset_s);
    const Eigen::Vector3d exact = T.R * Eigen::Vector3d(p.x_m, p.y_m, p.z_m) + T.p;
    worst_m = std::max(worst_m, (out[i].cast<double>() - exact).norm());
  }
  EXPECT_LT(worst_m, 1e-4) << "float output: ~2e-6 m of rounding at 30 m";
}

// The filter stages on a raw sweep: range and self box in the sensor frame,
// voxel centroids at the mean position, intensity and firing time of their
// points, in order of first occurrence; the point-list overload agrees.
TEST(Icp, FilterScanKeepsTheMeanFiringTimeOfEachVoxel) {
  IcpParams params;
  params.filters = IcpParams::DefaultFilters();   // range 1 to 40 m, voxel 0.2 m
  ASSERT_EQ(params.filters.size(), 2u);
  ASSERT_EQ(params.filters[0].min_m, 1.0);
  ASSERT_EQ(params.filters[0].max_m, 40.0);
  ASSERT_EQ(params.filters[1].size_m, 0.2);
  FilterStage box;
  box.type = FilterType::kBox;
  box.box_min_m = Eigen::Vector3d(1.5, -0.5, -0.5);
  box.box_max_m = Eigen::Vector3d(2.5, 0.5, 0.5);
  params.filters.insert(params.filters.begin() + 1, box);
  const Icp icp(HallMap(), params);
  hal::LidarScan scan;
  scan.t_start_s = 3.0;
  scan.t_end_s = 3.1;
  auto add = [&](float x, float y, float z, float t, std::uint8_t ring) {
    hal::LidarPoint p;
    p.x_m = x;
    p.y_m = y;
    p.z_m = z;
    p.t_offset_s = t;
    p.intensity = 10.f * t;
    p.ring = ring;
    scan.points.push_back(p);
  };
  add(5.01f, -3.01f, 0.05f, 0.01f, 2);   // voxel (25, -16, 0) ...
  add(0.3f, 0.2f, 0.1f, 0.02f, 2);       // too near
  add(5.09f, -3.15f, 0.15f, 0.03f, 2);   // ... the same voxel
  add(2.0f, 0.1f, 0.0f, 0.04f, 5);       // inside the self box
  add(-7.05f, 1.0f, -0.3f, 0.05f, 5);    // its own voxel
  add(50.f, 0.f, 0.f, 0.06f, 7);         // too far
  add(5.21f, -3.1f, 0.1f, 0.07f, 7);     // next voxel along x
  const hal::LidarScan f = icp.FilterScan(scan);
  EXPECT_EQ(f.t_start_s, 3.0);
  EXPECT_EQ(f.t_end_s, 3.1);
  ASSERT_EQ(f.points.size(), 3u);
  EXPECT_NEAR(f.points[0].x_m, 5.05f, 1e-6f);
  EXPECT_NEAR(f.points[0].y_m, -3.08f, 1e-6f);
  EXPECT_NEAR(f.points[0].z_m, 0.10f, 1e-6f);
  EXPECT_NEAR(f.points[0].t_offset_s, 0.02f, 1e-7f);
  EXPECT_NEAR(f.points[0].intensity, 0.2f, 1e-6f);
  EXPECT_EQ(f.points[0].ring, 2);
  EXPECT_NEAR(f.points[1].x_m, -7.05f, 1e-6f);
  EXPECT_NEAR(f.points[1].t_offset_s, 0.05f, 1e-7f);
  EXPECT_NEAR(f.points[2].x_m, 5.21f, 1e-6f);
  EXPECT_NEAR(f.points[2].t_offset_s, 0.07f, 1e-7f);
  std::vector<Eigen::Vector3f> raw;
  for (const auto& p : scan.points) raw.emplace_back(p.x_m, p.y_m, p.z_m);
  const auto pts = icp.Filter(raw);
  ASSERT_EQ(pts.size(), f.points.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    EXPECT_EQ(pts[i], Eigen::Vector3f(f.points[i].x_m, f.points[i].y_m, f.points[i].z_m));
}

// What the estimator does (filter the raw sweep, de-skew the voxel centroids)
// against de-skewing all 29k returns first: the same pose to a fraction of a
// millimetre and a milliradian, turning at 1 rad/s while driving at 1 m/s.
TEST(Icp, FilteringBeforeDeskewingGivesTheSamePose) {
  const auto world = test::HallWorld();
  sim::Vlp16Model lidar(sim::Vlp16Params{});
  common::Rng rng(4);
  auto pose_at = [](double t) { return Pose(6.0 + 1.0 * t, 4.0, 1.1, 0.2 + 1.0 * t); };
  std::vector<hal::LidarScan> done;
  for (int k = 0; k < 60 && done.empty(); ++k)
    lidar.Advance(k * 0.002, (k + 1) * 0.002, Iso(pose_at(k * 0.002)), Iso(pose_at((k + 1) * 0.002)), *world, rng, done);
  ASSERT_EQ(done.size(), 1u);
  const Icp icp(HallMap(), IcpParams{});
  const double t_ref = done[0].t_start_s;
  const auto first = icp.Filter(Deskew(done[0], t_ref, pose_at));
  const auto late = Deskew(icp.FilterScan(done[0]), t_ref, pose_at);
  EXPECT_NEAR(static_cast<double>(late.size()), static_cast<double>(first.size()), 0.05 * first.size());
  const IcpResult a = icp.Align(first, pose_at(t_ref)), b = icp.Align(late, pose_at(t_ref));
  ASSERT_TRUE(Usable(a.status));
  ASSERT_TRUE(Usable(b.status));
  const common::Rigidd truth = pose_at(t_ref);
  // Measured: 0.34 mm / 0.12 mrad from the truth de-skewing first, 0.21 mm /
  // 0.08 mrad filtering first; 0.30 mm / 0.12 mrad apart (voxel sets differ).
  EXPECT_LT((b.T_building_lidar.p - truth.p).norm(), 1e-3);
  EXPECT_LT(AngleOf(b.T_building_lidar.R.transpose() * truth.R), 2e-4);
  EXPECT_LT((a.T_building_lidar.p - b.T_building_lidar.p).norm(), 1e-3);
  EXPECT_LT(AngleOf(a.T_building_lidar.R.transpose() * b.T_building_lidar.R), 2e-4);
}

TEST(IcpParams, LoadsPipelineAndRejectsUnknownKeys) {
  const YAML::Node ok = YAML::Load(R"(
filters:
  - {type: range, min_m: 0.8, max_m: 30}
  - {type: box, box_min_m: [-1, -1, -1], box_max_m: [1, 1, 1]}
  - {type: voxel, size_m: 0.25}
matcher: {max_search_distance_m: 1.0}
minimizer: {robust_loss: cauchy, robust_scale_m: 0.1}
convergence: {max_iterations: 10}
)");
  const IcpParams p = LoadIcpParams(ok, {"icp.yaml", "icp"});
  ASSERT_EQ(p.filters.size(), 3u);
  EXPECT_EQ(p.filters[2].size_m, 0.25);
  EXPECT_EQ(p.minimizer.robust_loss, RobustLoss::kCauchy);
  auto error = [](const char* y) {
    try {
      LoadIcpParams(YAML::Load(y), {"icp.yaml", "icp"});
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("filters: [{type: voxel, min_m: 3}]").find("icp.filters[0].min_m"), std::string::npos);
  EXPECT_NE(error("filters: [{type: median}]").find("'median'"), std::string::npos);
  EXPECT_NE(error("matchr: {}").find("unknown key 'matchr'"), std::string::npos);
  EXPECT_NE(error("minimizer: {robust_loss: l1}").find("robust_loss"), std::string::npos);
}

}  // namespace
}  // namespace waco::localization
