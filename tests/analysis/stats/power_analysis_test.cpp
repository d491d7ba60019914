// The power analysis against its closed form, the published t-test sample sizes, a simulation of
// the power it promises, and Noether's formula for P(X > Y).
#include "saunter/analysis/stats/power_analysis.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "saunter/analysis/stats/welch_test.hpp"

namespace saunter::analysis::stats {
namespace {

TEST(PowerAnalysis, NormalApproximationIsTheClosedForm) {
  // n = (z_.975 + z_.8)^2 (sd_x^2 + sd_y^2) / d^2 with z_.975 = 1.959964, z_.8 = 0.841621.
  const double z = 1.959963984540054 + 0.8416212335729143;
  EXPECT_NEAR(seeds_for_difference_normal(1.0, 1.0, 1.0, 0.05, 0.8), 2 * z * z, 1e-12);
  EXPECT_NEAR(seeds_for_difference_normal(0.5, 1.0, 2.0, 0.05, 0.8), z * z * 5 / 0.25, 1e-10);
  EXPECT_TRUE(std::isinf(seeds_for_difference_normal(0.0, 1.0, 1.0, 0.05, 0.8)));
}

TEST(PowerAnalysis, TRefinementGivesThePublishedSampleSizes) {
  // Cohen's tables (two-sided, alpha 0.05, power 0.8): d = 1 sd needs 17 per group, d = 0.5 sd 64,
  // d = 0.8 sd 26.
  EXPECT_EQ(seeds_for_difference(1.0, 1.0, 1.0, 0.05, 0.8), 17.0);
  EXPECT_EQ(seeds_for_difference(0.5, 1.0, 1.0, 0.05, 0.8), 64.0);
  EXPECT_EQ(seeds_for_difference(0.8, 1.0, 1.0, 0.05, 0.8), 26.0);
  EXPECT_EQ(seeds_for_difference(10.0, 1.0, 1.0, 0.05, 0.8), 2.0);
  EXPECT_EQ(seeds_for_difference(1.0, 0.0, 0.0, 0.05, 0.8), 2.0);
  EXPECT_THROW(seeds_for_difference(1.0, 1.0, 1.0, 0.0, 0.8), std::invalid_argument);
  EXPECT_THROW(seeds_for_difference(1.0, -1.0, 1.0, 0.05, 0.8), std::invalid_argument);
}

TEST(PowerAnalysis, SimulatedWelchPowerIsWhatItPromised) {
  // Unequal sds 1 and 2, difference 1.2: with the n it gives, Welch's test at 5% should reject in
  // about 80% of 2,000 simulated comparisons (standard error 0.9%); with half of n, far fewer.
  const double n = seeds_for_difference(1.2, 1.0, 2.0, 0.05, 0.8);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gx(1.2, 1.0), gy(0.0, 2.0);
  auto power_at = [&](std::size_t m) {
    int hits = 0;
    std::vector<double> x(m), y(m);
    for (int k = 0; k < 2000; ++k) {
      for (double& v : x) v = gx(rng);
      for (double& v : y) v = gy(rng);
      hits += welch_test(x, y).p < 0.05 ? 1 : 0;
    }
    return hits / 2000.0;
  };
  const double at_n = power_at(static_cast<std::size_t>(n));
  EXPECT_GE(at_n, 0.77);
  EXPECT_LE(at_n, 0.86);
  EXPECT_LT(power_at(static_cast<std::size_t>(n / 2)), 0.6);
}

TEST(PowerAnalysis, NoetherForProbabilityOfImprovement) {
  // n = (z_.975 + z_.8)^2 / (6 (p - 1/2)^2): p = 0.75 gives 7.849 / 0.375 = 20.93, so 21.
  EXPECT_EQ(seeds_for_improvement(0.75, 0.05, 0.8), 21.0);
  EXPECT_EQ(seeds_for_improvement(0.25, 0.05, 0.8), 21.0);
  EXPECT_EQ(seeds_for_improvement(1.0, 0.05, 0.8), 6.0);  // 7.849 / 1.5 = 5.23
  EXPECT_TRUE(std::isinf(seeds_for_improvement(0.5, 0.05, 0.8)));
  EXPECT_THROW(seeds_for_improvement(1.5, 0.05, 0.8), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::analysis::stats
