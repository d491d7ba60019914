// P(X > Y) against values counted by hand, ties and censored runs included, averaged over
// strata; its interval excludes 1/2 for separated samples and not for equal ones.
#include "saunter/analysis/stats/probability_of_improvement.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter::analysis::stats {
namespace {

TEST(ProbabilityOfImprovement, MatchesHandCountedPairs) {
  // x = {1, 3, 5}, y = {2, 4}: pairs with x > y: (3,2), (5,2), (5,4) = 3 of 6.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 3, 5}}, {{2, 4}}), 3.0 / 6.0);
  // x = {2, 3, 4}, y = {1, 2, 3, 5}: 2 beats 1 and ties 2 (1.5); 3 beats 1, 2 and ties 3 (2.5);
  // 4 beats 1, 2, 3 (3): U = 7 of 12 pairs.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{2, 3, 4}}, {{1, 2, 3, 5}}), 7.0 / 12.0);
  // all ties
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 1}}, {{1, 1, 1}}), 0.5);
  // complements: P(X > Y) + P(Y > X) = 1 with ties split
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 2, 2, 9}}, {{2, 3}}) + probability_of_improvement({{2, 3}}, {{1, 2, 2, 9}}),
                   1.0);
}

TEST(ProbabilityOfImprovement, CensoredRunsAreAboveEveryFiniteOneAndTieEachOther) {
  // Times to a threshold: X's censored run is slower than both of Y's; the two censored tie.
  // x = {5, inf}, y = {3, inf}: (5 > 3) 1, (5 vs inf) 0, (inf > 3) 1, (inf = inf) .5: 2.5 of 4.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{5, INFINITY}}, {{3, INFINITY}}), 2.5 / 4.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement({{INFINITY}}, {{1e300}}), 1.0);
}

TEST(ProbabilityOfImprovement, AveragesOverStrata) {
  // stratum 1: 1 (x always above), stratum 2: 0 (always below): 1/2, whatever the run counts.
  EXPECT_DOUBLE_EQ(probability_of_improvement({{10, 11}, {0}}, {{1}, {5, 6, 7}}), 0.5);
  EXPECT_THROW(probability_of_improvement({{1}}, {{1}, {2}}), std::invalid_argument);
  EXPECT_THROW(probability_of_improvement({{}}, {{1}}), std::invalid_argument);
}

TEST(ProbabilityOfImprovement, IntervalExcludesOneHalfOnlyWhenSeparated) {
  BootstrapOptions o;
  o.resamples = 2000;
  const StratifiedSample low{{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}}, high{{11, 12, 13, 14, 15, 16, 17, 18, 19, 20}};
  const auto apart = probability_of_improvement_interval(high, low, o);
  EXPECT_EQ(apart.estimate, 1.0);
  EXPECT_GT(apart.lo, 0.5);
  const StratifiedSample mixed{{1.5, 3.5, 5.5, 7.5, 9.5, 2.5, 4.5, 6.5, 8.5, 10.5}};
  const auto same = probability_of_improvement_interval(mixed, low, o);
  EXPECT_LT(same.lo, 0.5);
  EXPECT_GT(same.hi, 0.5);
}

}  // namespace
}  // namespace saunter::analysis::stats
