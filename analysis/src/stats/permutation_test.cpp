#include "saunter/analysis/stats/permutation_test.hpp"

#include <cmath>
#include <algorithm>
#include <stdexcept>

#include "saunter/analysis/stats/probability_of_improvement.hpp"
#include "saunter/util/seed_mix.hpp"

namespace saunter::analysis::stats {

double improvement_permutation_p(const StratifiedSample& x, const StratifiedSample& y, long permutations,
                                 std::uint64_t seed) {
  if (permutations < 1) throw std::invalid_argument("permutation test: permutations must be at least 1");
  const double observed = std::abs(probability_of_improvement(x, y) - 0.5);
  StratifiedSample px = x, py = y;
  std::vector<double> pool;
  long hits = 0;
  for (long k = 0; k < permutations; ++k) {
    std::uint64_t s = derive_seed(seed, static_cast<std::uint64_t>(k));
    for (std::size_t j = 0; j < x.size(); ++j) {
      pool = x[j];
      pool.insert(pool.end(), y[j].begin(), y[j].end());
      // Fisher-Yates on splitmix64 draws (portable: no <random> distribution).
      for (std::size_t i = pool.size() - 1; i > 0; --i) {
        s = mix_seed(s);
        std::swap(pool[i], pool[static_cast<std::size_t>(s % (i + 1))]);
      }
      std::copy(pool.begin(), pool.begin() + static_cast<long>(x[j].size()), px[j].begin());
      std::copy(pool.begin() + static_cast<long>(x[j].size()), pool.end(), py[j].begin());
    }
    // A tolerance, so that a relabelling with the observed statistic counts despite rounding.
    hits += std::abs(probability_of_improvement(px, py) - 0.5) >= observed - 1e-12 ? 1 : 0;
  }
  return static_cast<double>(hits + 1) / static_cast<double>(permutations + 1);
}

}  // namespace saunter::analysis::stats
