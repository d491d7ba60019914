#include "codim2_test_functions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace saunter::analysis::detail {

using Complex = std::complex<double>;

bool is_complex(const Complex& m) { return std::abs(m.imag()) > 1e-9; }

std::vector<std::size_t> critical_multipliers(CurveKind kind, const std::vector<Complex>& mu) {
  std::vector<std::size_t> c;
  double best = INFINITY;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    if (kind == CurveKind::torus) {
      for (std::size_t j = i + 1; j < mu.size(); ++j)
        if (is_complex(mu[i]) && is_complex(mu[j]) && std::abs(mu[i] * mu[j] - 1.0) < best)
          best = std::abs(mu[i] * mu[j] - 1.0), c = {i, j};
    } else {
      const double dist = std::abs(mu[i] - (kind == CurveKind::fold ? 1.0 : -1.0));
      if (dist < best) best = dist, c = {i};
    }
  }
  return c;
}

double critical_distance(CurveKind kind, const std::vector<Complex>& mu) {
  const auto c = critical_multipliers(kind, mu);
  if (c.empty()) return INFINITY;
  if (kind == CurveKind::torus) return std::abs(std::abs(mu[c[0]]) - 1.0);
  return std::abs(mu[c[0]] - (kind == CurveKind::fold ? 1.0 : -1.0));
}

namespace {

// The test functions in fixed slots (NaN where one does not apply): products over the real
// non-critical multipliers of (mu - 1) and (mu + 1), and |mu| - 1 of a complex non-critical one.
constexpr std::array<Codim2Kind, 5> kSlots{Codim2Kind::pd_torus, Codim2Kind::fold_torus, Codim2Kind::fold_flip,
                                           Codim2Kind::resonance_1_2, Codim2Kind::resonance_1_1};

std::array<double, 5> test_functions(CurveKind kind, const std::vector<Complex>& mu) {
  std::array<double, 5> t;
  t.fill(std::numeric_limits<double>::quiet_NaN());
  const auto crit = critical_multipliers(kind, mu);
  double plus = 1.0, minus = 1.0;
  bool any_real = false;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    if (std::find(crit.begin(), crit.end(), i) != crit.end()) continue;
    if (is_complex(mu[i])) {
      if (kind != CurveKind::torus) t[kind == CurveKind::fold ? 1 : 0] = std::abs(mu[i]) - 1.0;
      continue;
    }
    any_real = true, plus *= mu[i].real() - 1.0, minus *= mu[i].real() + 1.0;
  }
  if (!any_real) return t;
  if (kind == CurveKind::period_doubling) t[2] = plus, t[3] = minus;
  if (kind == CurveKind::fold) t[2] = minus, t[4] = plus;
  if (kind == CurveKind::torus) t[0] = minus, t[1] = plus;
  return t;
}

}  // namespace

std::vector<Codim2Crossing> codim2_crossings(CurveKind kind, const std::vector<Complex>& a,
                                             const std::vector<Complex>& b) {
  const auto A = test_functions(kind, a), B = test_functions(kind, b);
  std::vector<Codim2Crossing> out;
  for (std::size_t i = 0; i < kSlots.size(); ++i)
    if (std::isfinite(A[i]) && std::isfinite(B[i]) && (A[i] > 0) != (B[i] > 0))
      out.push_back({kSlots[i], A[i] / (A[i] - B[i])});
  return out;
}

std::optional<Codim2Crossing> generalized_pd_crossing(const std::vector<Complex>& a, const std::vector<Complex>& b,
                                                      double ca, double cb) {
  if (!std::isfinite(ca) || !std::isfinite(cb) || (ca > 0) == (cb > 0)) return std::nullopt;
  for (const auto& c : codim2_crossings(CurveKind::period_doubling, a, b))
    if (c.kind == Codim2Kind::resonance_1_2 || c.kind == Codim2Kind::fold_flip) return std::nullopt;
  return Codim2Crossing{Codim2Kind::generalized_period_doubling, ca / (ca - cb)};
}

Codim2Kind torus_pair_end(const std::vector<Complex>& before) {
  const auto crit = critical_multipliers(CurveKind::torus, before);
  const double re = crit.empty() ? 0.0 : before[crit[0]].real() / std::abs(before[crit[0]]);
  return re > 0.99 ? Codim2Kind::resonance_1_1 : re < -0.99 ? Codim2Kind::resonance_1_2 : Codim2Kind::neutral_saddle;
}

}  // namespace saunter::analysis::detail
