// common::WrapAngle, the one angle wrap of the stack: (-pi, pi] from any turn,
// in range within rounding, NaN for what is not an angle.

#include "waco/common/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace waco::common {
namespace {

TEST(WrapAngle, WrapsAnyTurnToMinusPiExclusivePiInclusive) {
  EXPECT_EQ(WrapAngle(M_PI), M_PI);
  EXPECT_EQ(WrapAngle(-M_PI), M_PI) << "a half turn is +pi";
  EXPECT_EQ(WrapAngle(3 * M_PI), M_PI);
  EXPECT_EQ(WrapAngle(-3 * M_PI), M_PI);
  EXPECT_EQ(WrapAngle(540.0 * M_PI / 180.0), M_PI);
  EXPECT_NEAR(WrapAngle(200.0 * M_PI / 180.0), -160.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(WrapAngle(-7.0), 2 * M_PI - 7.0, 1e-12);
  EXPECT_NEAR(WrapAngle(2 * M_PI), 0.0, 1e-12);
  for (const double a : {1e6, -1e6, 1e15, 1e300, -1e300, std::numeric_limits<double>::max()}) {
    const double w = WrapAngle(a);
    ASSERT_TRUE(std::isfinite(w)) << a;
    EXPECT_GT(w, -M_PI) << a;
    EXPECT_LE(w, M_PI) << a;
  }
  EXPECT_NEAR(WrapAngle(1e6), 1e6 - 159155 * 2 * M_PI, 1e-9);
}

TEST(WrapAngle, KeepsAnglesInRangeWithinRounding) {
  for (const double a : {0.0, 1e-300, 0.1, -0.1, 3.0, -3.0, M_PI, std::nextafter(-M_PI, 0.0)})
    EXPECT_NEAR(WrapAngle(a), a, 1e-15) << a;
  for (int i = -1000; i <= 1000; ++i) {
    const double w = WrapAngle(0.0123456789 * i);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
  }
}

TEST(WrapHeading, LeavesHeadingsInRangeUnchangedAndWrapsTheRest) {
  for (const double a : {0.0, 1e-300, 0.1, -0.1, 3.0, -3.0, M_PI, std::nextafter(-M_PI, 0.0)})
    EXPECT_EQ(WrapHeading(a), a);
  EXPECT_EQ(WrapHeading(-M_PI), M_PI);
  EXPECT_EQ(WrapHeading(3 * M_PI), M_PI);
  EXPECT_NEAR(WrapHeading(-7.0), 2 * M_PI - 7.0, 1e-12);
  EXPECT_TRUE(std::isnan(WrapHeading(std::numeric_limits<double>::quiet_NaN())));
}

TEST(WrapAngle, GivesNanForWhatIsNotAnAngle) {
  EXPECT_TRUE(std::isnan(WrapAngle(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(WrapAngle(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(WrapAngle(-std::numeric_limits<double>::infinity())));
}

}  // namespace
}  // namespace waco::common
