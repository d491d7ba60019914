#pragma once
/// The probability of improvement of rliable: P(X > Y), the chance that a run of X scores above a
/// run of Y, estimated per stratum by the Mann-Whitney U statistic over n m (ties count 1/2) and
/// averaged over strata. Rank-based, so censored runs (+inf) count as above every finite score and
/// tie with each other.
#include "saunter/analysis/stats/stratified_bootstrap.hpp"

namespace saunter::analysis::stats {

/// P(X > Y) + P(X = Y) / 2 over the pairs of each stratum, averaged over strata; x and y must
/// have the same number of strata, none empty.
double probability_of_improvement(const StratifiedSample& x, const StratifiedSample& y);

/// The estimate and its bootstrap interval (x and y resampled independently within each stratum).
ConfidenceInterval probability_of_improvement_interval(const StratifiedSample& x, const StratifiedSample& y,
                                                       const BootstrapOptions& options);

}  // namespace saunter::analysis::stats
