#include "saunter/analysis/floquet.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace saunter::analysis {

std::string to_string(MultiplierKind k) {
  switch (k) {
    case MultiplierKind::period_doubling: return "period_doubling";
    case MultiplierKind::fold: return "fold";
    case MultiplierKind::torus: return "torus";
  }
  return "unknown";
}

FloquetAnalysis floquet(const StateMatrix& J) {
  FloquetAnalysis f;
  const Eigen::MatrixXd A = J;
  // Eigen's solver leaves its eigenvalues unset for a matrix with NaN or inf (and when it does not
  // converge): NaN multipliers then, and not stable, rather than whatever was in memory.
  const auto no_spectrum = [&] {
    f.multipliers.assign(static_cast<std::size_t>(A.rows()), {NAN, NAN});
    f.spectral_radius = NAN;
    f.stable = false;
    return f;
  };
  if (!A.allFinite()) return no_spectrum();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) return no_spectrum();
  for (Eigen::Index i = 0; i < A.rows(); ++i) f.multipliers.push_back(es.eigenvalues()[i]);
  // Largest modulus first; a conjugate pair keeps the positive imaginary part first.
  std::sort(f.multipliers.begin(), f.multipliers.end(), [](auto a, auto b) {
    const double ma = std::abs(a), mb = std::abs(b);
    if (std::abs(ma - mb) > 1e-12 * std::max(1.0, ma)) return ma > mb;
    return a.imag() > b.imag();
  });
  if (f.multipliers.empty()) return f;
  const auto mu = f.multipliers.front();
  f.spectral_radius = std::abs(mu);
  f.stable = f.spectral_radius < 1.0;
  // A pair is complex when its imaginary part is above rounding of the eigen solver.
  if (std::abs(mu.imag()) > 1e-10 * std::max(1.0, f.spectral_radius))
    f.dominant = MultiplierKind::torus;
  else
    f.dominant = mu.real() < 0 ? MultiplierKind::period_doubling : MultiplierKind::fold;
  return f;
}

std::string leading_multiplier(const FloquetAnalysis& f) {
  switch (f.dominant) {
    case MultiplierKind::torus: return "complex_pair";
    case MultiplierKind::period_doubling: return "real_negative";
    case MultiplierKind::fold: return "real_positive";
  }
  return "unknown";
}

std::string crossing(const FloquetAnalysis& f) { return to_string(f.dominant); }

std::string describe_leading(const FloquetAnalysis& f) {
  std::string shape = leading_multiplier(f);
  for (char& c : shape)
    if (c == '_') c = ' ';
  const char* what = f.dominant == MultiplierKind::torus           ? "a torus (Neimark-Sacker) bifurcation"
                     : f.dominant == MultiplierKind::period_doubling ? "a period doubling (through -1)"
                                                                     : "a fold (through +1)";
  return "leading multiplier: " + shape + (f.stable ? " (crossing the unit circle would be " : " (it has crossed: ") +
         what + ")";
}

}  // namespace saunter::analysis
