#pragma once
/// Welch's unequal-variance t-test of two independent samples (Welch 1947): t from the difference
/// of the means over its standard error, the Welch-Satterthwaite degrees of freedom, and the
/// two-sided p-value from Student's t. Colas, Sigaud and Oudeyer (2018) measure its false-positive
/// rate on RL returns near alpha; it assumes finite scores, so censored runs are refused.
#include <vector>

namespace saunter::analysis::stats {

struct WelchTest {
  double difference = 0.0;  ///< mean(x) - mean(y)
  double t = 0.0;           ///< difference / sqrt(var(x)/n + var(y)/m)
  double df = 0.0;          ///< (vx/n + vy/m)^2 / ((vx/n)^2/(n-1) + (vy/m)^2/(m-1))
  double p = 1.0;           ///< two-sided P(|T_df| >= |t|)
};

/// Throws std::invalid_argument unless both samples have >= 2 finite scores and not both zero
/// variance (then t is undefined).
WelchTest welch_test(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace saunter::analysis::stats
