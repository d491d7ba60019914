// The permutation test of P(X > Y) = 1/2: exact small cases (3 runs against 3 can never reach 5%),
// separated samples, and a false-positive rate at most alpha over same-distribution splits.
#include "saunter/analysis/stats/permutation_test.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace saunter::analysis::stats {
namespace {

TEST(PermutationTest, ThreeAgainstThreeCannotReachFivePercent) {
  // Completely separated: only 2 of the C(6, 3) = 20 labellings are as extreme, p = 0.1.
  const double p = improvement_permutation_p({{4, 5, 6}}, {{1, 2, 3}}, 20000, 1);
  EXPECT_NEAR(p, 0.1, 0.01);
  // censored runs tie with each other and lie above the rest: still just 2 of 20
  EXPECT_NEAR(improvement_permutation_p({{INFINITY, INFINITY, 9}}, {{1, 2, 3}}, 20000, 1), 0.1, 0.01);
}

TEST(PermutationTest, SeparatesTenAgainstTen) {
  // 2 / C(20, 10) = 1.1e-5: every relabelling but the observed one is less extreme.
  const StratifiedSample lo{{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}}, hi{{11, 12, 13, 14, 15, 16, 17, 18, 19, 20}};
  EXPECT_LT(improvement_permutation_p(hi, lo, 2000, 3), 0.001);
  EXPECT_EQ(improvement_permutation_p(lo, lo, 200, 3), 1.0);  // identical samples: every relabelling counts
}

TEST(PermutationTest, FalsePositiveRateIsAtMostAlpha) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  int rejected = 0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    StratifiedSample x{std::vector<double>(8)}, y{std::vector<double>(8)};
    for (double& v : x[0]) v = g(rng);
    for (double& v : y[0]) v = g(rng);
    rejected += improvement_permutation_p(x, y, 999, static_cast<std::uint64_t>(k)) < 0.05 ? 1 : 0;
  }
  // 5% of 400 is 20 (standard error 4.4); a test that is too liberal lands well above 35.
  EXPECT_LE(rejected, 35);
  EXPECT_GE(rejected, 5);
}

}  // namespace
}  // namespace saunter::analysis::stats
