#pragma once
/// A seeded permutation test of P(X > Y) = 1/2 (the Mann-Whitney test, ties and censored runs
/// included): the runs of x and y are pooled within each stratum and relabelled at random, and
/// the p-value is the share of relabellings whose |P - 1/2| is at least the observed one, counting
/// the observed labelling itself ((1 + hits) / (1 + permutations)), so that its false-positive
/// rate is at most alpha at any run count. The percentile bootstrap is not: with 3 runs a group its
/// 95% interval covers the truth about 75% of the time (docs/learning.md), so verdicts ask both.
#include <cstdint>

#include "saunter/analysis/stats/stratified_bootstrap.hpp"

namespace saunter::analysis::stats {

/// The two-sided p-value of P(X > Y) = 1/2 from `permutations` seeded relabellings (>= 1). With
/// n and m runs the smallest p it can give is about 2 / C(n + m, n) (0.1 for 3 and 3).
double improvement_permutation_p(const StratifiedSample& x, const StratifiedSample& y, long permutations,
                                 std::uint64_t seed);

}  // namespace saunter::analysis::stats
