// The order statistics of the timing summaries and the campaigns' success-rate interval
// (src/statistics.hpp), against values worked out by hand: the quantiles are numpy's default
// ("linear": interpolated between order statistics), the intervals Wilson's score interval.
#include <gtest/gtest.h>

#include <vector>

#include "statistics.hpp"

namespace dockmpc::internal {
namespace {

TEST(Quantile, InterpolatesBetweenOrderStatistics) {
  const std::vector<double> values = {4.0, 1.0, 3.0, 2.0};  // unsorted on purpose
  EXPECT_EQ(quantile(values, 0.0), 1.0);
  EXPECT_EQ(quantile(values, 1.0), 4.0);
  EXPECT_EQ(quantile(values, 0.5), 2.5);
  EXPECT_EQ(quantile(values, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile(values, 0.95), 3.85);
  EXPECT_EQ(quantile({7.0}, 0.95), 7.0);
  EXPECT_EQ(quantile({}, 0.5), 0.0);
}

TEST(WilsonInterval, MatchesTheScoreIntervalAndStaysInsideZeroOne) {
  // 145 of 147: the breakwater campaign's session-8 figure in docs/benchmarks.md (95.2-99.6 %).
  const Interval breakwater = wilson_interval(145, 147);
  EXPECT_NEAR(breakwater.low, 0.951754, 1e-6);
  EXPECT_NEAR(breakwater.high, 0.996261, 1e-6);
  const Interval none = wilson_interval(0, 10);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.277533, 1e-6);
  const Interval all = wilson_interval(200, 200);
  EXPECT_NEAR(all.low, 0.981155, 1e-6);
  EXPECT_EQ(all.high, 1.0);
  const Interval empty = wilson_interval(0, 0);
  EXPECT_EQ(empty.low, 0.0);
  EXPECT_EQ(empty.high, 1.0);
}

}  // namespace
}  // namespace dockmpc::internal
