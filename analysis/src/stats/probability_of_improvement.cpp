#include "saunter/analysis/stats/probability_of_improvement.hpp"

#include <algorithm>
#include <stdexcept>

namespace saunter::analysis::stats {

double probability_of_improvement(const StratifiedSample& x, const StratifiedSample& y) {
  if (x.empty() || x.size() != y.size())
    throw std::invalid_argument("probability_of_improvement: x and y need the same, non-zero number of strata");
  double total = 0.0;
  std::vector<double> ys;
  for (std::size_t s = 0; s < x.size(); ++s) {
    if (x[s].empty() || y[s].empty()) throw std::invalid_argument("probability_of_improvement: an empty stratum");
    ys = y[s];
    std::sort(ys.begin(), ys.end());
    // U = #{y < x} + #{y = x} / 2 over the pairs, counted for each x by binary search.
    double u = 0.0;
    for (double xi : x[s]) {
      const auto lo = std::lower_bound(ys.begin(), ys.end(), xi), hi = std::upper_bound(lo, ys.end(), xi);
      u += static_cast<double>(lo - ys.begin()) + 0.5 * static_cast<double>(hi - lo);
    }
    total += u / (static_cast<double>(x[s].size()) * static_cast<double>(ys.size()));
  }
  return total / static_cast<double>(x.size());
}

ConfidenceInterval probability_of_improvement_interval(const StratifiedSample& x, const StratifiedSample& y,
                                                       const BootstrapOptions& options) {
  if (x.size() != y.size())
    throw std::invalid_argument("probability_of_improvement: x and y need the same number of strata");
  return bootstrap_interval(x, y, [](const StratifiedSample& p, const StratifiedSample& q) {
    return probability_of_improvement(p, q);
  }, options);
}

}  // namespace saunter::analysis::stats
