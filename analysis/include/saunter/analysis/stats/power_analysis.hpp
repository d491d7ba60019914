#pragma once
/// How many seeds per group a comparison needs (Colas, Sigaud and Oudeyer 2018): two equal groups,
/// a two-sided test at level alpha, and the chance `power` of detecting a true difference.
/// Each returns a whole number of seeds, or +inf when the difference is zero (nothing separates).

namespace saunter::analysis::stats {

/// Welch's test on means: the normal approximation n = (z_{1-alpha/2} + z_power)^2 (sd_x^2 +
/// sd_y^2) / d^2, then refined with Student t quantiles at the Welch-Satterthwaite df of two groups
/// of n, df = (n - 1) (sd_x^2 + sd_y^2)^2 / (sd_x^4 + sd_y^4), until n is stable (the usual
/// approximate t-test sample size; within one seed of the noncentral-t answer: d = sd gives 17,
/// d = sd / 2 gives 64). At least 2.
double seeds_for_difference(double difference, double sd_x, double sd_y, double alpha, double power);

/// The normal approximation alone (the closed form above before the t refinement), not rounded.
double seeds_for_difference_normal(double difference, double sd_x, double sd_y, double alpha, double power);

/// The Mann-Whitney test on P(X > Y) = p (Noether 1987, equal groups): n = (z_{1-alpha/2} +
/// z_power)^2 / (6 (p - 1/2)^2), rounded up; at least 2. Rank-based, so it applies to censored
/// times to a threshold.
double seeds_for_improvement(double probability, double alpha, double power);

}  // namespace saunter::analysis::stats
