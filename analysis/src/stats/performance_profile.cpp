#include "saunter/analysis/stats/performance_profile.hpp"

#include <algorithm>
#include <stdexcept>

namespace saunter::analysis::stats {
namespace {

void fractions_into(const StratifiedSample& sample, const std::vector<double>& thresholds, std::vector<double>& out) {
  std::fill(out.begin(), out.end(), 0.0);
  std::vector<double> v;
  for (const auto& stratum : sample) {
    v = stratum;
    std::sort(v.begin(), v.end());
    for (std::size_t j = 0; j < thresholds.size(); ++j) {
      const auto above = v.end() - std::upper_bound(v.begin(), v.end(), thresholds[j]);
      out[j] += static_cast<double>(above) / static_cast<double>(v.size());
    }
  }
  for (double& f : out) f /= static_cast<double>(sample.size());
}

}  // namespace

std::vector<double> fraction_above(const StratifiedSample& sample, const std::vector<double>& thresholds) {
  if (sample.empty()) throw std::invalid_argument("fraction_above: no strata");
  for (const auto& s : sample)
    if (s.empty()) throw std::invalid_argument("fraction_above: an empty stratum");
  std::vector<double> out(thresholds.size());
  fractions_into(sample, thresholds, out);
  return out;
}

PerformanceProfile performance_profile(const StratifiedSample& sample, const std::vector<double>& thresholds,
                                       const BootstrapOptions& options) {
  PerformanceProfile p;
  p.thresholds = thresholds;
  p.fraction = bootstrap_intervals(sample, thresholds.size(), [&](const StratifiedSample& s, std::vector<double>& out) {
    fractions_into(s, thresholds, out);
  }, options);
  return p;
}

}  // namespace saunter::analysis::stats
