// Inverse kinematics and pose interpolation of the arm.

#include "waco/arm_motion/ik.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "support/fixtures.hpp"
#include "waco/arm_motion/pose_interpolation.hpp"

namespace waco::arm_motion {
namespace {

TEST(Ik, ReachesRandomReachablePosesWithinLimits) {
  const common::KinematicChain chain = test::Robot().Chain("arm_base", "ee");
  InverseKinematics ik(chain, IkParams{});
  common::Rng rng(42);
  int solved = 0;
  const int trials = 200;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> q(6), seed(6);
    for (int j = 0; j < 6; ++j) {
      const double lo = std::isfinite(chain.lower()[j]) ? chain.lower()[j] : -M_PI;
      const double hi = std::isfinite(chain.upper()[j]) ? chain.upper()[j] : M_PI;
      q[j] = rng.Uniform(lo, hi);
      // Seeds up to ~30 deg away per joint, as between consecutive task poses.
      seed[j] = std::clamp(q[j] + rng.Uniform(-0.5, 0.5), chain.lower()[j], chain.upper()[j]);
    }
    const common::Rigidd target = chain.Pose(q.data());
    const IkResult r = ik.Solve(target, seed);
    ASSERT_TRUE(ik.WithinLimits(r.q)) << "trial " << k;
    if (r.status != IkStatus::kConverged) continue;
    ++solved;
    const common::Rigidd reached = chain.Pose(r.q.data());
    EXPECT_LT((reached.p - target.p).norm(), 1e-4);
    EXPECT_LT(common::RotationAngleBetween(reached.R, target.R), 0.01);
  }
  EXPECT_GE(solved, trials * 98 / 100) << "IK should find nearly all reachable poses";
}

// From a seed far from the target's solutions (the arm's posture before a HAL
// pose), Solve takes the first start that converges; SolveNearest returns the
// converged solution a joint move reaches soonest, never later than Solve's.
TEST(Ik, SolveNearestReturnsTheSolutionClosestInMoveTime) {
  const common::KinematicChain chain = test::Robot().Chain("arm_base", "ee");
  InverseKinematics ik(chain, IkParams{});
  common::Rng rng(7);
  int both = 0, sooner = 0;
  double sum_first = 0.0, sum_nearest = 0.0;
  for (int k = 0; k < 100; ++k) {
    std::vector<double> q(6), seed(6);
    for (int j = 0; j < 6; ++j) {
      const double lo = std::isfinite(chain.lower()[j]) ? chain.lower()[j] : -M_PI;
      const double hi = std::isfinite(chain.upper()[j]) ? chain.upper()[j] : M_PI;
      q[j] = rng.Uniform(lo, hi);
      seed[j] = rng.Uniform(lo, hi);
    }
    const common::Rigidd target = chain.Pose(q.data());
    const IkResult first = ik.Solve(target, seed), nearest = ik.SolveNearest(target, seed);
    if (first.status != IkStatus::kConverged) continue;
    ASSERT_EQ(nearest.status, IkStatus::kConverged) << "trial " << k;
    ASSERT_TRUE(ik.WithinLimits(nearest.q));
    const common::Rigidd reached = chain.Pose(nearest.q.data());
    EXPECT_LT((reached.p - target.p).norm(), 1e-4);
    const double t_first = ik.MoveTime(seed, first.q), t_nearest = ik.MoveTime(seed, nearest.q);
    EXPECT_LE(t_nearest, t_first + 1e-12) << "trial " << k;
    ++both;
    sooner += t_nearest < t_first - 0.1;
    sum_first += t_first;
    sum_nearest += t_nearest;
  }
  ASSERT_GE(both, 90);
  EXPECT_GE(sooner, 10) << "the first converged start is often not the nearest solution";
  std::printf("mean move time: first converged %.2f s, nearest %.2f s (%d of %d sooner by 0.1 s)\n", sum_first / both,
              sum_nearest / both, sooner, both);
}

TEST(Ik, ReportsUnreachablePoses) {
  const common::KinematicChain chain = test::Robot().Chain("arm_base", "ee");
  InverseKinematics ik(chain, IkParams{});
  common::Rigidd far;
  far.p = {2.0, 0.0, 0.5};
  const IkResult r = ik.Solve(far, std::vector<double>(6, 3.0));
  EXPECT_EQ(r.status, IkStatus::kNotConverged);
  EXPECT_GT(r.position_error_m, 0.5);
}

TEST(PoseInterpolation, SmoothProfileStartsAndEndsAtRest) {
  EXPECT_DOUBLE_EQ(SmoothProfile(0.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothProfile(1.0), 1.0);
  EXPECT_DOUBLE_EQ(SmoothProfileRate(0.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothProfileRate(1.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothProfileAccel(0.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothProfileAccel(1.0), 0.0);
  EXPECT_NEAR(SmoothProfileRate(0.5), 15.0 / 8.0, 1e-12);
}

TEST(PoseInterpolation, StraightLineAndSlerp) {
  common::Rigidd a, b;
  a.p = {0.1, 0.2, 0.3};
  b.p = {0.5, -0.2, 0.7};
  b.R = common::RotZ(1.2) * common::AxisAngle<double>(Eigen::Vector3d::UnitX(), 0.4);
  PoseInterpolation path(a, b, 2.0);
  for (double t : {0.0, 0.3, 1.0, 1.7, 2.0}) {
    const common::Rigidd T = path.At(t);
    const double s = SmoothProfile(t / 2.0);
    EXPECT_LT((T.p - ((1 - s) * a.p + s * b.p)).norm(), 1e-12);
    // The rotation is on the geodesic: its angle from a is s times the total.
    EXPECT_NEAR(common::RotationAngleBetween(a.R, T.R), s * common::RotationAngleBetween(a.R, b.R), 1e-9);
  }
  EXPECT_NEAR(PoseInterpolation::MinimumDuration(a, b, 0.1, 10.0), 15.0 / 8.0 * (b.p - a.p).norm() / 0.1, 1e-12);
}

}  // namespace
}  // namespace waco::arm_motion
