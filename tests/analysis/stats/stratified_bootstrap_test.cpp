// The stratified bootstrap: its interval covers the true IQM of normal data 95% +- 2% of the time
// over 1,000 seeded trials; the result depends on the seed alone (not the thread count); resamples
// stay within their strata; censored quantiles; and the refusals.
#include "saunter/analysis/stats/stratified_bootstrap.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "saunter/analysis/stats/robust_aggregate.hpp"

namespace saunter::analysis::stats {
namespace {

std::vector<double> normal_sample(std::mt19937_64& rng, std::size_t n, double mean, double sd) {
  std::normal_distribution<double> g(mean, sd);
  std::vector<double> v(n);
  for (double& x : v) x = g(rng);
  return v;
}

TEST(StratifiedBootstrap, IqmIntervalCovers95PercentOfNormalSamples) {
  // The IQM of a normal distribution is its mean (symmetry). 1,000 trials: a binomial standard
  // error of 0.7%, so a correct 95% interval lands in [93%, 97%] with near certainty.
  std::mt19937_64 rng(2027);
  BootstrapOptions o;
  o.resamples = 2000;
  int covered = 0;
  const int trials = 1000;
  for (int k = 0; k < trials; ++k) {
    o.seed = static_cast<std::uint64_t>(k + 1);
    const auto ci = iqm_interval(one_stratum(normal_sample(rng, 40, 3.0, 2.0)), o);
    covered += ci.lo <= 3.0 && 3.0 <= ci.hi ? 1 : 0;
  }
  EXPECT_GE(covered, 930);
  EXPECT_LE(covered, 970);
}

TEST(StratifiedBootstrap, DependsOnTheSeedNotOnTheThreads) {
  std::mt19937_64 rng(7);
  const StratifiedSample s{normal_sample(rng, 12, 0, 1), normal_sample(rng, 9, 5, 1)};
  BootstrapOptions o;
  o.resamples = 3000;
  o.threads = 1;
  const auto one = iqm_interval(s, o);
  o.threads = 3;
  const auto three = iqm_interval(s, o);
  EXPECT_EQ(one.lo, three.lo);
  EXPECT_EQ(one.hi, three.hi);
  EXPECT_EQ(one.estimate, three.estimate);
  o.seed = 2;
  const auto other = iqm_interval(s, o);
  EXPECT_TRUE(other.lo != one.lo || other.hi != one.hi);
}

TEST(StratifiedBootstrap, ResamplesWithinEachStratum) {
  // Stratum 0 holds only 0s and stratum 1 only 1s: every resample keeps 3 of one and 1 of the
  // other, so the mean is 1/4 on every resample (an unstratified bootstrap would vary it).
  const StratifiedSample s{{0, 0, 0}, {1}};
  BootstrapOptions o;
  o.resamples = 500;
  const auto ci = bootstrap_interval(s, [](const StratifiedSample& r) {
    EXPECT_EQ(r[0].size(), 3u);
    EXPECT_EQ(r[1].size(), 1u);
    return (r[0][0] + r[0][1] + r[0][2] + r[1][0]) / 4.0;
  }, o);
  EXPECT_EQ(ci.lo, 0.25);
  EXPECT_EQ(ci.hi, 0.25);
}

TEST(StratifiedBootstrap, IntervalWidensWithSpreadAndNarrowsWithRuns) {
  std::mt19937_64 rng(11);
  BootstrapOptions o;
  o.resamples = 2000;
  const auto few = iqm_interval(one_stratum(normal_sample(rng, 10, 0, 1)), o);
  const auto many = iqm_interval(one_stratum(normal_sample(rng, 200, 0, 1)), o);
  EXPECT_LT(many.hi - many.lo, 0.6 * (few.hi - few.lo));
  EXPECT_LE(few.lo, few.estimate);
  EXPECT_GE(few.hi, few.estimate);
}

TEST(StratifiedBootstrap, QuantilesInterpolateAndReachCensoredEntries) {
  EXPECT_EQ(sorted_quantile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_EQ(sorted_quantile({1, 2, 3, 4}, 0.0), 1.0);
  EXPECT_EQ(sorted_quantile({1, 2, 3, 4}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(sorted_quantile({0, 10}, 0.25), 2.5);
  EXPECT_TRUE(std::isinf(sorted_quantile({1, 2, INFINITY}, 0.75)));
  EXPECT_EQ(sorted_quantile({1, 2, INFINITY}, 0.5), 2.0);
  EXPECT_TRUE(std::isinf(sorted_quantile({INFINITY, INFINITY}, 0.5)));
}

TEST(StratifiedBootstrap, RefusesEmptyOrNanSamplesAndBadOptions) {
  BootstrapOptions o;
  o.resamples = 100;
  const SampleStatistic mean = [](const StratifiedSample& s) { return s[0][0]; };
  EXPECT_THROW(bootstrap_interval({}, mean, o), std::invalid_argument);
  EXPECT_THROW(bootstrap_interval({{}}, mean, o), std::invalid_argument);
  EXPECT_THROW(bootstrap_interval({{1.0, NAN}}, mean, o), std::invalid_argument);
  o.resamples = 0;
  EXPECT_THROW(bootstrap_interval({{1.0}}, mean, o), std::invalid_argument);
  o.resamples = 100;
  o.confidence = 1.0;
  EXPECT_THROW(bootstrap_interval({{1.0}}, mean, o), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::analysis::stats
