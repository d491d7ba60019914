// Welch's test against a worked example (t, df and p computed independently: the means and
// variances by hand, p by integrating the t density), its false-positive rate over splits of
// one distribution, and the refusals.
#include "saunter/analysis/stats/welch_test.hpp"

#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter::analysis::stats {
namespace {

TEST(WelchTest, MatchesTheWorkedExample) {
  // Two samples of 15 with unequal variances (the example of Welch's test on Wikipedia).
  const std::vector<double> a1{27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4};
  const std::vector<double> a2{27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4};
  const WelchTest w = welch_test(a1, a2);
  EXPECT_NEAR(w.t, -2.45535639828601, 1e-12);
  EXPECT_NEAR(w.df, 24.98852929023142, 1e-10);
  EXPECT_NEAR(w.p, 0.02137800146286588, 1e-10);
  EXPECT_NEAR(w.difference, 20.82 - 22.986666666666668, 1e-12);
}

TEST(WelchTest, MatchesASmallUnequalExample) {
  // x = 1..4 (mean 2.5, var 5/3), y = 2, 4, .., 12 (mean 7, var 14): t = -4.5 / sqrt(5/12 + 14/6).
  const WelchTest w = welch_test({1, 2, 3, 4}, {2, 4, 6, 8, 10, 12});
  EXPECT_NEAR(w.t, -2.7136021011998728, 1e-12);
  EXPECT_NEAR(w.df, 6.59467097295115, 1e-10);
  EXPECT_NEAR(w.p, 0.03182444378084138, 1e-10);
  const WelchTest swapped = welch_test({2, 4, 6, 8, 10, 12}, {1, 2, 3, 4});
  EXPECT_NEAR(swapped.t, -w.t, 1e-15);
  EXPECT_EQ(swapped.p, w.p);
}

TEST(WelchTest, FalsePositiveRateOverSplitsOfOneDistributionIsAlpha) {
  // Henderson et al.: split 10 seeds of one algorithm into two halves of 5. With 4,000 splits the
  // rate's standard error is 0.34%, so [3.5%, 6.5%] holds a correct test's 5% with near certainty.
  std::mt19937_64 rng(31);
  std::normal_distribution<double> g(1.0, 3.0);
  const int trials = 4000;
  int rejected = 0;
  std::vector<double> x(5), y(5);
  for (int k = 0; k < trials; ++k) {
    for (double& v : x) v = g(rng);
    for (double& v : y) v = g(rng);
    rejected += welch_test(x, y).p < 0.05 ? 1 : 0;
  }
  EXPECT_GE(rejected, 140);
  EXPECT_LE(rejected, 260);
}

TEST(WelchTest, RefusesTooFewOrConstantScores) {
  EXPECT_THROW(welch_test({1}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(welch_test({1, 1}, {2, 2}), std::invalid_argument);
  EXPECT_THROW(welch_test({1, INFINITY}, {2, 3}), std::invalid_argument);
  EXPECT_NO_THROW(welch_test({1, 1}, {2, 3}));  // one constant sample is fine
}

}  // namespace
}  // namespace saunter::analysis::stats
