#include "saunter/analysis/stats/robust_aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace saunter::analysis::stats {
namespace {

// The pooled scores in a per-thread buffer: the bootstrap calls these once per resample.
std::vector<double>& pooled(const StratifiedSample& s) {
  thread_local std::vector<double> v;
  v.clear();
  for (const auto& stratum : s) v.insert(v.end(), stratum.begin(), stratum.end());
  if (v.empty()) throw std::invalid_argument("aggregate: no scores");
  return v;
}

}  // namespace

double median(const StratifiedSample& sample) {
  std::vector<double>& v = pooled(sample);
  const std::size_t n = v.size();
  const auto upper = v.begin() + static_cast<long>(n / 2);
  std::nth_element(v.begin(), upper, v.end());
  if (n % 2) return *upper;
  // Written so that a censored upper middle gives +inf, not inf - inf.
  return std::isinf(*upper) ? *upper : 0.5 * (*std::max_element(v.begin(), upper) + *upper);
}

double interquartile_mean(const StratifiedSample& sample) {
  std::vector<double>& v = pooled(sample);
  const std::size_t n = v.size(), cut = n / 4;
  // Two selections put the middle n - 2 cut scores (in some order) at [cut, n - cut).
  const auto lo = v.begin() + static_cast<long>(cut), hi = v.begin() + static_cast<long>(n - cut);
  if (cut > 0) {
    std::nth_element(v.begin(), lo, v.end());
    std::nth_element(lo, hi, v.end());
  }
  double sum = 0.0;
  for (auto it = lo; it != hi; ++it) sum += *it;
  return sum / static_cast<double>(n - 2 * cut);
}

Aggregate parse_aggregate(const std::string& name) {
  if (name == "iqm") return Aggregate::iqm;
  if (name == "median") return Aggregate::median;
  throw std::invalid_argument("unknown statistic '" + name + "': expected iqm or median");
}

std::string to_string(Aggregate a) { return a == Aggregate::iqm ? "iqm" : "median"; }

double aggregate(Aggregate a, const StratifiedSample& sample) {
  return a == Aggregate::iqm ? interquartile_mean(sample) : median(sample);
}

ConfidenceInterval aggregate_interval(Aggregate a, const StratifiedSample& sample, const BootstrapOptions& options) {
  return bootstrap_interval(sample, [a](const StratifiedSample& s) { return aggregate(a, s); }, options);
}

ConfidenceInterval aggregate_difference(Aggregate a, const StratifiedSample& x, const StratifiedSample& y,
                                        const BootstrapOptions& options) {
  return bootstrap_interval(
      x, y, [a](const StratifiedSample& p, const StratifiedSample& q) { return aggregate(a, p) - aggregate(a, q); },
      options);
}

}  // namespace saunter::analysis::stats
