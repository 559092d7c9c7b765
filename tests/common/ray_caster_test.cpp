#include "waco/common/ray_caster.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "waco/common/random.hpp"

namespace waco::common {
namespace {

// A 10 m x 10 m square at z = 0 made of two triangles (normal +z).
RayCaster Square() {
  return RayCaster({{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}}, {{0, 1, 2}, {0, 2, 3}});
}

TEST(RayCaster, ExactRangeInDoubleToAPlane) {
  const RayCaster rc = Square();
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d o(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(0.5, 20.0));
    const Eigen::Vector3d d = Eigen::Vector3d(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), -1).normalized();
    const auto hit = rc.Cast(o, d);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->range_m, o.z() / -d.z(), 1e-9);   // float Embree, double refinement
    EXPECT_NEAR(hit->normal.z(), 1.0, 1e-12);
  }
  EXPECT_FALSE(rc.Cast({0, 0, 1}, {0, 0, 1}));
  EXPECT_FALSE(rc.Cast({0, 0, 1}, {0, 0, -1}, 0.0, 0.5)) << "beyond t_max";
  EXPECT_FALSE(rc.Cast({20, 0, 1}, {0, 0, -1})) << "off the square";
}

TEST(RayCaster, PacketsAgreeWithSingleRays) {
  const RayCaster rc = Square();
  Rng rng(4);
  std::array<Eigen::Vector3d, 16> o, d;
  for (int i = 0; i < 16; ++i) {
    o[i] = Eigen::Vector3d(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(1, 3));
    d[i] = Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 0.3)).normalized();
  }
  std::array<RayHit, 16> hits;
  rc.Cast16(o, d, 13, 0.0, 100.0, hits);
  std::array<float, 16> fast_range;
  std::array<int, 16> fast_tri;
  rc.Cast16Fast(o, d, 13, 0.0, 100.0, fast_range, fast_tri);
  for (int i = 0; i < 16; ++i) {
    const auto single = rc.Cast(o[i], d[i], 0.0, 100.0);
    if (i >= 13) {
      EXPECT_FALSE(hits[i].Hit()) << "beyond count";
      continue;
    }
    ASSERT_EQ(single.has_value(), hits[i].Hit()) << i;
    EXPECT_EQ(fast_tri[i] >= 0, hits[i].Hit());
    if (single) {
      EXPECT_NEAR(single->range_m, hits[i].range_m, 1e-12);
      EXPECT_NEAR(fast_range[i], hits[i].range_m, 1e-5);
    }
  }
}

TEST(Random, StreamsAreSeededAndIndependent) {
  Rng a(42, "imu"), b(42, "imu"), c(42, "lidar");
  for (int i = 0; i < 10; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    EXPECT_NE(x, c.Normal());
  }
  EXPECT_NE(DeriveSeed(1, "a"), DeriveSeed(2, "a"));
}

TEST(Random, ZigguratIsStandardNormal) {
  Rng rng(7);
  const int n = 400000;
  double m1 = 0, m2 = 0, m4 = 0;
  int beyond3 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
    beyond3 += std::abs(x) > 3.0;
  }
  EXPECT_NEAR(m1 / n, 0.0, 0.01);
  EXPECT_NEAR(m2 / n, 1.0, 0.01);
  EXPECT_NEAR(m4 / n, 3.0, 0.05);                  // kurtosis of a Gaussian
  EXPECT_NEAR(beyond3 / double(n), 0.0027, 0.0004);   // tails present and right
}

}  // namespace
}  // namespace waco::common
