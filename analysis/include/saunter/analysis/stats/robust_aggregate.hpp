#pragma once
/// Robust aggregates of scores over runs (rliable): the median and the interquartile mean (IQM,
/// the mean of the middle half of the runs), pooled over every stratum, each with its stratified
/// bootstrap interval. Both are rank-based enough for censored runs (+inf): the aggregate is +inf
/// ("censored") exactly when the runs it averages reach into the censored ones.
#include <string>
#include <vector>

#include "saunter/analysis/stats/stratified_bootstrap.hpp"

namespace saunter::analysis::stats {

/// The median of the pooled scores (mean of the two middle ones for an even count).
double median(const StratifiedSample& sample);
/// The interquartile mean of the pooled scores: floor(n / 4) are dropped at each end and the rest
/// averaged (scipy.stats.trim_mean(x, 0.25), as rliable computes it; for n < 4 the plain mean).
double interquartile_mean(const StratifiedSample& sample);

/// Which aggregate a comparison reports.
enum class Aggregate { iqm, median };
/// "iqm" or "median"; std::invalid_argument naming the allowed ones for anything else.
Aggregate parse_aggregate(const std::string& name);
std::string to_string(Aggregate a);
/// The aggregate itself on a sample.
double aggregate(Aggregate a, const StratifiedSample& sample);

/// The aggregate and its stratified percentile bootstrap interval.
ConfidenceInterval aggregate_interval(Aggregate a, const StratifiedSample& sample, const BootstrapOptions& options);
inline ConfidenceInterval iqm_interval(const StratifiedSample& s, const BootstrapOptions& o) {
  return aggregate_interval(Aggregate::iqm, s, o);
}
inline ConfidenceInterval median_interval(const StratifiedSample& s, const BootstrapOptions& o) {
  return aggregate_interval(Aggregate::median, s, o);
}

/// aggregate(x) - aggregate(y) and its interval (x and y resampled independently). NaN where both
/// are censored.
ConfidenceInterval aggregate_difference(Aggregate a, const StratifiedSample& x, const StratifiedSample& y,
                                        const BootstrapOptions& options);

}  // namespace saunter::analysis::stats
