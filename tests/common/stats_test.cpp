// The one statistics definition (common/stats.hpp): type-7 percentiles, NaN for
// empty input.

#include "waco/common/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace waco::common {
namespace {

TEST(Stats, PercentileInterpolatesBetweenOrderStatistics) {
  const std::vector<double> v{4.0, 1.0, 3.0, 2.0};   // sorted: 1 2 3 4
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 2.5);          // mean of the middle two
  EXPECT_DOUBLE_EQ(Percentile(v, 0.25), 1.75);        // h = 0.75
  EXPECT_DOUBLE_EQ(Median({5.0, 1.0, 3.0}), 3.0);
  // numpy.percentile(range(1, 101), 99) = 99.01
  std::vector<double> hundred;
  for (int i = 1; i <= 100; ++i) hundred.push_back(i);
  EXPECT_NEAR(Percentile(hundred, 0.99), 99.01, 1e-12);
}

TEST(Stats, EmptyInputIsNaNNotZero) {
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
  EXPECT_TRUE(std::isnan(Mean({})));
  EXPECT_TRUE(std::isnan(Max({})));
  const Summary s = Summarize({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_TRUE(std::isnan(s.p99));
}

TEST(Stats, SingleValueIsEveryPercentile) {
  const Summary s = Summarize({7.0});
  EXPECT_EQ(s.count, 1u);
  EXPECT_DOUBLE_EQ(s.median, 7.0);
  EXPECT_DOUBLE_EQ(s.p99, 7.0);
  EXPECT_DOUBLE_EQ(s.max, 7.0);
  EXPECT_DOUBLE_EQ(s.mean, 7.0);
}

TEST(Stats, SummaryAgreesWithTheSingleFunctions) {
  const std::vector<double> v{0.3, 9.0, 1.5, 2.25, 0.1, 4.0, 4.0};
  const Summary s = Summarize(v);
  EXPECT_DOUBLE_EQ(s.median, Percentile(v, 0.5));
  EXPECT_DOUBLE_EQ(s.p95, Percentile(v, 0.95));
  EXPECT_DOUBLE_EQ(s.p99, Percentile(v, 0.99));
  EXPECT_DOUBLE_EQ(s.max, 9.0);
  EXPECT_DOUBLE_EQ(s.mean, Mean(v));
}

TEST(Stats, RejectsBadArguments) {
  EXPECT_THROW(Percentile({1.0}, 1.5), std::invalid_argument);
  EXPECT_THROW(Percentile({1.0}, -0.1), std::invalid_argument);
  EXPECT_THROW(Percentile({1.0, std::nan("")}, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace waco::common
