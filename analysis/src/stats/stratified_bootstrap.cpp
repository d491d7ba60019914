#include "saunter/analysis/stats/stratified_bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "saunter/util/parallel.hpp"
#include "saunter/util/seed_mix.hpp"

namespace saunter::analysis::stats {
namespace {

// splitmix64, and unbiased indices by rejection: our own rather than a <random> distribution, whose
// algorithm differs between standard libraries, so a seed gives the same interval everywhere.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n), Lemire's multiply-shift with rejection (unbiased, almost never divides).
  std::size_t below(std::size_t n) {
    __extension__ typedef unsigned __int128 u128;  // GCC and Clang; -Wpedantic knows no 128-bit type
    const std::uint64_t m = n;
    u128 x = static_cast<u128>(next()) * m;
    if (static_cast<std::uint64_t>(x) < m) {
      const std::uint64_t reject = (0 - m) % m;
      while (static_cast<std::uint64_t>(x) < reject) x = static_cast<u128>(next()) * m;
    }
    return static_cast<std::size_t>(x >> 64);
  }

 private:
  std::uint64_t s_;
};

void check_sample(const StratifiedSample& s, const char* what) {
  if (s.empty()) throw std::invalid_argument(std::string("bootstrap: ") + what + " has no strata");
  for (const auto& stratum : s) {
    if (stratum.empty()) throw std::invalid_argument(std::string("bootstrap: ") + what + " has an empty stratum");
    for (double v : stratum)
      if (std::isnan(v)) throw std::invalid_argument(std::string("bootstrap: ") + what + " has a NaN score");
  }
}

void resample(const StratifiedSample& from, StratifiedSample& to, Draws& draws) {
  for (std::size_t s = 0; s < from.size(); ++s)
    for (double& v : to[s]) v = from[s][draws.below(from[s].size())];
}

// body(r, draws) for every resample r, each with the generator of (seed, r), in blocks spread over
// the thread budget; make_state() gives each block its own buffers.
template <class MakeState, class Body>
void for_each_resample(const BootstrapOptions& o, MakeState make_state, Body body) {
  constexpr long block = 256;
  const long blocks = (o.resamples + block - 1) / block;
  parallel_for(blocks, ParallelOptions{o.threads, nullptr}, [&](long b) {
    auto state = make_state();
    for (long r = b * block; r < std::min(o.resamples, (b + 1) * block); ++r) {
      Draws draws(derive_seed(o.seed, static_cast<std::uint64_t>(r)));
      body(r, draws, state);
    }
  });
}

ConfidenceInterval percentile_interval(double estimate, std::vector<double>& values, double confidence) {
  for (double v : values)
    if (std::isnan(v)) return {estimate, NAN, NAN};
  std::sort(values.begin(), values.end());
  const double tail = 0.5 * (1.0 - confidence);
  return {estimate, sorted_quantile(values, tail), sorted_quantile(values, 1.0 - tail)};
}

}  // namespace

void BootstrapOptions::validate() const {
  if (resamples < 1) throw std::invalid_argument("bootstrap: resamples must be at least 1");
  if (!(confidence > 0.0 && confidence < 1.0)) throw std::invalid_argument("bootstrap: confidence must be in (0, 1)");
  if (threads < 0) throw std::invalid_argument("bootstrap: threads must be >= 0");
}

double sorted_quantile(const std::vector<double>& v, double q) {
  if (v.empty() || !(q >= 0.0 && q <= 1.0)) throw std::invalid_argument("sorted_quantile: needs values and q in [0, 1]");
  const double h = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  const double f = h - static_cast<double>(i);
  if (i + 1 >= v.size() || f == 0.0) return v[i];
  const double a = v[i], b = v[i + 1];
  if (std::isinf(b)) return b;  // a censored neighbour: the quantile lies among the censored
  return a + f * (b - a);
}

ConfidenceInterval bootstrap_interval(const StratifiedSample& sample, const SampleStatistic& statistic,
                                      const BootstrapOptions& o) {
  o.validate();
  check_sample(sample, "sample");
  std::vector<double> values(static_cast<std::size_t>(o.resamples));
  for_each_resample(o, [&] { return sample; }, [&](long r, Draws& d, StratifiedSample& buf) {
    resample(sample, buf, d);
    values[static_cast<std::size_t>(r)] = statistic(buf);
  });
  return percentile_interval(statistic(sample), values, o.confidence);
}

ConfidenceInterval bootstrap_interval(const StratifiedSample& x, const StratifiedSample& y,
                                      const PairStatistic& statistic, const BootstrapOptions& o) {
  o.validate();
  check_sample(x, "x");
  check_sample(y, "y");
  std::vector<double> values(static_cast<std::size_t>(o.resamples));
  using Pair = std::pair<StratifiedSample, StratifiedSample>;
  for_each_resample(o, [&] { return Pair{x, y}; }, [&](long r, Draws& d, Pair& buf) {
    resample(x, buf.first, d);
    resample(y, buf.second, d);
    values[static_cast<std::size_t>(r)] = statistic(buf.first, buf.second);
  });
  return percentile_interval(statistic(x, y), values, o.confidence);
}

std::vector<ConfidenceInterval> bootstrap_intervals(const StratifiedSample& sample, std::size_t k,
                                                    const ProfileStatistic& statistic, const BootstrapOptions& o) {
  o.validate();
  check_sample(sample, "sample");
  const auto n = static_cast<std::size_t>(o.resamples);
  std::vector<double> values(n * k);  // entry j of resample r at j * n + r
  using State = std::pair<StratifiedSample, std::vector<double>>;
  for_each_resample(o, [&] { return State{sample, std::vector<double>(k)}; }, [&](long r, Draws& d, State& buf) {
    resample(sample, buf.first, d);
    statistic(buf.first, buf.second);
    for (std::size_t j = 0; j < k; ++j) values[j * n + static_cast<std::size_t>(r)] = buf.second.at(j);
  });
  std::vector<double> estimate(k);
  statistic(sample, estimate);
  std::vector<ConfidenceInterval> out;
  std::vector<double> column(n);
  for (std::size_t j = 0; j < k; ++j) {
    std::copy(values.begin() + static_cast<long>(j * n), values.begin() + static_cast<long>((j + 1) * n), column.begin());
    out.push_back(percentile_interval(estimate.at(j), column, o.confidence));
  }
  return out;
}

}  // namespace saunter::analysis::stats
