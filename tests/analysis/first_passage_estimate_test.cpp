// The Monte Carlo MFPT estimator against hand-computed values: Clopper-Pearson bounds of 0, 1, 5
// and 10 falls in 10 steps (closed forms and the published table), the incomplete beta against
// binomial sums, many falls against the Poisson (Wilson-Hilferty) limit, and the input checks.
#include "saunter/analysis/first_passage_estimate.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter::analysis {
namespace {

double binomial_cdf(long k, long n, double p) {  // P(X <= k), X ~ Bin(n, p)
  double s = 0.0;
  for (long i = 0; i <= k; ++i)
    s += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + i * std::log(p) +
                  (n - i) * std::log1p(-p));
  return s;
}

TEST(IncompleteBeta, IsTheBinomialTail) {
  // I_p(k, n - k + 1) = P(Bin(n, p) >= k).
  EXPECT_NEAR(regularized_incomplete_beta(2, 3, 0.4), 1 - 0.6 * 0.6 * 0.6 * 0.6 - 4 * 0.4 * 0.6 * 0.6 * 0.6, 1e-14);
  for (double p : {0.01, 0.3, 0.7, 0.99})
    EXPECT_NEAR(regularized_incomplete_beta(7, 24, p), 1.0 - binomial_cdf(6, 30, p), 1e-13) << p;
  EXPECT_NEAR(beta_quantile(2, 3, regularized_incomplete_beta(2, 3, 0.4)), 0.4, 1e-14);
}

TEST(FirstPassageEstimate, NoFallsGivesALowerBoundOnly) {
  const FirstPassageEstimate e = estimate_first_passage(0, 10.0);
  EXPECT_EQ(e.fall_rate, 0.0);
  EXPECT_TRUE(std::isinf(e.mfpt));
  EXPECT_TRUE(std::isinf(e.mfpt_hi));
  EXPECT_EQ(e.rate_lo, 0.0);
  // (1 - p)^10 = 0.025: p = 1 - 0.025^(1/10) = 0.30850 (Clopper-Pearson's table: 0.3085).
  EXPECT_NEAR(e.rate_hi, 1.0 - std::pow(0.025, 0.1), 1e-14);
  EXPECT_NEAR(e.mfpt_lo, 1.0 / 0.308497, 1e-4);
}

TEST(FirstPassageEstimate, EveryWalkFallingAtOnce) {
  // Ten walks, each falling on its first step: p^10 = 0.025 at the lower bound, p = 1 above.
  const FirstPassageEstimate e = estimate_first_passage(std::vector<WalkOutcome>(10, WalkOutcome{1, true}));
  EXPECT_EQ(e.walks, 10);
  EXPECT_EQ(e.falls, 10);
  EXPECT_EQ(e.mfpt, 1.0);
  EXPECT_EQ(e.rate_hi, 1.0);
  EXPECT_EQ(e.mfpt_lo, 1.0);
  EXPECT_NEAR(e.rate_lo, std::pow(0.025, 0.1), 1e-14);
  EXPECT_NEAR(e.mfpt_hi, 1.0 / 0.691503, 1e-5);
}

TEST(FirstPassageEstimate, OneAndFiveFallsInTen) {
  const FirstPassageEstimate one = estimate_first_passage(1, 10.0);
  EXPECT_NEAR(one.rate_lo, 1.0 - std::pow(0.975, 0.1), 1e-14);  // (1 - p)^10 = 0.975
  EXPECT_NEAR(binomial_cdf(1, 10, one.rate_hi), 0.025, 1e-13);    // P(X <= 1) = 0.025
  EXPECT_NEAR(one.rate_lo, 0.0025, 5e-5);                          // the table: (0.0025, 0.4450)
  EXPECT_NEAR(one.rate_hi, 0.4450, 5e-5);
  EXPECT_EQ(one.mfpt, 10.0);
  const FirstPassageEstimate five = estimate_first_passage(5, 10.0);
  EXPECT_NEAR(five.rate_lo, 0.1871, 5e-5);  // the table: (0.1871, 0.8129)
  EXPECT_NEAR(five.rate_hi, 0.8129, 5e-5);
  EXPECT_NEAR(five.rate_lo + five.rate_hi, 1.0, 1e-13);  // symmetric at F = T/2
}

TEST(FirstPassageEstimate, WalksWithCensoring) {
  // Falls at steps 3 and 5, one walk stopped at 10 steps: F = 2, T = 18.
  const FirstPassageEstimate e = estimate_first_passage({{3, true}, {5, true}, {10, false}});
  EXPECT_EQ(e.walks, 3);
  EXPECT_EQ(e.falls, 2);
  EXPECT_EQ(e.exposure, 18.0);
  EXPECT_DOUBLE_EQ(e.fall_rate, 2.0 / 18.0);
  EXPECT_DOUBLE_EQ(e.mfpt, 9.0);
  EXPECT_LT(e.mfpt_lo, 9.0);
  EXPECT_GT(e.mfpt_hi, 9.0);
  EXPECT_NEAR(binomial_cdf(2, 18, e.rate_hi), 0.025, 1e-12);
  EXPECT_NEAR(1.0 - binomial_cdf(1, 18, e.rate_lo), 0.025, 1e-12);
}

TEST(FirstPassageEstimate, ManyFallsApproachThePoissonInterval) {
  // F = 1000 in T = 10^7 steps: the chi-square bounds chi2(2F)/(2T), chi2(2F + 2)/(2T) by
  // Wilson-Hilferty (relative error ~1e-5 here); the binomial differs from Poisson by O(F/T).
  const double f = 1000, t = 1e7, z = 1.959963984540054;
  auto wh = [](double k, double zq) { return k * std::pow(1 - 2 / (9 * k) + zq * std::sqrt(2 / (9 * k)), 3); };
  const FirstPassageEstimate e = estimate_first_passage(1000, t, 0.95);
  EXPECT_NEAR(e.rate_lo / (wh(2 * f, -z) / (2 * t)), 1.0, 3e-4);
  EXPECT_NEAR(e.rate_hi / (wh(2 * f + 2, z) / (2 * t)), 1.0, 3e-4);
  EXPECT_DOUBLE_EQ(e.mfpt, 1e4);
  // A 99% interval contains the 95% one.
  const FirstPassageEstimate w = estimate_first_passage(1000, t, 0.99);
  EXPECT_LT(w.mfpt_lo, e.mfpt_lo);
  EXPECT_GT(w.mfpt_hi, e.mfpt_hi);
}

TEST(FirstPassageEstimate, RefusesImpossibleCounts) {
  EXPECT_THROW(estimate_first_passage(3, 2.0), std::invalid_argument);
  EXPECT_THROW(estimate_first_passage(-1, 2.0), std::invalid_argument);
  EXPECT_THROW(estimate_first_passage(1, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(estimate_first_passage({{0, true}}), std::invalid_argument);
  EXPECT_THROW(estimate_first_passage({{-2, false}}), std::invalid_argument);
  const FirstPassageEstimate none = estimate_first_passage(std::vector<WalkOutcome>{});
  EXPECT_TRUE(std::isnan(none.mfpt));
}

}  // namespace
}  // namespace saunter::analysis
