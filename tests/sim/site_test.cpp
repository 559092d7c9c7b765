// The shipped hall site as the simulator loads it.

#include "waco/sim/site.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/fixtures.hpp"

namespace waco::sim {
namespace {

// The paper's lateral references: 1.7 m (A), 11.5 m (B), 4 m (C).
TEST(HallSite, ReproducesThePapersReferenceDistances) {
  const auto& site = test::HallSite();
  const auto dist = [&](const char* loc) {
    const auto& rp = site.reference_points.at(loc);
    const auto box = site.model.ComponentBounds(site.model.ComponentIndex(rp.lateral_reference));
    const double x = rp.point_m.x();
    return std::min(std::abs(x - box.min().x()), std::abs(x - box.max().x()));
  };
  EXPECT_NEAR(dist("A"), 1.7, 1e-9);
  EXPECT_NEAR(dist("B"), 11.5, 1e-9);
  EXPECT_NEAR(dist("C"), 4.0, 1e-9);
}

}  // namespace
}  // namespace waco::sim
