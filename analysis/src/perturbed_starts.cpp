#include "saunter/analysis/perturbed_starts.hpp"

#include <random>
#include <stdexcept>

#include "saunter/util/format.hpp"

namespace saunter::analysis {
namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from the top 53 bits.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

constexpr int kMaxDraws = 1000;

}  // namespace

std::vector<StateVector> perturbed_starts(const WalkerModel& model, const StateVector& gait, double slope, int count,
                                          double perturbation, std::uint64_t seed, std::uint64_t stream) {
  std::mt19937_64 rng(splitmix(splitmix(seed) ^ (0x632be59bd9b4e019ULL * (stream + 1))));
  std::vector<StateVector> out;
  for (int j = 0; j < count; ++j) {
    StateVector s;
    int draws = 0;
    do {
      if (++draws > kMaxDraws)
        throw std::invalid_argument("no valid perturbed start at slope " + format_g(slope) + " (perturbation " +
                                    format_g(perturbation) + ")");
      s = gait;
      for (Eigen::Index i = 0; i < s.size(); ++i) s[i] *= 1.0 + perturbation * (2.0 * uniform01(rng) - 1.0);
    } while (model.invalid_start(s, slope));
    out.push_back(s);
  }
  return out;
}

}  // namespace saunter::analysis
