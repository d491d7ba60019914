#pragma once
/// The stratified bootstrap of rliable (Agarwal et al., NeurIPS 2021): a sample is a set of strata
/// (tasks), each holding the scores of its runs; a resample draws, within each stratum, as many
/// runs as it has, with replacement, so that every task keeps its weight. Intervals are percentile
/// intervals of the statistic over the resamples. Resample r draws from its own generator, seeded
/// by (seed, r), so the result depends on the seed alone, not on the thread count.
#include <cstdint>
#include <functional>
#include <vector>

namespace saunter::analysis::stats {

/// Scores of runs, one vector per stratum (task). +inf is allowed (a censored run: one that never
/// reached a threshold counts as slower than any that did); NaN is refused.
using StratifiedSample = std::vector<std::vector<double>>;

struct BootstrapOptions {
  long resamples = 50000;    ///< >= 1
  double confidence = 0.95;  ///< of the two-sided percentile interval, in (0, 1)
  std::uint64_t seed = 1;    ///< every draw comes from it
  int threads = 1;           ///< thread budget (0: all cores); the result does not depend on it

  /// std::invalid_argument naming the field out of range.
  void validate() const;
};

/// A statistic and its percentile interval. lo or hi are +inf when that quantile of the resampled
/// statistic is censored; NaN when the statistic was undefined (NaN) on some resample.
struct ConfidenceInterval {
  double estimate = 0.0, lo = 0.0, hi = 0.0;
};

/// A statistic of one stratified sample / of two (x against y).
using SampleStatistic = std::function<double(const StratifiedSample&)>;
using PairStatistic = std::function<double(const StratifiedSample&, const StratifiedSample&)>;
/// A statistic with several values (a performance profile: one per threshold), written to `out`.
using ProfileStatistic = std::function<void(const StratifiedSample&, std::vector<double>& out)>;

/// The statistic on `sample` and its stratified percentile bootstrap interval. Throws
/// std::invalid_argument for an empty sample or stratum, or a NaN score.
ConfidenceInterval bootstrap_interval(const StratifiedSample& sample, const SampleStatistic& statistic,
                                      const BootstrapOptions& options);

/// The same for a statistic of two independent samples: each is resampled on its own (x from the
/// generator's first draws, y after them), stratum by stratum.
ConfidenceInterval bootstrap_interval(const StratifiedSample& x, const StratifiedSample& y,
                                      const PairStatistic& statistic, const BootstrapOptions& options);

/// A statistic of `values` entries: each entry's estimate and interval (the bands of a profile).
std::vector<ConfidenceInterval> bootstrap_intervals(const StratifiedSample& sample, std::size_t values,
                                                    const ProfileStatistic& statistic,
                                                    const BootstrapOptions& options);

/// The q-quantile (q in [0, 1]) of sorted `v` with linear interpolation between order statistics
/// (numpy's default), +inf where it reaches censored entries. v must be non-empty and sorted.
double sorted_quantile(const std::vector<double>& v, double q);

/// The sample as one stratum (all runs of one task).
inline StratifiedSample one_stratum(std::vector<double> v) { return StratifiedSample{std::move(v)}; }

}  // namespace saunter::analysis::stats
