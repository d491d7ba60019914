// The median and the IQM against hand-computed values, pooled over strata, with censored runs
// (+inf), and the statistic names.
#include "saunter/analysis/stats/robust_aggregate.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter::analysis::stats {
namespace {

TEST(RobustAggregate, IqmDropsAQuarterAtEachEnd) {
  // 8 runs: drop 2 at each end, mean of 3, 4, 5, 6.
  EXPECT_DOUBLE_EQ(interquartile_mean({{8, 1, 7, 2, 6, 3, 5, 4}}), 4.5);
  // 9 runs: floor(9/4) = 2 dropped at each end: mean of 30, 40, 50, 60, 70 (outliers ignored).
  EXPECT_DOUBLE_EQ(interquartile_mean({{-1000, 30, 40, 50, 60, 70, 1000, 20, 80}}), 50.0);
  // 3 runs: nothing dropped (scipy's trim_mean(x, 0.25)).
  EXPECT_DOUBLE_EQ(interquartile_mean({{1, 2, 6}}), 3.0);
  // pooled over strata
  EXPECT_DOUBLE_EQ(interquartile_mean({{1, 2, 3, 4}, {5, 6, 7, 8}}), 4.5);
}

TEST(RobustAggregate, MedianOfOddAndEvenCounts) {
  EXPECT_EQ(median({{3, 1, 2}}), 2.0);
  EXPECT_EQ(median({{4, 1, 3, 2}}), 2.5);
  EXPECT_EQ(median({{1, 5}, {3}}), 3.0);
}

TEST(RobustAggregate, CensoredRunsCountAsSlowerThanEveryOther) {
  // One of four censored: the median is finite, the IQM (runs 2 and 3) too; two of four: both censored.
  EXPECT_EQ(median({{10, 20, 30, INFINITY}}), 25.0);
  EXPECT_EQ(interquartile_mean({{10, 20, 30, INFINITY}}), 25.0);
  EXPECT_TRUE(std::isinf(median({{10, 20, INFINITY, INFINITY}})));
  EXPECT_TRUE(std::isinf(interquartile_mean({{10, 20, INFINITY, INFINITY}})));
  EXPECT_TRUE(std::isinf(interquartile_mean({{10, 20, INFINITY}})));  // n < 4: the plain mean
}

TEST(RobustAggregate, NamesTheStatistics) {
  EXPECT_EQ(parse_aggregate("iqm"), Aggregate::iqm);
  EXPECT_EQ(parse_aggregate("median"), Aggregate::median);
  EXPECT_EQ(to_string(Aggregate::median), "median");
  try {
    parse_aggregate("mean");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("iqm or median"), std::string::npos);
  }
}

TEST(RobustAggregate, DifferenceIntervalSeparatesShiftedSamples) {
  BootstrapOptions o;
  o.resamples = 2000;
  const StratifiedSample x{{10, 11, 12, 13, 14, 15, 16, 17}}, y{{0, 1, 2, 3, 4, 5, 6, 7}};
  const auto d = aggregate_difference(Aggregate::iqm, x, y, o);
  EXPECT_DOUBLE_EQ(d.estimate, 10.0);
  EXPECT_GT(d.lo, 0.0);
  EXPECT_LT(d.lo, 10.0);
  EXPECT_GT(d.hi, 10.0);
}

}  // namespace
}  // namespace saunter::analysis::stats
