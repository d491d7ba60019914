#pragma once
/// The performance profile of rliable: for each threshold tau, the fraction of runs whose score
/// exceeds tau (averaged over strata, each stratum weighing the same), with bootstrap bands.
#include <vector>

#include "saunter/analysis/stats/stratified_bootstrap.hpp"

namespace saunter::analysis::stats {

struct PerformanceProfile {
  std::vector<double> thresholds;
  std::vector<ConfidenceInterval> fraction;  ///< fraction of runs with score > threshold, and its band
};

/// The fraction of runs above each threshold, without bands.
std::vector<double> fraction_above(const StratifiedSample& sample, const std::vector<double>& thresholds);

/// The profile at `thresholds` with percentile bootstrap bands (pointwise, one interval per threshold).
PerformanceProfile performance_profile(const StratifiedSample& sample, const std::vector<double>& thresholds,
                                       const BootstrapOptions& options);

}  // namespace saunter::analysis::stats
